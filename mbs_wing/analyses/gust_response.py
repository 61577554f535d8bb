"""Analysis 'gust_response': nonlinear coupled response of a clamped wing to a discrete 1-cos gust
(optionally a family of tuned gusts over the gradient length) or to continuous von Karman / Dryden
turbulence, beside the response of the system linearised about the same static aeroelastic state
driven by the same gust."""
import numpy as np
import exudyn as exu

from aero.gust import ContinuousTurbulence, OneMinusCosineGust, tuned_gust_amplitude

from ..errors import InputError
from ..physics.response import gust_response
from ..physics.static import StaticSettings
from ..progress import QUIET
from ..schema import REQUIRED, Field, Table
from .base import AnalysisOutput, AnalysisType, FigureData, check_time_steps
from .base import LIST, MODEL, OPEN, VALUE

OUTPUTS = ("tip_deflection", "tip_twist", "root_bending_moment", "root_torque", "root_shear")
UNITS = {"tip_deflection": "m", "tip_twist": "rad", "root_bending_moment": "N m", "root_torque": "N m",
         "root_shear": "N"}

TURBULENCE_TYPES = ("von_karman", "dryden")
ONE_MINUS_COSINE_FIELDS = ("gradient_length", "amplitude", "x_start", "tuned_gradient_lengths",
                           "tuned_reference_amplitude")
TURBULENCE_FIELDS = ("intensity", "scale_length", "seed", "n_modes")

GUST = Table("Gust: a frozen field convected with the flow, seen by every strip at its own (deformed) "
             "chordwise points: a discrete 1-cos gust (type 'one_minus_cosine': gradient_length, amplitude, "
             "x_start, tuned_*) or continuous turbulence (type 'von_karman' or 'dryden': intensity, "
             "scale_length, seed, n_modes).", (
    Field("type", "string", "one_minus_cosine", description="gust shape: 'one_minus_cosine', v = U/2 (1 - cos(pi "
          "d / H)) for 0 <= d <= 2 H, d the distance the front has travelled past a point; 'von_karman' or "
          "'dryden': continuous turbulence with that transverse spectrum (aero.gust.ContinuousTurbulence, a "
          "sum of n_modes cosines with random phases, reproducible from the seed)",
          choices=("one_minus_cosine",) + TURBULENCE_TYPES),
    Field("direction", "string", "vertical", description="gust velocity along +z ('vertical') or +y "
          "('lateral') of the model frame", choices=("vertical", "lateral")),
    Field("gradient_length", "number", None, "m", "1-cos (required): H, distance from the gust front to the "
          "peak (gust length 2 H)", gt=0),
    Field("amplitude", "number", None, "m/s", "1-cos (required): U, peak gust velocity", gt=0),
    Field("x_start", "number", None, "m", "1-cos: front position along the flow direction at t = 0 (default: "
          "the most upstream leading edge of the wing)"),
    Field("tuned_gradient_lengths", "numbers", None, "m", "also a family of tuned gusts with these gradient "
          "lengths (e.g. 9 to 107 m), amplitudes tuned_reference_amplitude (H / 107 m)^(1/6) as in CS/FAR "
          "25.341 (JSON <model>.tuned, envelope figure)", gt=0),
    Field("tuned_reference_amplitude", "number", None, "m/s", "design gust velocity at H = 107 m of the tuned "
          "family (default: amplitude)", gt=0),
    Field("intensity", "number", None, "m/s", "turbulence (required): sigma, rms gust velocity", gt=0),
    Field("scale_length", "number", None, "m", "turbulence (required): L, scale length of the spectrum "
          "(e.g. 762 m = 2500 ft for von Karman in CS-25)", gt=0),
    Field("seed", "integer", None, description="turbulence (required): seed of the random frequencies and "
          "phases (the same seed gives the same history)", ge=0),
    Field("n_modes", "integer", 600, description="turbulence: number of cosines (log-spaced frequency bins "
          "over 1e-3 / L to 1e3 / L rad/m)", ge=1, le=100000),
))

SCHEMA = Table("Nonlinear time response of a clamped wing to a 1-cos gust or continuous turbulence (unsteady strip aerodynamics with "
               "the gust normalwash over the chord, or the unsteady VLM with it at the collocation points; gust "
               "penetration) and the response of the coupled system "
               "linearised about the same static state (trapezoidal rule).", (
    Field("models", "strings", ["strip"], description="aerodynamic models: 'strip' (gust normalwash at n_chord "
          "chordwise points per strip) and / or 'vlm' (the unsteady VLM, gust normalwash at every bound panel's "
          "collocation point)", choices=("strip", "vlm"), unique=True),
    Field("speed", "number", REQUIRED, "m/s", "airspeed", gt=0),
    Field("gust", "table", REQUIRED, description="the gust ([analyses.<name>.gust])", table=GUST),
    Field("t_end", "number", 4.0, "s", "simulated time", gt=0),
    Field("step_size", "number", 2e-3, "s", "time step (nonlinear and linear)", gt=0),
    Field("n_chord", "integer", 4, description="chordwise gust points per strip (strip theory; the VLM samples "
          "its collocation points)", ge=1, le=16),
    Field("static_steps", "integer", 4, description="load steps of the static aeroelastic solve", ge=1),
    Field("relative_tolerance", "number", 1e-6, "-", "Newton relative tolerance of the nonlinear run", gt=0, lt=1),
))


