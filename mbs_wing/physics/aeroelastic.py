"""Static nonlinear aeroelastic solution and the coupled linear system about it.

State vector of the coupled first-order system E dz/dt = A z:
    z = [q (n), q_t (n), x_a (na)]
q: free ODE2 coordinates of the structure (LinearStructure.free; node displacements in G and
Tait-Bryan angle changes), x_a: aerodynamic states (wake / lag states) of the operator.
Equations (perturbations about the static state, y0 the steady strip loads there):
    M q_tt + D q_t + K q = G (C x_a + D_u u + E_u u_t),   u = T_q q + T_v q_t
    x_a_t = A_a x_a + B_a u
K holds the structural tangent stiffness plus the geometric stiffness of y0 rotating with the
sections (Exudyn's loads Jacobian with the loads frozen at y0). T_q, T_v are the strip
kinematics' derivatives (central differences of the exact nonlinear kinematics through Exudyn's
outputs, exact in q_t), and G = generalised force of unit strip loads, which by virtual power is
[-T_v(w_ref rows)^T, T_v(w_slope rows)^T]; with Kutta-Joukowski loads (operators on the deformed
geometry) the normal-force column adds its chordwise part, T_c^T diag(-w_ref / (V . c)) (T_c the
strips' chordwise velocity Jacobian), and the stiffness and damping hold the change of the force
direction with the shape and the motion.
"""
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg as sl
import exudyn as exu

from .linear import joint_geometric_stiffness, linearise_structure, LinearStructure, initialised_solver, ode2_rhs
from .static import solve_static, StaticSettings, StaticResult
from .model import SystemState
from .aero_geometry import LatticeFoldError, coordinate_derivative, perturbation_directions
from ..errors import SolverError

CFG = exu.ConfigurationType


