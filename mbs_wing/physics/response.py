"""Nonlinear time-domain aeroelastic response: unsteady aerodynamic states integrated by Exudyn
with the beam, started from the static aeroelastic state plus a perturbation (for example along a
linear eigenvector), and identification of damping and frequency from the response.
"""
from dataclasses import dataclass

import numpy as np
from scipy.optimize import curve_fit

from .aeroelastic import static_aeroelastic, linearise_coupled
from .dynamic import simulate, DynamicSettings
from .lattice_tracking import time_domain_geometry
from .static import ROUNDOFF_FACTOR, residual_roundoff_floor
from ..errors import InputError


@dataclass
class DampedSinusoid:
    """y(t) = amplitude e^(sigma t) cos(omega t + phase) + offset: sigma (1/s), omega (rad/s)."""

    amplitude: float
    sigma: float
    omega: float
    phase: float
    offset: float

    @property
    def eigenvalue(self):
        return complex(self.sigma, self.omega)

#: aerodynamic states above which the Newton Jacobian of a response run is kept across steps
KEEP_JACOBIAN_ABOVE_STATES = 100


def _prony_pole(t, y, omega_max, n_samples=200):
    """Dominant complex pole (1/s) of y(t) = Re(A e^{lambda t}) + c from a least-squares
    second-order linear prediction with offset (Prony) on about n_samples uniform samples (at
    most pi/4 rad of omega_max per sample, so no aliasing), or None when the prediction has no
    complex pole (a short or heavily damped record is then still characterised, unlike with an
    FFT peak)."""
    dt = t[1] - t[0]
    m = max(1, min(t.size // n_samples, int(np.pi / 4 / max(omega_max * dt, 1e-300))))
    ts, ys = t[::m], y[::m]
    if ts.size < 8:
        return None
    X = np.column_stack([ys[1:-1], ys[:-2], np.ones(ys.size - 2)])
    (a1, a2, _), *_ = np.linalg.lstsq(X, ys[2:], rcond=None)
    z = np.roots([1.0, -a1, -a2])
    z = z[np.abs(z.imag) > 1e-12]
    if z.size == 0 or np.any(np.abs(z) == 0):
        return None
    lam = np.log(z[0].astype(complex)) / (ts[1] - ts[0])
    return complex(lam.real, abs(lam.imag))


def fit_damped_sinusoid(t, y):
    """Least-squares fit of one damped sinusoid (with offset) to the signal y(t), started from a
    Prony estimate of its dominant pole, else from the FFT peak (independent of any linear
    model). Returns a DampedSinusoid."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    if t.size < 16:
        raise InputError("response.t", "needs at least 16 samples to fit")
    dt = t[1] - t[0]
    model = lambda t_, A, s, w, p, c: A * np.exp(s * t_) * np.cos(w * t_ + p) + c
    spectrum = np.abs(np.fft.rfft(y - y.mean()))
    freqs = 2 * np.pi * np.fft.rfftfreq(y.size, dt)
    omega_fft = freqs[1 + np.argmax(spectrum[1:])]
    lam = _prony_pole(t - t[0], y, 2.0 * omega_fft)
    s0, omega0 = (lam.real, lam.imag) if lam is not None else (0.0, omega_fft)
    # amplitude and phase for the estimated pole by linear least squares (offset included)
    tt = t - t[0]
    basis = np.column_stack([np.exp(s0 * tt) * np.cos(omega0 * tt), -np.exp(s0 * tt) * np.sin(omega0 * tt),
                             np.ones_like(tt)])
    (ca, sa, c0), *_ = np.linalg.lstsq(basis, y, rcond=None)
    A0 = np.hypot(ca, sa) * np.exp(-s0 * t[0])
    ph0 = np.arctan2(sa, ca) - omega0 * t[0]
    p, _ = curve_fit(model, t, y, p0=[A0, s0, omega0, ph0, c0], maxfev=20000)
    A, s, w, ph, c = p
    if A < 0:
        A, ph = -A, ph + np.pi
    return DampedSinusoid(A, s, abs(w), ph, c)


def perturbed_state(state, system, z):
    """SystemState `state` plus the real perturbation z = [q, q_t, x_a] (free coordinates) of a
    CoupledLinearSystem linearised about it (ODE2 coordinates, velocities, ODE1 states)."""
    n = system.n_q
    out = state.copy()
    if out.q_t is None:
        out.q_t = np.zeros_like(out.q)
    out.q = out.q + system.structure.expand(z[:n])      # joined nodes follow their masters
    out.q_t = out.q_t + system.structure.expand(z[n:2 * n])
    if out.x is not None and out.x.size and z.size > 2 * n:
        out.x = out.x + z[2 * n:]
    return out


def mode_response(coupling, eigenvalue_guess, amplitude=2e-3, t_end=2.0, step_size=2e-3, output=None):
    """Nonlinear unsteady response from the static aeroelastic state perturbed along the linear
    eigenvector nearest to eigenvalue_guess, scaled so its largest coordinate is amplitude.

    Returns (TimeHistory, linear eigenvalue, DampedSinusoid fitted to output(model) (default: the
    member tip's displacement normal to the undeformed wing plane))."""
    static_aeroelastic(coupling)
    coupling.enable_unsteady()
    state = coupling.model.state()   # the static equilibrium with the aero states at their steady values
    system = linearise_coupled(coupling, state)
    lam, Z = system.eigen()
    j = int(np.argmin(np.abs(lam - eigenvalue_guess)))
    n = system.n_q
    phi = Z[:, j] * amplitude / np.abs(Z[:n, j]).max()
    # real initial state of the mode and its velocity: Re(phi), Re(lambda phi)
    z = np.concatenate([phi[:n].real, (lam[j] * phi[:n]).real, phi[2 * n:].real])
    coupling.model.set_state(perturbed_state(state, system, z))
    # consistent initial rates (the static state has none): accelerations Re(lambda^2 phi) of the
    # mode, aero-state derivatives from the ODE1 right-hand side of the perturbed state;
    # with zeros the first trapezoidal step is off by O(step) and so is the identified rate
    q_tt0 = system.structure.expand((lam[j] ** 2 * phi[:n]).real)
    rates = (q_tt0, coupling.aero_state_rates(0.0) if coupling.ode1_node is not None else None)
    member = coupling.member
    normal = coupling.handle.axis.C_GS[-1][:, 2]
    output = output or (lambda model: model.tip_displacement(member) @ normal)
    settings = DynamicSettings(t_end=t_end, step_size=step_size, spectral_radius=1.0, initial_accelerations=False,
                               relative_tolerance=1e-6, absolute_tolerance=1e-6 * amplitude / 2e-3, max_iterations=50)
    history = simulate(coupling.model, settings, outputs={"signal": output}, initial_rates=rates)
    fit = fit_damped_sinusoid(history.t, history.data["signal"])
    return history, complex(lam[j]), fit


# ---------------------------------------------------------------------------------- gusts

def wing_outputs(coupling):
    """Output functions name -> f(model) (float) of a clamped member's response:
    tip_deflection (m, tip displacement along the undeformed tip section normal), tip_twist
    (rad, nose-up rotation of the tip section about its span axis relative to its reference
    frame), root_bending_moment (N m, flatwise: about the section's chord-wise y_S axis),
    root_torque (N m, about the span axis x_S) and root_shear (N, flatwise, along z_S): the
    section resultants (constant along an element, couplings included) of the root element."""
    import exudyn as exu
    OVT, CFG = exu.OutputVariableType, exu.ConfigurationType
    member = coupling.member
    h = coupling.handle
    normal = h.axis.C_GS[-1][:, 2]
    tip_node, root_elem = h.nodes[-1], h.elements[0]
    mbs = coupling.model.mbs
    C_ref = np.asarray(mbs.GetNodeOutput(tip_node, OVT.RotationMatrix, CFG.Reference)).reshape(3, 3)

    def twist(model):
        R = C_ref.T @ np.asarray(model.mbs.GetNodeOutput(tip_node, OVT.RotationMatrix)).reshape(3, 3)
        return float(np.arctan2(R[2, 1] - R[1, 2], R[1, 1] + R[2, 2]))

    def section(kind, k):
        return lambda model: float(model.element_section_loads(member, 0)[kind][k])

    return {"tip_deflection": lambda model: float(model.tip_displacement(member) @ normal),
            "tip_twist": twist,
            "root_bending_moment": section(1, 1),
            "root_torque": section(1, 0),
            "root_shear": section(0, 2)}


def output_jacobian(model, outputs, free, state, h=1e-7, h_v=1e-4, T=None):
    """Values y0 (k,) and Jacobians J_q, J_v (k, n_free) of scalar outputs name -> f(model) with
    respect to the free ODE2 coordinates and their rates at `state`, by central differences
    (J_v is zero for outputs of the configuration alone). T: LinearStructure.T of joined members
    (a free coordinate then moves the nodes joined to it too)."""
    import exudyn as exu
    CUR = exu.ConfigurationType.Current
    sd = model.mbs.systemData
    q0 = np.array(state.q, dtype=float)
    v0 = np.array(state.q_t, dtype=float)
    names = list(outputs)

    def values():
        return np.array([outputs[k](model) for k in names])

    try:
        sd.SetODE2Coordinates(q0, CUR)
        sd.SetODE2Coordinates_t(v0, CUR)
        y0 = values()
        J_q, J_v = np.zeros((len(names), free.size)), np.zeros((len(names), free.size))
        for J, step, setter, base in ((J_q, h, sd.SetODE2Coordinates, q0), (J_v, h_v, sd.SetODE2Coordinates_t, v0)):
            for c, i in enumerate(free):
                d = np.zeros_like(base)
                if T is None:
                    d[i] = step
                else:
                    d = step * T[:, c]
                setter(base + d, CUR)
                yp = values()
                setter(base - d, CUR)
                ym = values()
                J[:, c] = (yp - ym) / (2 * step)
            setter(base, CUR)
    finally:
        sd.SetODE2Coordinates(q0, CUR)
        sd.SetODE2Coordinates_t(v0, CUR)
    return y0, J_q, J_v


def gust_input_matrices(coupling, system):
    """(B_w, B_wd) (nz, n_g) of the linear gust input: E dz/dt = A z + B_w w_g + B_wd dw_g/dt
    for the CoupledLinearSystem `system` of `coupling` (set_gust called), w_g the gust normalwash
    at the strips' gust points of the linearisation state: structure rows G (D_g, E_g), aero-state
    rows B_g (with a nonlinear steady model plus gust_velocity_input_matrix's B_v v_g, which takes
    the quasi-steady part of G D_g out again)."""
    g = coupling.gust_ss
    n, na = system.n_q, coupling.ss.n_states
    nz, ng = system.A.shape[0], g.D.shape[1]
    B_w, B_wd = np.zeros((nz, ng)), np.zeros((nz, ng))
    B_w[n:2 * n] = system.G @ g.D
    B_wd[n:2 * n] = system.G @ g.E
    if na:
        B_w[2 * n:] = g.B
    return B_w, B_wd


def gust_velocity_input_matrix(coupling, system, state, h=1e-4):
    """B_v (nz, 3N) of the linear gust input through a nonlinear steady model (None without one):
    E dz/dt = ... + B_v v_g, v_g (3N,) the gust velocity at the strip points (row-major (N, 3)) of
    the linearisation state. Structure rows: the steady model's generalised forces' derivative
    with respect to the strips' air velocity (central differences of the full ODE2 right-hand side
    with the aerodynamics steady and coupling.air_velocity_offset moved: the structure's part
    cancels) less G D_g,ss P, the gust operator's quasi-steady part of the same gust
    (AeroCoupling.gust_increment_outputs; P: gust_normalwash_map). The aero-state rows are B_w's."""
    if coupling.steady_model is None:
        return None
    from .aeroelastic import nonlinear_rhs
    n, N = system.n_q, coupling.n_strips
    Q = np.zeros((n, 3 * N))
    try:
        with coupling.aero_mode("steady"):
            for k in range(3 * N):
                values = []
                for sign in (1.0, -1.0):
                    offset = np.zeros(3 * N)
                    offset[k] = sign * h
                    coupling.air_velocity_offset = offset.reshape(N, 3)
                    coupling.invalidate_caches()
                    values.append(nonlinear_rhs(coupling, state.q, state.q_t))
                Q[:, k] = system.structure.generalised(values[0] - values[1]) / (2 * h)
    finally:
        coupling.air_velocity_offset = None
        coupling.invalidate_caches()
        coupling.model.set_state(state)
    B_v = np.zeros((system.A.shape[0], 3 * N))
    B_v[n:2 * n] = Q - system.G @ coupling.gust_D_ss @ coupling.gust_normalwash_map(coupling.frames())
    return B_v


def strip_gust_velocity_history(coupling, gust, t):
    """(nt, 3N) gust velocity at the strip points of the present state (fixed) at times t (nt,),
    row-major (N, 3) per time: the input of gust_velocity_input_matrix."""
    r = coupling.frames().r_G
    V = coupling.flow.velocity_G
    parts = [gust.normalwash_history(t, r, np.broadcast_to(e, r.shape), V)[0] for e in np.eye(3)]
    return np.stack(parts, axis=-1).reshape(np.size(t), -1)


def trapezoidal_descriptor(A, E, forcing, t, z0=None):
    """z (nt, nz) of E dz/dt = A z + f(t) by the trapezoidal rule on the uniform times t (nt,)
    (E may be singular for an index-1 descriptor system). forcing: the samples (nt, nz) of f at
    t, or a callable f(t) -> (nz,). One factorisation of E - h/2 A gives the step matrices
    S = (E - h/2 A)^-1 (E + h/2 A) and P = (E - h/2 A)^-1 h/2, so a step is z_k = S z_(k-1) +
    P (f_(k-1) + f_k), with the forcing part of all steps one matrix product."""
    import scipy.linalg as sl
    h = t[1] - t[0]
    f = np.array([forcing(tk) for tk in t]) if callable(forcing) else np.asarray(forcing, dtype=float)
    lu = sl.lu_factor(E - 0.5 * h * A)
    S = sl.lu_solve(lu, E + 0.5 * h * A)
    F = sl.lu_solve(lu, (0.5 * h) * (f[:-1] + f[1:]).T).T
    z = np.zeros((t.size, A.shape[0]))
    if z0 is not None:
        z[0] = z0
    for k in range(1, t.size):
        z[k] = S @ z[k - 1] + F[k - 1]
    return z


@dataclass
class ResponseInputs:
    """Inputs of a response run: gust (an aero.gust field, or None) sampled at n_chord chordwise
    points per strip (strip theory), controls (name -> InputSchedule, rad: control-surface
    deflection histories by control name; flap: the same for the control named 'flap') and thrust
    (InputSchedule, N per propulsor) changes from the static / trim values."""

    gust: object = None
    n_chord: int = 4
    flap: object = None
    thrust: object = None
    controls: dict = None

    def control_schedules(self):
        """name -> InputSchedule of every control-surface input."""
        schedules = dict(self.controls or {})
        if self.flap is not None:
            schedules["flap"] = self.flap
        return schedules


@dataclass
class GustResponse:
    """Nonlinear (Exudyn) and linear (trapezoidal, about the same static or trim state)
    responses to the same inputs. t_nonlinear / nonlinear: output name -> (k,) histories;
    t_linear / linear the same for the linear system; wall times (s) of the integrations (the
    linear one including its input and output matrices, not the linearisation); system: the
    CoupledLinearSystem; B_w, B_wd: its gust input matrices (None without gust); B_v: the gust
    input through a nonlinear steady model (gust_velocity_input_matrix; None without); B_u: name ->
    (nz,) input vectors of the control (by name) / thrust inputs; static: output values at the static state;
    coordinates: (k, n_ode2) ODE2 coordinates of the nonlinear run at t_nonlinear (with
    record_coordinates), else None; trim: the TrimResult of a free-flight run, else None;
    aero_states: {count, reduction, geometry} the aerodynamic states integrated, their balanced
    reduction (AeroCoupling.state_reduction, None with every state kept) and the geometry of the
    run's operators (lattice_tracking.time_domain_geometry: rebuilds and their times)."""

    t_nonlinear: np.ndarray
    nonlinear: dict
    t_linear: np.ndarray
    linear: dict
    wall_time_nonlinear: float
    wall_time_linear: float
    system: object
    B_w: np.ndarray
    B_wd: np.ndarray
    static: dict
    coordinates: np.ndarray = None
    B_u: dict = None
    trim: object = None
    aero_states: dict = None
    B_v: np.ndarray = None


def input_vector(coupling, system, state, apply, h):
    """(nz,) forcing column of a scalar input of the linear system: the central difference of
    the full nonlinear ODE2 right-hand side at `state` with the input moved by +-h through
    apply(value) (apply(0) restores it), in the structure rows of z = [q, q_t, x_a]."""
    from .aeroelastic import nonlinear_rhs
    n, free = system.n_q, system.structure.free
    try:
        apply(h)
        plus = nonlinear_rhs(coupling, state.q, state.q_t)
        apply(-h)
        minus = nonlinear_rhs(coupling, state.q, state.q_t)
    finally:
        apply(0.0)
        coupling.model.set_state(state)
    b = np.zeros(system.A.shape[0])
    b[n:2 * n] = system.structure.generalised(plus - minus) / (2 * h)
    return b


def _respond(coupling, state, system, inputs: ResponseInputs, outputs, t_end, step_size, relative_tolerance,
             nonlinear, progress, record_coordinates, free_flight=None, trim=None):
    """Linear and nonlinear responses to `inputs` from `state` (the aerodynamic states enabled,
    the supports of a free flight released); see gust_response / flight_response."""
    import time
    model = coupling.model
    names = list(outputs)
    y0, J_q, J_v = output_jacobian(model, outputs, system.structure.free, state, T=system.structure.T)
    t_lin = np.linspace(0.0, t_end, int(round(t_end / step_size)) + 1)

    # linear: E dz/dt = A z + B_w w_g + B_wd dw_g/dt + sum_i b_i u_i(t)
    t0 = time.perf_counter()
    f_all = np.zeros((t_lin.size, system.A.shape[0]))
    B_w = B_wd = B_v = None
    if inputs.gust is not None:
        coupling.set_gust(inputs.gust, inputs.n_chord)
        B_w, B_wd = gust_input_matrices(coupling, system)
        model.set_state(state)
        r_g, n_g = coupling.gust_points_G(coupling.frames())
        w, w_t = inputs.gust.normalwash_history(t_lin, r_g, n_g, coupling.flow.velocity_G)
        f_all += w @ B_w.T + w_t @ B_wd.T
        # a nonlinear steady model sees the gust velocity at the strip points (its quasi-steady loads)
        B_v = gust_velocity_input_matrix(coupling, system, state)
        if B_v is not None:
            model.set_state(state)
            f_all += strip_gust_velocity_history(coupling, inputs.gust, t_lin) @ B_v.T
    B_u = {}
    schedules = inputs.control_schedules()
    gains = _control_gains(free_flight, schedules)
    base = coupling.flap_deflection.copy()
    for name, schedule in schedules.items():

        def set_control(v, gain=gains[name]):
            coupling.flap_deflection = base + gain * v
            coupling.invalidate_caches()
        B_u[name] = input_vector(coupling, system, state, set_control, 1e-4)
        f_all += np.outer(schedule(t_lin), B_u[name])
    if inputs.thrust is not None:
        ff = free_flight
        mbs = model.mbs

        def set_thrust(v):
            for load, d in zip(ff.thrust_loads, ff.thrust_directions):
                mbs.SetLoadParameter(load, "loadVector", list((ff.thrust + v) * d))
        B_u["thrust"] = input_vector(coupling, system, state, set_thrust, max(1e-3, 1e-4 * abs(ff.thrust)))
        f_all += np.outer(inputs.thrust(t_lin), B_u["thrust"])
    z = trapezoidal_descriptor(system.A, system.E, f_all, t_lin)
    n = system.n_q
    lin_out = y0[None, :] + z[:, :n] @ J_q.T + z[:, n:2 * n] @ J_v.T
    wall_lin = time.perf_counter() - t0
    linear = {k: lin_out[:, i] for i, k in enumerate(names)}

    t_nl, nonlin, wall_nl, q_hist = None, None, float("nan"), None
    if nonlinear:
        scale = float(np.abs(coupling.D_ss[:coupling.n_strips, :coupling.n_strips]).sum())   # N per m/s
        # Newton: with few aerodynamic states (strip lags) a Jacobian refreshed every step halves
        # the iterations (4 instead of 7 load evaluations per step); with many (VLM wake) each
        # Jacobian costs one ODE1 rhs call per state: keep it across steps and factorise sparse
        # (measured on the Patil gust: strip -20 %, VLM -17 % CPU time; results within 2e-4)
        many_states = coupling.ss.n_states > KEEP_JACOBIAN_ABOVE_STATES
        # the absolute tolerance stays above the beam residual's round-off floor (as in the static
        # solves): a stiff beam far from the origin (full span, EA 1e13 N at 8 m) has a floor of
        # 1.8e-2 N, above 1e-6 of the aerodynamic scale (2.4e-3 N), and Newton stalled at its first step
        absolute_tolerance = max(1e-6 * scale, ROUNDOFF_FACTOR * residual_roundoff_floor(model))
        settings = DynamicSettings(t_end=t_end, step_size=step_size, spectral_radius=1.0, initial_accelerations=False,
                                   relative_tolerance=relative_tolerance, absolute_tolerance=absolute_tolerance,
                                   max_iterations=50, jacobian_every_step=not many_states,
                                   linear_solver="sparse" if many_states else "dense")
        model.set_state(state)
        rates = (None, coupling.aero_state_rates(0.0))   # consistent ODE1 start (zero at the static state)
        if schedules:
            # one per-strip history: the sum of the controls' gains x their deflections
            coupling.set_flap_schedule(lambda t: sum(gains[k] * u(t) for k, u in schedules.items()))
        if inputs.thrust is not None:
            free_flight.set_thrust_schedule(inputs.thrust)
        t0 = time.perf_counter()
        try:
            history = simulate(model, settings, outputs=outputs, progress=progress, initial_rates=rates,
                               record_coordinates=record_coordinates)
        finally:
            if schedules:
                coupling.set_flap_schedule(None)
            if inputs.thrust is not None:
                free_flight.set_thrust_schedule(None)
        wall_nl = time.perf_counter() - t0
        t_nl, nonlin = history.t, {k: np.asarray(history.data[k], float) for k in names}
        q_hist = history.q if record_coordinates else None
    return GustResponse(t_nl, nonlin, t_lin, linear, wall_nl, wall_lin, system, B_w, B_wd,
                        {k: float(y0[i]) for i, k in enumerate(names)}, q_hist, B_u, trim,
                        {"count": int(coupling.ss.n_states), "reduction": coupling.state_reduction,
                         "geometry": time_domain_geometry(coupling)}, B_v)


def _control_gains(free_flight, schedules):
    """name -> (N,) strip gains of the controls with an input history (InputError naming one
    that is no control of the aircraft)."""
    known = free_flight.control_gains if free_flight is not None else {}
    for name in schedules:
        if name not in known:
            raise InputError("control", f"{name!r} names no control surface; controls: {', '.join(known) or 'none'}")
    return {name: known[name] for name in schedules}


def gust_response(coupling, gust, t_end=4.0, step_size=2e-3, n_chord=4, outputs=None, relative_tolerance=1e-6,
                  nonlinear=True, progress=None, static_settings=None, record_coordinates=False):
    """Response of a clamped coupling to a frozen gust field (aero.gust), from the static
    aeroelastic state: nonlinear (unsteady aerodynamics and gust states integrated by Exudyn,
    generalised-alpha without numerical damping) and linear (CoupledLinearSystem about the same
    static state plus the gust input, trapezoidal rule at the same step). outputs: name ->
    f(model) (default wing_outputs). Newton: relative_tolerance, absolute tolerance 1e-6 of the
    steady lift of a unit normalwash on the wing (a scale of the problem, not an absolute
    number). Returns a GustResponse."""
    static_aeroelastic(coupling, static_settings)
    coupling.enable_unsteady()
    state = coupling.model.state()
    system = linearise_coupled(coupling, state)
    outputs = outputs or wing_outputs(coupling)
    return _respond(coupling, state, system, ResponseInputs(gust=gust, n_chord=n_chord), outputs, t_end, step_size,
                    relative_tolerance, nonlinear, progress, record_coordinates)


def aircraft_outputs(ff):
    """Output functions name -> f(model) of a free-flying aircraft: the wing outputs of
    wing_outputs measured relative to the body (tip_deflection: the tip's displacement relative
    to the body node in the body's trim frame along the undeformed tip normal, m; tip_twist:
    the tip rotation relative to the body, rad) and the root section resultants, plus the body
    node's motion in the model frame G (x_G aft, along the onset flow at zero incidence; z_G up):
    body_velocity_x, body_velocity_z (m/s), body_plunge (m, displacement along z_G), body_pitch
    (rad, rotation of the body frame about y_G from trim: with the nose towards -x_G positive is
    nose-up) and body_pitch_rate (rad/s); a full-span model (not symmetric_half) adds
    body_velocity_y (m/s), body_roll_rate and body_yaw_rate (rad/s, about x_G and z_G)."""
    import exudyn as exu
    OVT, CFG = exu.OutputVariableType, exu.ConfigurationType
    cp = ff.coupling
    wing = wing_outputs(cp)
    body = ff.model.body_node
    h = cp.handle
    tip_node = h.nodes[-1]
    mbs = ff.model.mbs
    normal = h.axis.C_GS[-1][:, 2]
    r_tip_ref = np.asarray(mbs.GetNodeOutput(tip_node, OVT.Position, CFG.Reference))
    r_body_ref = np.asarray(mbs.GetNodeOutput(body, OVT.Position, CFG.Reference))
    C_body_ref = np.asarray(mbs.GetNodeOutput(body, OVT.RotationMatrix, CFG.Reference)).reshape(3, 3)
    C_tip_ref = np.asarray(mbs.GetNodeOutput(tip_node, OVT.RotationMatrix, CFG.Reference)).reshape(3, 3)

    def body_frame(model):
        return np.asarray(model.mbs.GetNodeOutput(body, OVT.RotationMatrix)).reshape(3, 3)

    def tip_deflection(model):
        r = np.asarray(model.mbs.GetNodeOutput(tip_node, OVT.Position)) - np.asarray(model.mbs.GetNodeOutput(body, OVT.Position))
        return float(normal @ (C_body_ref @ body_frame(model).T @ r - (r_tip_ref - r_body_ref)))

    def tip_twist(model):
        C_tip = np.asarray(model.mbs.GetNodeOutput(tip_node, OVT.RotationMatrix)).reshape(3, 3)
        R = C_tip_ref.T @ C_body_ref @ body_frame(model).T @ C_tip
        return float(np.arctan2(R[2, 1] - R[1, 2], R[1, 1] + R[2, 2]))

    def pitch(model):
        R = body_frame(model) @ C_body_ref.T
        return float(np.arctan2(R[0, 2] - R[2, 0], R[0, 0] + R[2, 2]))

    lateral = {} if ff.symmetric else {
        "body_velocity_y": lambda model: float(model.mbs.GetNodeOutput(body, OVT.Velocity)[1]),
        "body_roll_rate": lambda model: float(model.mbs.GetNodeOutput(body, OVT.AngularVelocity)[0]),
        "body_yaw_rate": lambda model: float(model.mbs.GetNodeOutput(body, OVT.AngularVelocity)[2])}
    return {**lateral, "tip_deflection": tip_deflection, "tip_twist": tip_twist,
            "root_bending_moment": wing["root_bending_moment"], "root_torque": wing["root_torque"],
            "root_shear": wing["root_shear"],
            "body_velocity_x": lambda model: float(model.mbs.GetNodeOutput(body, OVT.Velocity)[0]),
            "body_velocity_z": lambda model: float(model.mbs.GetNodeOutput(body, OVT.Velocity)[2]),
            "body_plunge": lambda model: float(model.mbs.GetNodeOutput(body, OVT.Displacement)[2]),
            "body_pitch": pitch,
            "body_pitch_rate": lambda model: float(model.mbs.GetNodeOutput(body, OVT.AngularVelocity)[1])}


def flight_response(ff, trim_settings, inputs: ResponseInputs, t_end=10.0, step_size=0.01, outputs=None,
                    relative_tolerance=1e-7, nonlinear=True, progress=None, record_coordinates=False):
    """Response of a free-flying aircraft (FreeFlight) from trim to a gust and / or flap and
    thrust histories (ResponseInputs): trim (trim_settings), the aerodynamic states enabled at
    their steady values, the supports released; nonlinear (Exudyn) and linear (the free-free
    CoupledLinearSystem about the trimmed state) driven by the same inputs. outputs default
    aircraft_outputs(ff). The gust field is convected with the onset flow; give it its
    direction in G (the earth vertical at the trim attitude is (-sin theta, 0, cos theta)).
    Returns a GustResponse with `.trim`."""
    trim = ff.trim(trim_settings)
    ff.coupling.enable_unsteady()
    state = ff.model.state()
    system = ff.linearise(state)
    outputs = outputs or aircraft_outputs(ff)
    ff.supports_active(False)
    try:
        return _respond(ff.coupling, state, system, inputs, outputs, t_end, step_size, relative_tolerance,
                        nonlinear, progress, record_coordinates, free_flight=ff, trim=trim)
    finally:
        ff.supports_active(True)