def gust_field(coupling, gust, amplitude, H, direction=None):
    """The 1-cos gust of the analysis' [gust] table with this amplitude (m/s) and gradient length H
    (m), starting (x_start default) just upstream of the most upstream leading edge of the
    coupling's strips, along `direction` (a unit 3-vector in G; default the table's 'vertical' /
    'lateral' axis of G); returns (field, x_start)."""
    x_start = gust["x_start"]
    if x_start is None:
        e = coupling.flow.velocity_G / coupling.flow.speed
        theory = getattr(coupling.operator, "model", None)
        if theory is not None:
            le = theory.gust_points(model="kussner")[0]
        else:   # VLM: the leading edges of the lattice's strips (at their reference points)
            lat = coupling.operator.lattice
            le = lat.strip_ref_G - (lat.strip_ref_fraction * lat.strip_chord)[:, None] * lat.strip_e_chord_G
        x_start = float(np.min(le @ e))
    direction = gust["direction"] if direction is None else direction
    return OneMinusCosineGust(amplitude, H, x_start=x_start, direction=direction), x_start


def turbulence_field(gust, direction=None):
    """The ContinuousTurbulence of a [gust] table of type 'von_karman' or 'dryden' (along
    `direction`, default the table's axis of G)."""
    return ContinuousTurbulence(gust["intensity"], gust["scale_length"], spectrum=gust["type"],
                                seed=int(gust["seed"]), n_modes=int(gust["n_modes"]),
                                direction=gust["direction"] if direction is None else direction)


def rms(values, static, names=OUTPUTS):
    """RMS over the history of each output's change from the static state."""
    return {k: float(np.sqrt(np.mean((np.asarray(values[k]) - static[k]) ** 2))) for k in names}


def peaks(values, static, t, names=OUTPUTS):
    """Per output: the largest change from the static value (max_abs_change), its signed value
    (change_at_peak) and when (time, s)."""
    out = {}
    for k in names:
        d = np.asarray(values[k]) - static[k]
        i = int(np.argmax(np.abs(d)))
        out[k] = {"max_abs_change": float(abs(d[i])), "change_at_peak": float(d[i]), "time": float(t[i])}
    return out


def _one_run(case, kind, settings, amplitude, H, task, record=False):
    cp = case.coupling(kind, speed=settings["speed"])
    if settings["gust"]["type"] in TURBULENCE_TYPES:
        field, x_start = turbulence_field(settings["gust"]), None
    else:
        field, x_start = gust_field(cp, settings["gust"], amplitude, H)
    r = gust_response(cp, field, settings["t_end"], settings["step_size"], settings["n_chord"],
                      relative_tolerance=settings["relative_tolerance"], progress=task.update,
                      static_settings=StaticSettings(n_steps=settings["static_steps"]), record_coordinates=record)
    if record:
        r.node_indices = np.array([cp.model.node_coordinate_indices(n) for n in cp.handle.nodes])
        r.node_reference = cp.model.node_positions(cp.member, exu.ConfigurationType.Reference)
    return r, x_start