@dataclass
class CoupledLinearSystem:
    """E dz/dt = A z with z = [q, q_t, x_a] (see module docstring). structure: LinearStructure
    (with aerodynamic geometric stiffness), T_q, T_v (2N, n), G (n, 2N), y0 (2N,) steady strip
    loads, speed (m/s), aero_geometry: the operator's geometry (AeroCoupling.aero_geometry);
    K_steady, D_steady (n, n): the stiffness and damping beyond the operator terms G D_u T_q and
    G (D_u T_v + E_u T_q) (the nonlinear steady loads' of free flight; the steady circulation's
    geometric perturbation and the Kutta-Joukowski force direction of the deformed lattice);
    T_c (N, n): the strips' chordwise velocity Jacobian of G (None without relative-speed loads)."""

    A: np.ndarray
    E: np.ndarray
    structure: LinearStructure
    T_q: np.ndarray
    T_v: np.ndarray
    G: np.ndarray
    y0: np.ndarray
    speed: float
    aero_geometry: dict = None
    K_steady: np.ndarray = None
    D_steady: np.ndarray = None
    T_c: np.ndarray = None
    nonlinear_steady: bool = False     # linearised with a nonlinear steady model (K_steady, D_steady hold all its loads)
    #: (2n + n_a, k) A's position columns on structure.rigid_motions, exact (the structure's from
    #: its rigid_stiffness): A[:, :n] @ rigid_motions carries the round-off of a stiff tangent
    rigid_position_columns: np.ndarray = None

    @property
    def n_q(self):
        return self.structure.M.shape[0]

    def quasi_steady(self):
        """The same system without the aerodynamic operator's unsteady increment over its steady
        gain (no aerodynamic states, no apparent mass, no wake lag): M q_tt + (D + D_steady) q_t +
        (K + K_steady) q = 0 with the structure's M, K, D, the quasi-steady linearisation of the
        nonlinear steady loads (free flight; the classical stability-derivative model's
        aerodynamics). Only for a system linearised with a nonlinear steady model."""
        if not self.nonlinear_steady:
            raise ValueError("quasi_steady needs a system linearised with a nonlinear steady model")
        s = self.structure
        n = s.M.shape[0]
        A = np.zeros((2 * n, 2 * n))
        E = np.zeros_like(A)
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -(s.K + self.K_steady)
        A[n:, n:] = -(s.D + self.D_steady)
        E[:n, :n] = np.eye(n)
        E[n:, n:] = s.M
        columns = None
        if getattr(s, "rigid_motions", None) is not None:
            columns = np.vstack([np.zeros_like(s.rigid_motions), -(s.rigid_stiffness + self.K_steady @ s.rigid_motions)])
        return replace(self, A=A, E=E, rigid_position_columns=columns)

    def position_columns(self, rigid_ids):
        """(rows of A, k) A's position columns on the rigid-body motions rigid_ids
        (rigid_body_motions' column numbers, structure.rigid_motion_ids), exact
        (rigid_position_columns), or None for a system without them all."""
        s = self.structure
        ids = tuple(getattr(s, "rigid_motion_ids", ()))
        if self.rigid_position_columns is None or not set(rigid_ids) <= set(ids):
            return None
        return self.rigid_position_columns[:, [ids.index(i) for i in rigid_ids]]

    def in_coordinates(self, T, rigid_ids=()):
        """(A, E) in structural coordinates q = T r (n, m): W^T A W, W^T E W with W = diag(T, T, I).
        rigid_ids: for T's first columns, the rigid-body motions they are (position_columns):
        their position columns then come from rigid_position_columns, exact."""
        n = self.n_q
        na = self.A.shape[0] - 2 * n
        W = sl.block_diag(T, T, np.eye(na))
        A, E = W.T @ self.A @ W, W.T @ self.E @ W
        columns = self.position_columns(rigid_ids) if rigid_ids else None
        if columns is not None:
            k = len(rigid_ids)
            s = self.structure
            motions = s.rigid_motions[:, [s.rigid_motion_ids.index(i) for i in rigid_ids]]
            if not np.allclose(T[:, :k], motions, rtol=0.0, atol=1e-9 * np.abs(motions).max()):
                raise ValueError("in_coordinates: T's first columns are not the structure's rigid-body motions")
            A[:, :k] = W.T @ columns
        return A, E

    def eigen(self, shift=0.1234, vectors=True, refine=False):
        """Finite eigenvalues (k,) and eigenvectors (nz, k) of the coupled system.

        Shift-invert to a standard problem, (A - s E)^-1 E z = mu z with lambda = s + 1/mu:
        infinite eigenvalues of a singular E (massless rotations) map to mu = 0 and are
        dropped; several times faster than the QZ algorithm on the pencil.

        refine: iterative refinement of the solve, its residual's stiffness product nearly exact
        (shift_invert_refined). A free-flying aircraft's flight modes (0.1 1/s) beside its
        stiffest structural terms (axial, 1e10 N/m) make A - s E ill-conditioned: the plain
        solve's round-off moves the phugoid and short period by up to 2e-5 (relative; another
        shift moves them as much), the refined one's by about 1e-10; it costs about half an
        eigen-solve more (benchmarks/flight_eigen_refinement.py)."""
        if refine:
            S = shift_invert_refined(self.A, self.E, self.n_q, shift)
        else:
            S = np.linalg.solve(self.A - shift * self.E, self.E)
        if vectors:
            mu, Z = sl.eig(S, overwrite_a=True, check_finite=False)
        else:
            mu, Z = sl.eigvals(S, overwrite_a=True, check_finite=False), None
        keep = np.abs(mu) > 1e-10 * np.abs(mu).max()
        lam = shift + 1.0 / mu[keep]
        return lam, (Z[:, keep] if vectors else None)


