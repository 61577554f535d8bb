"""Analysis 'flutter_time_response': nonlinear coupled time response from a small perturbation
along the flutter mode at factors of the flutter speed, against the linear eigenvalue."""
from ..errors import InputError
from ..physics.lattice_tracking import time_domain_geometry
from ..physics.response import mode_response
from ..physics.stability import sweep, unstable_message
from ..physics.static import StaticSettings
from ..schema import Field, Table
from .aero_fields import SWEEP_FIELDS, check_sweep
from ..progress import QUIET
from .base import AnalysisOutput, AnalysisType, FigureData, speed_range
from .base import LIST, MODEL, OPEN, VALUE

SCHEMA = Table("Nonlinear time response from a small perturbation along the flutter mode at factors of the "
               "flutter speed, against the linear eigenvalue.", SWEEP_FIELDS + (
    Field("speed_factors", "numbers", [0.9, 1.1], "-", "multiples of the flutter speed", gt=0),
    Field("amplitude", "number", 2e-3, "m", "largest coordinate of the initial perturbation", gt=0),
    Field("t_end", "number", 2.0, "s", "simulated time", gt=0),
    Field("step_size", "number", 2e-3, "s", "time step", gt=0),
))


def run(case, name, settings, progress=QUIET):
    """Result: <model> -> {flutter_speed, runs: [{speed_factor, speed, linear, nonlinear_fit,
    rate_rel_diff, frequency_rel_diff, t, tip, aero_geometry (the time run's operators:
    lattice_tracking.time_domain_geometry)}]}."""
    speeds = speed_range(settings, f"analyses.{name}")
    static = StaticSettings(n_steps=settings["static_steps"])
    result, figures = {}, []
    for kind in settings["models"]:
        task = progress.task(f"{kind} sweep", len(speeds))
        sw = sweep(case.coupling(kind), speeds, n_modes=settings["n_modes"], static_settings=static,
                   progress=task.update)
        if sw.unstable_at_start:
            raise InputError(f"analyses.{name}.speed_range", unstable_message(sw, f"{kind} aerodynamics"))
        if sw.flutter is None:
            raise InputError(f"analyses.{name}.speed_range", f"no flutter found with {kind} aerodynamics in the "
                             f"range {speeds[0]:g} to {speeds[-1]:g} m/s")
        runs, series = [], {}
        for factor in settings["speed_factors"]:
            cp = case.coupling(kind, speed=factor * sw.flutter.speed)
            history, lam, fit = mode_response(cp, sw.flutter.eigenvalue, settings["amplitude"], settings["t_end"],
                                              settings["step_size"])
            runs.append({"speed_factor": factor, "speed": factor * sw.flutter.speed,
                         "linear": [lam.real, lam.imag], "nonlinear_fit": [fit.sigma, fit.omega],
                         "rate_rel_diff": abs(fit.sigma - lam.real) / abs(lam.real),
                         "frequency_rel_diff": abs(fit.omega - lam.imag) / abs(lam.imag),
                         "t": history.t.tolist(), "tip": history.data["signal"].tolist(),
                         "aero_geometry": time_domain_geometry(cp)})
            label = f"{factor:g} x Vf (fit {fit.sigma:+.3f} {fit.omega:+.2f}i, linear {lam.real:+.3f} {lam.imag:+.2f}i)"
            series[label] = history.data["signal"] - history.data["signal"][0]
        result[kind] = {"flutter_speed": sw.flutter.speed, "runs": runs}
        figures.append(FigureData(f"{case.name}_{name}_{kind}.png", "time_histories", dict(
            t=history.t, series=series, ylabel="tip flatwise displacement change [m]",
            title=f"{case.name}: nonlinear response near flutter ({kind})")))
    return AnalysisOutput(result, figures)



#: the declared results (base.AnalysisType.outputs)
RESULTS = {MODEL: {"flutter_speed": VALUE, "runs": [{
    "speed_factor": VALUE, "speed": VALUE, "linear": LIST, "nonlinear_fit": LIST, "rate_rel_diff": VALUE,
    "frequency_rel_diff": VALUE, "t": LIST, "tip": LIST, "aero_geometry": OPEN}]}}

ANALYSIS = AnalysisType("flutter_time_response", SCHEMA, run, check=check_sweep, outputs=RESULTS)