def run(case, name, settings, progress=QUIET):
    """Result: <model> -> {nonlinear: {t, tip_deflection, tip_twist, root_bending_moment,
    root_torque, root_shear}, linear: {the same}, static: {the outputs at the static state},
    peaks: {nonlinear, linear: {<output>: {max_abs_change, change_at_peak, time}},
    relative_difference: {<output>: nonlinear / linear peak change - 1}},
    rms: {nonlinear, linear: {<output>: RMS over the history of the change from the static state}},
    wall_time_per_simulated_second: {nonlinear, linear}, aero_states: {count, reduction, geometry (the
    time run's operators, lattice_tracking.time_domain_geometry: rebuilds, their times, load jumps)},
    gust: {...}, tuned (1-cos with
    tuned_gradient_lengths): [{gradient_length, amplitude, peaks}]}. Units: m, rad (nose-up tip
    twist), N m, N; root loads are the section resultants of the root element."""
    if case.root_type != "clamped":
        raise InputError(f"analyses.{name}.type", f"gust_response supports clamped wings ([root] type = 'clamped'), "
                         f"got {case.root_type!r}; free-flight gust runs are not available yet")
    gust = settings["gust"]
    turbulence = gust["type"] in TURBULENCE_TYPES
    result, figures, arrays = {}, [], {}
    n_steps = int(round(settings["t_end"] / settings["step_size"]))
    for kind in settings["models"]:
        task = progress.task(f"{kind} gust response", n_steps)
        r, x_start = _one_run(case, kind, settings, gust["amplitude"], gust["gradient_length"], task, record=True)
        # full nodal histories of the nonlinear run (the .npz beside the JSON): displacements in G
        # and Tait-Bryan xyz angle changes of the wing's nodes, root to tip
        q = r.coordinates[:, r.node_indices]
        arrays[f"{kind}_t"] = r.t_nonlinear
        arrays[f"{kind}_node_displacement_G"] = q[:, :, :3]
        arrays[f"{kind}_node_angle_change"] = q[:, :, 3:]
        pk = {"nonlinear": peaks(r.nonlinear, r.static, r.t_nonlinear),
              "linear": peaks(r.linear, r.static, r.t_linear)}
        pk["relative_difference"] = {k: pk["nonlinear"][k]["max_abs_change"] / pk["linear"][k]["max_abs_change"] - 1.0
                                     if pk["linear"][k]["max_abs_change"] > 0 else None for k in OUTPUTS}
        entry = {"nonlinear": {"t": r.t_nonlinear.tolist(), **{k: r.nonlinear[k].tolist() for k in OUTPUTS}},
                 "linear": {"t": r.t_linear.tolist(), **{k: r.linear[k].tolist() for k in OUTPUTS}},
                 "static": r.static, "peaks": pk,
                 "rms": {"nonlinear": rms(r.nonlinear, r.static), "linear": rms(r.linear, r.static)},
                 "wall_time_per_simulated_second": {"nonlinear": r.wall_time_nonlinear / settings["t_end"],
                                                    "linear": r.wall_time_linear / settings["t_end"]},
                 "aero_states": r.aero_states,
                 "gust": {"type": gust["type"], "direction": gust["direction"], "amplitude": gust["amplitude"],
                          "gradient_length": gust["gradient_length"], "x_start": x_start, "speed": settings["speed"]}}
        if turbulence:
            entry["gust"] = {"type": gust["type"], "direction": gust["direction"], "intensity": gust["intensity"],
                             "scale_length": gust["scale_length"], "seed": int(gust["seed"]),
                             "n_modes": int(gust["n_modes"]), "speed": settings["speed"]}
            title = (f"{case.name}: {gust['type'].replace('_', ' ')} turbulence sigma = {gust['intensity']:g} m/s, "
                     f"L = {gust['scale_length']:g} m, seed {int(gust['seed'])}, V = {settings['speed']:g} m/s ({kind})")
        else:
            title = (f"{case.name}: 1-cos gust H = {gust['gradient_length']:g} m, U = {gust['amplitude']:g} m/s, "
                     f"V = {settings['speed']:g} m/s ({kind})")
        for k in OUTPUTS:
            figures.append(FigureData(f"{case.name}_{name}_{kind}_{k}.png", "time_histories", dict(
                t=r.t_nonlinear, series={"nonlinear": r.nonlinear[k], "linear": np.interp(r.t_nonlinear, r.t_linear,
                                                                                          r.linear[k])},
                ylabel=f"{k.replace('_', ' ')} [{UNITS[k]}]", title=title)))
        figures.append(snapshot_figure(f"{case.name}_{name}_{kind}_snapshots.png", r.node_reference, q[:, :, :3],
                                       r.t_nonlinear, r.nonlinear["tip_deflection"], title))
        if not turbulence and gust["tuned_gradient_lengths"]:
            entry["tuned"], figure = tuned_family(
                case, name, kind, gust, progress, n_steps,
                lambda task, U, H: _one_run(case, kind, settings, U, H, task)[0], OUTPUTS)
            figures.append(figure)
        result[kind] = entry
    return AnalysisOutput(result, figures, arrays=arrays)