def shift_invert_refined(A, E, n, shift, max_iterations=4):
    """S = (A - s E)^-1 E by LU and iterative refinement: the residual E - (A - s E) S with the
    stiffness block's product A[n:2n, :n] S[:n] (the large entries) nearly exact (split_product),
    the rest in double precision; stops when a correction no longer shrinks."""
    B = A - shift * E
    lu = sl.lu_factor(B, check_finite=False)
    S = sl.lu_solve(lu, E, check_finite=False)
    K_block = B[n:2 * n, :n]
    rest = B.copy()
    rest[n:2 * n, :n] = 0.0
    previous = np.inf
    for _ in range(max_iterations):
        residual = (E - rest @ S).astype(np.longdouble)
        residual[n:2 * n] -= split_product(K_block, S[:n])
        dS = sl.lu_solve(lu, residual.astype(np.float64), check_finite=False)
        size = np.abs(dS).max()
        if size >= previous:
            break
        S = S + dS
        previous = size
        if size <= 1e-12 * np.abs(S).max():      # the next would be below round-off
            break
    return S


def _slices(X, axis, count, rho):
    """X (2-D) as a sum of `count` float64 slices, each with at most 53 - rho significant bits
    relative to the largest entry of its row (axis=1) or column (axis=0), and the remainder."""
    out = []
    rest = X.copy()
    for _ in range(count):
        mu = np.abs(rest).max(axis=axis, keepdims=True)
        sigma = np.where(mu > 0, np.ldexp(1.0, (np.ceil(np.log2(np.where(mu > 0, mu, 1.0))) + rho).astype(int)), 0.0)
        head = (rest + sigma) - sigma
        out.append(head)
        rest = rest - head
    return out, rest


def split_product(X, Y, count=3):
    """X @ Y (np.longdouble) to about 2^-64 of |X| |Y| with float64 matrix products (error-free
    splitting, Ozaki et al. 2012): X by rows and Y by columns into slices whose pairwise products
    and their sums over the inner dimension k are exact in double precision; the slice products
    summed in extended precision."""
    k = X.shape[1]
    rho = int(np.ceil((53 + np.log2(max(k, 2))) / 2))
    xs, x_rest = _slices(X, 1, count, rho)
    ys, y_rest = _slices(Y, 0, count, rho)
    out = np.zeros((X.shape[0], Y.shape[1]), dtype=np.longdouble)
    for i, a in enumerate(xs):
        for j, b in enumerate(ys):
            if i + j < count + 1:
                out += a @ b
    # the remainders (below 2^(-count (53 - rho)) of the scales) in double precision
    out += x_rest @ Y + sum(xs) @ y_rest
    return out


def static_aeroelastic(coupling, settings: StaticSettings = None, flow=None):
    """Nonlinear static aeroelastic equilibrium (gravity and other loads included) at `flow`
    (FlowCondition; default: the coupling's present one; the coupling stays at it), stepping the
    dynamic pressure with the load factor. Returns the StaticResult; a step that does not
    converge raises SolverError naming the speed, the load step and the residual (near or past
    static divergence, the tangent stiffness becomes singular). The equilibrium is left as the
    model's initial state and returned as `result.state`."""
    if flow is not None:
        coupling.set_flow(flow)
    # Exudyn's loads Jacobian would differentiate every strip load separately (one aerodynamic
    # evaluation per strip and coordinate); the aerodynamic stiffness is added instead through a
    # system-Jacobian user function (see aero_jacobian_function).
    settings = settings or StaticSettings(n_steps=10)
    settings.compute_loads_jacobian = False
    # a failing aeroelastic solve should fail fast (it is often a sign of divergence), not creep
    settings.min_step = max(settings.min_step, 0.05)
    jacobian = aero_jacobian_function(coupling)
    coupling.model.mbs.SetSystemJacobianUserFunction(jacobian)
    try:
        with coupling.held_aero_states(), coupling.aero_mode("steady"):
            return _follow_geometry(coupling, settings, _solve_with_restart(coupling, settings),
                                    jacobian.strip_jacobians)
    except LatticeFoldError:
        raise   # names the solution and its speed already
    except SolverError as error:
        raise SolverError(f"static aeroelastic solution at V = {coupling.flow.speed:g} m/s: {error} "
                          f"(q_dyn reached {error.load_factor * 0.5 * coupling.flow.density * coupling.flow.speed ** 2:.4g} Pa; "
                          f"beyond static divergence no equilibrium exists; otherwise refine the load steps)",
                          step=error.step, load_factor=error.load_factor, residual=error.residual,
                          partial=error.partial) from None
    finally:
        coupling.model.mbs.SetSystemJacobianUserFunction(0)


