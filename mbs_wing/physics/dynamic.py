"""Nonlinear dynamic time integration (implicit generalised-alpha) with saved time histories."""
from dataclasses import dataclass, field
from typing import Callable, Dict

import numpy as np
import exudyn as exu

from ..errors import SolverError, InputError, interrupt_requested, stop_if_interrupted, summarise_exception


@dataclass
class DynamicSettings:
    """t_end, step_size: s. spectral_radius: generalised-alpha rho_infinity in [0, 1] (1: no
    numerical damping). relative_tolerance / max_iterations: Newton per step (1e-7, as the
    static solver; beams with very stiff axial terms, EA / EI > 1e8 1/m^2, stagnate on round-off
    there and need 1e-5 to 1e-6). output_every:
    record every k-th step. compute_loads_jacobian: include load derivatives in Newton (state-
    dependent loads). initial_accelerations: solve M q_tt = rhs at t = 0 (off for a singular mass
    matrix, e.g. beams without rotary inertia). jacobian_every_step: refresh the (modified)
    Newton Jacobian at every step (fewer iterations where user-function loads make the kept
    Jacobian contract slowly; costly when it is expensive, e.g. many ODE1 states). linear_solver:
    'dense' or 'sparse' (Eigen's sparse LU)."""

    t_end: float = 1.0
    step_size: float = 1e-3
    spectral_radius: float = 1.0
    relative_tolerance: float = 1e-7
    absolute_tolerance: float = 1e-10
    max_iterations: int = 25
    output_every: int = 1
    compute_loads_jacobian: bool = False
    initial_accelerations: bool = True
    jacobian_every_step: bool = False
    linear_solver: str = "dense"
    verbose: int = 0

    def validate(self, where="dynamic"):
        for name in ("t_end", "step_size"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise InputError(f"{where}.{name}", f"must be > 0, got {v!r}")
        if self.step_size > self.t_end:
            raise InputError(f"{where}.step_size", f"must not exceed t_end = {self.t_end}, got {self.step_size}")
        if not 0.0 <= self.spectral_radius <= 1.0:
            raise InputError(f"{where}.spectral_radius", f"must be in [0, 1], got {self.spectral_radius!r}")


@dataclass
class TimeHistory:
    """t (k,) s and data: name -> (k, ...) arrays of the recorded outputs; q (k, n_ode2) ODE2
    coordinates when record_coordinates was set."""

    t: np.ndarray
    data: Dict[str, np.ndarray] = field(default_factory=dict)
    q: np.ndarray = None


def simulate(model, settings: DynamicSettings = None, outputs: Dict[str, Callable] = None, record_coordinates=False,
             progress=None, initial_rates=None):
    """Integrate model from its initial state (use the static solution via update_initial).

    initial_rates: optional (q_tt0 (n_ode2,) or None, x_t0 (n_ode1,) or None), the initial ODE2
    accelerations and ODE1 derivatives. Exudyn's scheme (trapezoidal rule for ODE1, Newmark /
    generalised-alpha for ODE2) uses them in its first step; without initial_accelerations they
    are otherwise zero, and a start off equilibrium then carries an O(step) error into the whole
    history (measured: 2.4 % of the flutter-mode decay rate at 2 ms, halving with the step).

    outputs: name -> f(model) returning an array, evaluated at t = 0 and every output_every steps.
    progress: optional callable progress(done, total, note) with the steps done and their total.
    After every step the model's time_step_hooks are called with the time (not at t = 0).
    Returns a TimeHistory; a step that fails raises SolverError with the history up to then."""
    settings = settings or DynamicSettings()
    settings.validate()
    stop_if_interrupted()
    outputs = outputs or {}
    mbs = model.mbs
    ss = exu.SimulationSettings()
    ti = ss.timeIntegration
    ti.endTime = settings.t_end
    ti.numberOfSteps = int(round(settings.t_end / settings.step_size))
    ti.generalizedAlpha.spectralRadius = settings.spectral_radius
    ti.generalizedAlpha.computeInitialAccelerations = bool(settings.initial_accelerations)
    ti.newton.relativeTolerance = settings.relative_tolerance
    ti.newton.absoluteTolerance = settings.absolute_tolerance
    ti.newton.maxIterations = settings.max_iterations
    ti.computeLoadsJacobian = int(settings.compute_loads_jacobian)
    ti.verboseMode = settings.verbose
    ti.adaptiveStep = True
    ti.newton.modifiedNewtonJacUpdatePerStep = bool(settings.jacobian_every_step)
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse if settings.linear_solver == "sparse" \
        else exu.LinearSolverType.EXUdense
    ss.show.statistics = False
    ss.show.computationTime = False
    ss.solution.file.write = False
    ss.solution.sensors.writePeriod = 1e10

    times, records, coords = [], {k: [] for k in outputs}, []
    counter = [0]
    hooks = tuple(getattr(model, "time_step_hooks", ()))

    n_steps = ti.numberOfSteps

    def record(mbs_, t):
        if interrupt_requested():
            return False   # stops the integration; reported as an interrupt below
        if progress is not None:
            progress(min(int(round(t / settings.step_size)), n_steps), n_steps, f"t = {t:.4g} s")
        if times and t <= times[-1]:
            return True
        if t > 0.0:
            for hook in hooks:
                hook(t)
        if counter[0] % settings.output_every == 0:
            times.append(float(t))
            for k, f in outputs.items():
                records[k].append(np.array(f(model), dtype=float))
            if record_coordinates:
                coords.append(np.array(mbs_.systemData.GetODE2Coordinates()))
        counter[0] += 1
        return True

    # initial sample (t = 0) in the initial state
    sd = mbs.systemData
    sd.SetODE2Coordinates(sd.GetODE2Coordinates(exu.ConfigurationType.Initial), exu.ConfigurationType.Current)
    sd.SetODE2Coordinates_t(sd.GetODE2Coordinates_t(exu.ConfigurationType.Initial), exu.ConfigurationType.Current)
    q_tt0, x_t0 = initial_rates if initial_rates is not None else (None, None)
    if not settings.initial_accelerations:
        q_tt0 = np.zeros(sd.ODE2Size()) if q_tt0 is None else np.asarray(q_tt0, dtype=float)
        if q_tt0.size != sd.ODE2Size():
            raise InputError("dynamic.initial_rates", f"{sd.ODE2Size()} accelerations expected, got {q_tt0.size}")
        for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE2Coordinates_tt(q_tt0, config)
    if x_t0 is not None:
        x_t0 = np.asarray(x_t0, dtype=float)
        if x_t0.size != sd.ODE1Size():
            raise InputError("dynamic.initial_rates", f"{sd.ODE1Size()} ODE1 rates expected, got {x_t0.size}")
        for config in (exu.ConfigurationType.Initial, exu.ConfigurationType.Current):
            sd.SetODE1Coordinates_t(x_t0, config)
    record(mbs, 0.0)
    counter[0] = 1
    mbs.SetPostStepUserFunction(record)
    solver = exu.MainSolverImplicitSecondOrder()
    try:
        ok = solver.SolveSystem(mbs, ss)
        failure = None
    except (RuntimeError, exu.exudynCPP.ExudynError) as error:  # singular systems, user-function errors
        ok, failure = False, summarise_exception(error)
    finally:
        mbs.SetPostStepUserFunction(0)
    stop_if_interrupted()
    history = TimeHistory(np.array(times), {k: np.array(v) for k, v in records.items()},
                          np.array(coords) if record_coordinates else None)
    if not ok or times[-1] < settings.t_end - 0.5 * settings.step_size * settings.output_every - 1e-12:
        why = f" ({failure})" if failure else ""
        raise SolverError(f"time integration stopped at t = {times[-1]:.6g} s of {settings.t_end:g} s, "
                          f"residual {float(solver.conv.residual):.3e}{why}",
                          step=len(times), load_factor=times[-1], residual=float(solver.conv.residual), partial=history)
    return history