def tuned_family(case, name, kind, gust, progress, n_steps, run_one, names):
    """Peaks of the tuned 1-cos family of a [gust] table (gradient lengths tuned_gradient_lengths,
    amplitudes tuned_reference_amplitude (H / 107 m)^(1/6)): run_one(task, U, H) -> a response
    run; returns ([{gradient_length, amplitude, peaks}], the envelope FigureData: peak root
    bending moment change against H)."""
    H_family = gust["tuned_gradient_lengths"]
    U_ref = gust["tuned_reference_amplitude"] or gust["amplitude"]
    family = []
    for H, U in zip(H_family, np.atleast_1d(tuned_gust_amplitude(H_family, U_ref))):
        r = run_one(progress.task(f"{kind} tuned gust H = {H:g} m", n_steps), float(U), float(H))
        family.append({"gradient_length": float(H), "amplitude": float(U),
                       "peaks": {"nonlinear": peaks(r.nonlinear, r.static, r.t_nonlinear, names),
                                 "linear": peaks(r.linear, r.static, r.t_linear, names)}})
    Hs = np.array([f["gradient_length"] for f in family])
    order = np.argsort(Hs)
    figure = FigureData(f"{case.name}_{name}_{kind}_envelope.png", "time_histories", dict(
        t=Hs[order], xlabel="gradient length H [m]", ylabel="peak root bending moment change [N m]",
        series={m: np.array([f["peaks"][m]["root_bending_moment"]["max_abs_change"] for f in family])[order]
                for m in ("nonlinear", "linear")},
        title=f"{case.name}: tuned 1-cos gusts, U_ref = {U_ref:g} m/s at H = 107 m ({kind})"))
    return family, figure


def check(case, name, settings):
    """[aero] present, step_size <= t_end within case.limits.max_time_steps (the clamped root is
    checked when the analysis runs: the case may be loaded with another root for other analyses);
    [gust]: the fields of its type present (1-cos: gradient_length, amplitude; von_karman /
    dryden: intensity, scale_length, seed) and none of the other type's."""
    where = f"analyses.{name}"
    case.aero_spec(where)
    check_time_steps(case, settings, where)
    if settings["t_end"] / settings["step_size"] < 2:
        raise InputError(f"{where}.step_size", "needs at least two time steps")
    check_gust(settings["gust"], f"{where}.gust")


def check_gust(gust, where):
    """The fields of the [gust] table's type present (1-cos: gradient_length, amplitude;
    von_karman / dryden: intensity, scale_length, seed) and none of the other type's."""
    if gust["type"] in TURBULENCE_TYPES:
        required, foreign = ("intensity", "scale_length", "seed"), ONE_MINUS_COSINE_FIELDS
    else:
        required, foreign = ("gradient_length", "amplitude"), ("intensity", "scale_length", "seed")
    for f in required:
        if gust.get(f) is None:
            raise InputError(f"{where}.{f}", f"missing required field for gust type {gust['type']!r} "
                             f"({GUST.field_map()[f].description})")
    for f in foreign:
        if gust.get(f) is not None:
            raise InputError(f"{where}.{f}", f"not a field of gust type {gust['type']!r}")


def snapshot_figure(filename, node_reference, node_displacement, t, signal, title, count=4):
    """FigureData of the wing's deformation change at a few instants (the peak of |signal -
    signal(0)| and evenly spaced others): vertical (z_G) displacement change from t = 0 of every
    node relative to the root node's (the rigid plunge of a free aircraft removed; zero root
    change on a clamped wing) against its spanwise position y_G (node_reference (n, 3) m,
    node_displacement (k, n, 3) m in G at times t (k,), root first)."""
    d = np.abs(np.asarray(signal) - signal[0])
    picks = sorted({int(np.argmax(d)), *np.linspace(0, t.size - 1, count)[1:].astype(int).tolist()})
    y = node_reference[:, 1] + node_displacement[0, :, 1]
    change = node_displacement[:, :, 2] - node_displacement[0, :, 2]
    curves = [(f"t = {t[i]:.3g} s", y, change[i] - change[i, 0]) for i in picks]
    return FigureData(filename, "curves_and_points", dict(
        curves=curves, xlabel="y_G at t = 0 [m]", ylabel="z_G displacement change from t = 0, relative to the root [m]",
        title=title))



#: the declared results (base.AnalysisType.outputs)
_HISTORIES = {"t": LIST, **{k: LIST for k in OUTPUTS}}
_PEAKS = {k: {"max_abs_change": VALUE, "change_at_peak": VALUE, "time": VALUE} for k in OUTPUTS}
RESULTS = {MODEL: {"nonlinear": _HISTORIES, "linear": _HISTORIES, "static": {k: VALUE for k in OUTPUTS},
                   "peaks": {"nonlinear": _PEAKS, "linear": _PEAKS, "relative_difference": {k: VALUE for k in OUTPUTS}},
                   "rms": {"nonlinear": {k: VALUE for k in OUTPUTS}, "linear": {k: VALUE for k in OUTPUTS}},
                   "wall_time_per_simulated_second": {"nonlinear": VALUE, "linear": VALUE},
                   "aero_states": OPEN, "gust": OPEN, "tuned": OPEN}}

ANALYSIS = AnalysisType("gust_response", SCHEMA, run, check=check, outputs=RESULTS)