#: outer iterations (lattice rebuilt on the converged shape) before a static solution is given up
MAX_GEOMETRY_ITERATIONS = 20


def _follow_geometry(coupling, settings, result, strip_jacobians):
    """Fixed point of the deformed-geometry aerodynamics: while the converged shape lies more than
    the operator's tolerance from the shape its lattice was built on, rebuild the lattice on the
    converged shape and solve again from it (Newton on the structure with the lattice frozen, one
    load step; its aerodynamic Newton stiffness keeps the strip Jacobians of the first solve, the
    steady gain is the new one: the Jacobian only steers Newton, the residual decides).
    Records coupling.aero_geometry and the outer iterations in result.aero_geometry."""
    model = coupling.model
    iterations = 0
    while True:
        model.mbs.systemData.SetODE2Coordinates(result.q, CFG.Current)
        if not coupling.follow_geometry(CFG.Current, where=f"static aeroelastic solution at V = "
                                                          f"{coupling.flow.speed:g} m/s"):
            break
        iterations += 1
        if iterations > MAX_GEOMETRY_ITERATIONS:
            raise SolverError(f"the deformed shape did not settle within {MAX_GEOMETRY_ITERATIONS} lattice rebuilds "
                              f"(tolerance {coupling.aero_geometry['rebuild_tolerance']:g} chords)",
                              step=1, load_factor=1.0, partial=result)
        model.set_state(result.state)
        model.mbs.SetSystemJacobianUserFunction(aero_jacobian_function(coupling, strip_jacobians))
        try:
            again = solve_static(model, replace(settings, n_steps=1))
        except SolverError:
            model.set_state(result.state)
            again = solve_static(model, replace(settings))
        coordinates = np.array(result.coordinates, dtype=float)
        if coordinates.size:
            coordinates[-1] = again.q
        result = StaticResult(result.load_factors, coordinates, result.newton_iterations + again.newton_iterations,
                              again.q)
    result.aero_geometry = dict(coupling.aero_geometry, geometry_iterations=iterations)
    return result


def _solve_with_restart(coupling, settings):
    """solve_static from the warm start; if that fails, once more from the undeformed state
    with four times the load steps (the previous solution may lie outside Newton's reach)."""
    try:
        return solve_static(coupling.model, settings)
    except SolverError:
        zero = np.zeros(coupling.model.n_ode2)
        coupling.model.set_state(SystemState(q=zero, q_t=zero))
        coupling.model.mbs.SetSystemJacobianUserFunction(aero_jacobian_function(coupling))
        return solve_static(coupling.model, replace(settings, n_steps=4 * settings.n_steps))


def aero_jacobian_function(coupling, strip_jacobians=None):
    """Exudyn system-Jacobian user function adding the aerodynamic stiffness d(f_aero)/dq of
    the steady loads (kinematic part G D_ss T_q, from the strip Jacobians of the initial
    state or the given strip_jacobians (T_q, T_v), scaled by the load factor) to the static
    Newton Jacobian (RHS convention). The function's `strip_jacobians` are the (T_q, T_v) used."""
    import exudyn as exu
    model = coupling.model
    n_ode2 = model.n_ode2
    free = np.setdiff1d(np.arange(n_ode2), model.fixed_coordinates)
    T_q, T_v = coupling.strip_input_jacobians(free)[:2] if strip_jacobians is None else strip_jacobians
    N = coupling.n_strips
    G = np.hstack([-T_v[:N].T, T_v[N:].T])
    K_aero = np.zeros((n_ode2, n_ode2))
    K_aero[np.ix_(free, free)] = G @ coupling.D_ss @ T_q
    size = model.mbs.systemData.SystemSize()
    rows, cols = np.nonzero(K_aero)
    values = K_aero[rows, cols]

    def jacobian(mbs, t, factor_ode2, factor_ode2_t, factor_ode1):
        mc = exu.MatrixContainer()
        triplets = np.column_stack([rows, cols, (factor_ode2 * float(np.clip(t, 0.0, 1.0))) * values])
        mc.SetWithSparseMatrix(triplets, numberOfRows=size, numberOfColumns=size, useDenseMatrix=False)
        return mc

    jacobian.strip_jacobians = (T_q, T_v)
    return jacobian


def linearise_coupled(coupling, state=None, structure=None, flow=None, load_map=None):
    """CoupledLinearSystem of coupling's model about `state` (SystemState, e.g. the `.state` of
    a static aeroelastic or trim result; default: the model's initial state) at `flow`
    (FlowCondition; default: the coupling's present one; the coupling stays at it). structure: the
    LinearStructure of this state with the aerodynamics off, reused when the steady strip loads
    there are zero (then it does not depend on the flow: a sweep about an unloaded state).
    load_map: (G, T_c) of an earlier linearisation about the same state and flow direction with
    zero steady loads (its system's .G, .T_c), reused likewise: with the loads zero, G holds only
    the strips' kinematics, which do not depend on the speed."""
    if flow is not None:
        coupling.set_flow(flow)
    model = coupling.model
    if state is not None:
        model.set_state(state)
    state = model.state()
    model.mbs.systemData.SetODE2Coordinates(state.q, CFG.Current)
    # the operator of the deformed state linearised about (a static solution left it there)
    coupling.follow_geometry(CFG.Current, where=f"linearisation at V = {coupling.flow.speed:g} m/s")
    with coupling.aero_mode("steady"):
        u0 = coupling.kinematics()
    y0 = coupling.D_ss @ u0
    N = coupling.n_strips
    # Kutta-Joukowski loads (deformed rule) have a chordwise part F_c = -F_n w_ref / (V . c)
    kutta_joukowski = coupling.steady_model is None and coupling.relative_speed_loads
    y_frozen = np.concatenate([y0, coupling.chordwise_load_part(y0, u0)]) if kutta_joukowski else y0
    # zero steady loads (undeformed, zero incidence) carry no geometric stiffness: skip them;
    # a nonlinear steady model has its geometric stiffness in steady_load_derivatives
    frozen = np.any(y0) and coupling.steady_model is None
    # a free body's rigid-body columns are those of the state in equilibrium with all its loads:
    # the nonlinear steady loads, off in the structure's linearisation, are balanced too
    steady_loads = None
    if coupling.steady_model is not None and getattr(model, "body_node", None) is not None:
        steady_loads = steady_load_vector(coupling, state)
    if structure is not None and not frozen:
        lin = structure
    else:
        with coupling.aero_mode("frozen" if frozen else "off", y_frozen=y_frozen):
            lin = linearise_structure(model, include_loads=True, balanced_loads=steady_loads)
    # the Jacobians in the reduced coordinates (through T when joints tie a lifting member's nodes)
    coords = lin.coordinates
    T_q, T_v, _ = coupling.strip_input_jacobians(coords, state)
    # the loads of the operator outputs y (with Kutta-Joukowski loads, their chordwise part too;
    # a nonlinear steady model's increments act along the normals)
    if load_map is not None and not frozen and not np.any(y0):
        G, T_c = load_map
    else:
        G, T_c = coupling.generalised_load_map(coords, state, T_v, u0)
    ss = coupling.ss
    n, na = lin.M.shape[0], ss.n_states
    # with enable_unsteady the acceleration part of E du/dt is already in the structure's mass
    M_eff = lin.M if coupling.added_mass_object is not None else lin.M - G @ ss.E @ T_v
    if coupling.steady_model is None:
        K_qs, D_qs = np.zeros((n, n)), np.zeros((n, n))
        if frozen:
            K_qs = -G @ steady_geometry_derivative(coupling, coords, state, u0)
        if kutta_joukowski and frozen:
            K_kj, D_kj = _kutta_joukowski_direction_derivatives(coupling, coords, state, T_q, T_v, T_c, u0, y0)
            K_qs, D_qs = K_qs + K_kj, D_qs + D_kj
        if coupling.trefftz_drag_loads and frozen:
            K_qs = K_qs + _induced_drag_geometry_stiffness(coupling, coords, state, y0)
        D_eff = lin.D + D_qs - G @ (ss.D @ T_v + ss.E @ T_q)
        operator_stiffness = G @ ss.D @ T_q
        K_eff = lin.K + K_qs - operator_stiffness
        K_rest = K_qs - operator_stiffness
    else:
        # nonlinear steady loads: their stiffness and damping by central differences of the
        # full RHS (aero on minus aero off, so the structural round-off cancels); the linear
        # operator adds only its unsteady increment over the steady gain
        K_qs, D_qs = steady_load_derivatives(coupling, coords, state)
        if lin.T is not None:
            # the joints turning with the structure under the steady loads they pass on (the
            # structure above was linearised with the aerodynamics off): a lifting surface on a
            # joined or rigid member
            loads = steady_load_vector(coupling, state) if steady_loads is None else steady_loads
            K_qs = K_qs - joint_geometric_stiffness(model, lin.T, loads)
        dD = ss.D - coupling.D_ss
        D_eff = lin.D + D_qs - G @ (dD @ T_v + ss.E @ T_q)
        operator_stiffness = G @ dD @ T_q
        K_eff = lin.K + K_qs - operator_stiffness
        K_rest = K_qs - operator_stiffness
    columns = None
    if lin.rigid_motions is not None:
        R = lin.rigid_motions
        columns = np.vstack([np.zeros_like(R), -(lin.rigid_stiffness + K_rest @ R),
                             ss.B @ (T_q @ R) if na else np.zeros((0, R.shape[1]))])
    I = np.eye(n)
    A = np.zeros((2 * n + na, 2 * n + na))
    E = np.zeros_like(A)
    A[:n, n:2 * n] = I
    A[n:2 * n, :n] = -K_eff
    A[n:2 * n, n:2 * n] = -D_eff
    E[:n, :n] = I
    E[n:2 * n, n:2 * n] = M_eff
    if na:
        A[n:2 * n, 2 * n:] = G @ ss.C
        A[2 * n:, :n] = ss.B @ T_q
        A[2 * n:, n:2 * n] = ss.B @ T_v
        A[2 * n:, 2 * n:] = ss.A
        E[2 * n:, 2 * n:] = np.eye(na)
    return CoupledLinearSystem(A=A, E=E, structure=lin, T_q=T_q, T_v=T_v, G=G, y0=y0, speed=coupling.flow.speed,
                               aero_geometry=coupling.aero_geometry, K_steady=K_qs, D_steady=D_qs, T_c=T_c,
                               nonlinear_steady=coupling.steady_model is not None, rigid_position_columns=columns)


def _kutta_joukowski_direction_derivatives(coupling, free, state, T_q, T_v, T_c, u0, y0):
    """(K, D) (n, n): stiffness and damping of the steady Kutta-Joukowski loads' direction at fixed
    operator outputs y0 (their change with y is G's): F = F_n s n + F_c c with s = (V - v) . c /
    (V . c) (normal force and moment; ds/dq_t = -T_c / (V . c)) and F_c = -F_n w_ref / (V . c)
    (dF_c = -F_n (dw_ref - w_ref d(V . c) / (V . c)) / (V . c)); the rotation of n and c with the
    sections at frozen F_n, F_c is the frozen-load geometric stiffness. Generalised forces by
    virtual power: -T_v(w_ref)^T along n, T_v(w_slope)^T about e_p, T_c^T along c."""
    N = coupling.n_strips
    V_c = coupling.frames().chord_G @ coupling.flow.velocity_G
    T_Vc = coupling.chord_airspeed_jacobian(free, state)
    G_normal = np.hstack([-T_v[:N].T, T_v[N:].T])
    F_n, w_ref = y0[:N], u0[:N]
    D = G_normal @ ((y0 / np.concatenate([V_c, V_c]))[:, None] * np.vstack([T_c, T_c])) \
        + T_c.T @ ((F_n / V_c)[:, None] * T_v[:N])
    K = T_c.T @ ((F_n / V_c)[:, None] * T_q[:N] - (F_n * w_ref / V_c ** 2)[:, None] * T_Vc)
    return K, D


def member_shape_derivative(coupling, free, state, n_rows, evaluate, h=1e-6):
    """d evaluate()/dq (n_rows, n_free) at `state` by central differences in the coordinates of
    coupling's member (zero columns for the others), the model's current coordinates set to each
    perturbed shape while evaluate() runs and restored after."""
    member_coordinates = set(coupling.geometry.coordinate_indices().tolist())
    return coordinate_derivative(coupling.model, free, state.q, n_rows, evaluate, h, member_coordinates)


def _induced_drag_geometry_stiffness(coupling, free, state, y0, h=1e-6):
    """K (n, n) of the Trefftz-plane induced drag along the free stream at fixed operator outputs
    y0 (its change with y is in G): -T_e^T dD/dq, dD/dq by central differences of the drag on the
    perturbed shape (the strip circulation F_n / (rho (V . c) b) with the sections' chords, the
    trailing edge of a lattice built on that shape); T_e the strips' velocity Jacobian along the
    free stream (the generalised forces of a force along it)."""
    operator = coupling.operator
    e_V = coupling.flow.velocity_G / coupling.flow.speed
    dD = member_shape_derivative(
        coupling, free, state, coupling.n_strips,
        lambda: coupling.induced_drag(y0, coupling.frames(), operator.lattice_on(operator.geometry.sections(CFG.Current))),
        h)
    T_e = coupling.chordwise_velocity_jacobian(free, state, e_V)
    return -T_e.T @ dD


def steady_geometry_derivative(coupling, free, state, u0, h=1e-6):
    """dy/dq (2N, n_free) of the steady strip loads y = D_ss(geometry(q)) u0 at fixed strip inputs
    u0: how the lattice's shape at `state` changes the steady loads (the steady circulation's
    perturbation: the bound segments' rotation and stretch in rho Gamma0 (V x dl), the changed
    influence coefficients and collocation normals; the rotation of the loads with the sections is
    the frozen-load geometric stiffness, the change of u the kinematic part). Central differences
    of operators rebuilt on the member's perturbed shape; zero (2N, n_free) for an operator that
    does not follow the deformed geometry (strip theory, the 'reference' rule)."""
    n2 = 2 * coupling.n_strips
    out = np.zeros((n2, np.shape(free)[-1]))
    operator = coupling.operator
    if getattr(operator, "steady_gain_on", None) is None or operator.rule.geometry != "deformed":
        return out
    return member_shape_derivative(coupling, free, state, n2,
                                   lambda: coupling.steady_gain_on(operator.geometry.sections(CFG.Current)) @ u0, h)


def steady_load_derivatives(coupling, free, state, h_q=1e-5, h_v=1e-4):
    """K_a = -d(f_aero)/dq and D_a = -d(f_aero)/dq_t (n_free x n_free, in the coordinates `free`:
    indices or directions, perturbation_directions) of the steady
    aerodynamic generalised forces at `state` (SystemState, at rest), by central differences of
    Exudyn's RHS with the aerodynamics in its steady mode minus the same with it off.

    The right-hand sides are evaluated with the elastic forces off (BeamModel.elastic_forces_off):
    with them the difference carried their round-off, eps |f_elastic| / h (the Helios' axial
    stiffness 1e10 N); without them only the loads and the inertia's velocity terms remain, and
    the steady minus off difference leaves the aerodynamics (gravity and the other loads cancel
    to their own round-off). What is left is the round-off of the loads themselves (a lattice
    solve: about 5e-11 N on the Helios), over the step: the nonlinear steady VLM's K_a changes by
    2.1e-7 / 2.1e-8 / 2.1e-9 of its largest entry from h_q = 1e-7 to 1e-6 to 1e-5 to 1e-4 (exactly
    1/h: no truncation error seen), and the phugoid of the Helios' half and full models, 4.7e-6
    apart at h_q = 1e-6, is 4.0e-7 apart at 1e-5 and 3.8e-7 at 1e-4 (the rest is not the step;
    h_v = 1e-5 / 1e-4 / 1e-3: 1.5e-6 / 4.0e-7 / 3.7e-7). The strip theory's loads are smooth at
    1e-5 (a linear thrust response of the flying wing, tests/test_flight_response.py: 2.61e-4 /
    2.62e-4 / 1.68e-4 from its modal reference at h_q = 1e-6 / 1e-5 / 1e-4)."""
    sd = coupling.model.mbs.systemData
    q0 = np.array(state.q, dtype=float)
    v0 = np.zeros_like(q0)
    directions = perturbation_directions(free, q0.size)
    n = directions.shape[1]
    K, D = np.zeros((n, n)), np.zeros((n, n))
    try:
        with coupling.model.elastic_forces_off():
            for k in range(n):
                for step, (out, use_q) in ((h_q, (K, True)), (h_v, (D, False))):
                    e = step * directions[:, k]
                    diff = 0.0
                    for m, sign in (("steady", 1.0), ("off", -1.0)):
                        with coupling.aero_mode(m):
                            if use_q:
                                d = nonlinear_rhs(coupling, q0 + e, v0) - nonlinear_rhs(coupling, q0 - e, v0)
                            else:
                                d = nonlinear_rhs(coupling, q0, v0 + e) - nonlinear_rhs(coupling, q0, v0 - e)
                        diff = diff + sign * d
                    # generalised forces on the coordinates (T^T f with joints)
                    out[:, k] = -(directions.T @ diff) / (2 * step)
    finally:
        sd.SetODE2Coordinates(q0, CFG.Current)
        sd.SetODE2Coordinates_t(v0, CFG.Current)
    return K, D


def steady_load_vector(coupling, state):
    """(n_ode2,) the steady aerodynamic generalised forces at `state` (at rest): the ODE2
    right-hand side with the aerodynamics steady minus off (the elastic forces off, as in
    steady_load_derivatives)."""
    v0 = np.zeros_like(np.asarray(state.q, dtype=float))
    parts = []
    with coupling.model.elastic_forces_off():
        for mode in ("steady", "off"):
            with coupling.aero_mode(mode):
                parts.append(nonlinear_rhs(coupling, state.q, v0))
    coupling.model.mbs.systemData.SetODE2Coordinates_t(v0, CFG.Current)
    return parts[0] - parts[1]


def nonlinear_rhs(coupling, q, q_t):
    """Full nonlinear ODE2 right-hand side (structure + all loads, aerodynamics in its current
    mode) at coordinates q, q_t (n_ode2,), as Exudyn evaluates it: M q_tt = rhs."""
    return ode2_rhs(coupling.model.mbs, q, q_t)
