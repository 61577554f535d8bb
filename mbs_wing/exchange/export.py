"""`mbs-wing export`: the exchange data (format.py) of one analysis of a case: model,
reference state, linearised structure in the nodal basis, eigen-solution; for flutter analyses
the coupled descriptor system at the flutter point, the aerodynamic operator and the sweep; for
flight_modes analyses the free-free structure and the coupled free-flight system about trim
(trim supports released), the trim values and the identified phugoid / short period."""
import numpy as np
import exudyn as exu
from scipy.spatial.transform import Rotation

from .. import __version__
from ..errors import InputError
from ..physics.model import build_model
from ..physics.linear import linearise_structure
from ..physics.modes import eigen_ode2
from ..progress import QUIET
from .format import VERSION
from .nodal import nodal_basis, reference_state

CFG = exu.ConfigurationType
SUPPORTED = ("static", "modes", "flutter", "flight_modes", "dynamic", "prescribed_root_motion", "gust_response")


def model_data(case, model, basis):
    """Model variables (format group 'model') of a built model and its nodal basis."""
    names = list(model.members)
    node_index = {int(n): i for i, n in enumerate(basis.nodes)}
    R0 = [np.asarray(model.mbs.GetNodeOutput(int(n), exu.OutputVariableType.RotationMatrix,
                                             CFG.Reference)).reshape(3, 3) for n in basis.nodes]
    r0 = [np.asarray(model.mbs.GetNodeOutput(int(n), exu.OutputVariableType.Position, CFG.Reference))
          for n in basis.nodes]
    conn, length, stiff, mass, inertia, cg = [], [], [], [], [], []
    for h in model.members.values():
        for k, sec in enumerate(h.sections):
            conn.append([node_index[int(h.nodes[k])], node_index[int(h.nodes[k + 1])]])
            length.append(h.axis.element_lengths[k])
            stiff.append(sec.stiffness)
            mass.append(sec.mass_per_length)
            inertia.append(sec.inertia)
            cg.append(sec.cg_offset)
    pm_node, pm_mass, pm_off, pm_J = [], [], [], []
    for pm in model.spec.point_masses:
        h = model.members[pm.member]
        pm_node.append(node_index[int(h.nodes[h.nearest_node(pm.s, "point_mass.s")])])
        pm_mass.append(pm.mass)
        pm_off.append(pm.offset_S)
        pm_J.append(np.zeros((3, 3)) if pm.inertia_S is None else pm.inertia_S)
    dependent = np.zeros(0, int) if basis.dependent is None else basis.dependent
    fixed = np.setdiff1d(np.arange(basis.n_dof), np.union1d(basis.free, dependent))
    data = dict(member_names=names, node_member=[names.index(m) for m in basis.node_member],
                node_position=np.array(r0), node_arc_length=basis.s, node_frame=np.array(R0),
                element_nodes=np.array(conn, dtype=int), element_length=np.array(length),
                element_stiffness=np.array(stiff), element_mass_per_length=np.array(mass),
                element_inertia=np.array(inertia), element_cg_offset=np.array(cg),
                point_mass_node=np.array(pm_node, dtype=int), point_mass_mass=np.array(pm_mass, dtype=float),
                point_mass_offset=np.array(pm_off, dtype=float).reshape(-1, 3),
                point_mass_inertia=np.array(pm_J, dtype=float).reshape(-1, 3, 3),
                fixed_dof=fixed, free_dof=basis.free)
    if dependent.size:
        data.update(dependent_dof=dependent, dependency=basis.dependency)
    if case.has_aero:
        aero = case.aero_spec()
        surfaces = case.lifting_surfaces(model, aero)
        first_element = dict(zip(names, np.cumsum([0] + [len(model.members[m].elements) for m in names])))
        elements, chords, refs = [], [], []
        for member, chord, ref, *_ in surfaces:
            elements.append(first_element[member] + np.arange(len(model.members[member].elements)))
            chords.append(0.5 * (chord[:-1] + chord[1:]))
            refs.append(0.5 * (ref[:-1] + ref[1:]))
        data.update(aero_member=aero.member, strip_element=np.concatenate(elements), strip_chord=np.concatenate(chords),
                    strip_reference_axis_chord=np.concatenate(refs), air_density=aero.density,
                    flow_direction=np.asarray(aero.flow_direction, dtype=float))
    return data


def structure_data(model, lin, basis, n_modes):
    """Reference state, nodal M, D, K, T and the eigen-solution of (K, M) (n_modes lowest)."""
    u, phi = reference_state(model, basis)
    M, D, K = basis.matrix(lin.M), basis.matrix(lin.D), basis.matrix(lin.K)
    w2, X = eigen_ode2(lin.M, lin.K, n_lowest=n_modes)
    k = min(n_modes, w2.size)
    w = np.sign(w2[:k]) * np.sqrt(np.abs(w2[:k]))
    shapes = basis.vectors(X[:, :k])
    shapes = shapes / np.abs(shapes).max(axis=0)
    return dict(ref_displacement=u, ref_rotation=phi, M=M, D=D, K=K, exudyn_coordinate=basis.exudyn_free, T=basis.T,
                eigenvalues=np.where(w2[:k] >= 0, 1j * np.sqrt(np.abs(w2[:k])), np.sqrt(np.abs(w2[:k]))),
                frequencies_rad_s=np.abs(w), mode_shape=shapes)


def coupled_data(system, basis):
    """E, A of a CoupledLinearSystem in the nodal basis (z = [x, x_t, x_a]), its eigenvalues
    (Im >= 0, ascending frequency), their structural shares (stability.eigen_with_shares) and
    nodal eigenvectors (displacement part)."""
    from ..physics.stability import eigen_with_shares
    n = system.n_q
    na = system.A.shape[0] - 2 * n
    Ti = np.linalg.inv(basis.T)
    P_inv = np.eye(2 * n + na)      # z_exudyn = P_inv z_nodal
    P_inv[:n, :n] = Ti
    P_inv[n:2 * n, n:2 * n] = Ti
    L = np.eye(2 * n + na)          # row scaling: kinematic rows by T, dynamic rows by T^-T
    L[:n, :n] = basis.T
    L[n:2 * n, n:2 * n] = Ti.T
    E, A = L @ system.E @ P_inv, L @ system.A @ P_inv
    lam, Z, share = eigen_with_shares(system)
    keep = lam.imag >= -1e-9
    lam, Z, share = lam[keep], Z[:, keep], share[keep]
    order = np.argsort(np.abs(lam.imag) + 1e-9 * np.abs(lam))
    lam, Z, share = lam[order], Z[:, order], share[order]
    shapes = basis.vectors(Z[:n])
    big = np.abs(shapes).max(axis=0)
    shapes = shapes / np.where(big > 0, big, 1.0)
    return dict(E=E, A=A, state_block_names=["x", "x_t", "x_a"], state_block_sizes=np.array([n, n, na]),
                eigenvalues=lam, frequencies_rad_s=np.abs(lam.imag), mode_shape=shapes,
                eigen_structural_share=np.real(share))


def aero_data(coupling, system, basis, state):
    """The aerodynamic operator (coupling.ss at the system's speed) with named inputs / outputs,
    the strip Jacobians T_q, T_v and the generalised-force matrix G in the nodal basis, and the
    nonlinear steady-load stiffness / damping (physics.aeroelastic.steady_load_derivatives,
    recomputed about `state` as linearise_coupled does), so that format.py's aero_D_steady_part
    formula rebuilds the coupled E, A. The model must be in the configuration of the
    linearisation (supports as they were then)."""
    from ..physics.aeroelastic import steady_load_derivatives
    ss, N, n = coupling.ss, coupling.n_strips, system.n_q
    Ti = np.linalg.inv(basis.T)
    if coupling.steady_model is None:
        # the deformed lattice's steady-circulation and force-direction terms (zero otherwise)
        K_s, D_s, D0 = basis.matrix(system.K_steady), basis.matrix(system.D_steady), np.zeros((2 * N, 2 * N))
    else:
        K_s, D_s = steady_load_derivatives(coupling, system.structure.coordinates, state)
        K_s, D_s, D0 = basis.matrix(K_s), basis.matrix(D_s), np.asarray(coupling.D_ss, dtype=float)
    na = ss.n_states
    panels = panel_data(getattr(coupling.operator, "lattice", None))
    return dict(**panels, aero_speed=float(system.speed), aero_A=np.asarray(ss.A, dtype=float).reshape(na, na),
                aero_B=np.asarray(ss.B, dtype=float).reshape(na, 2 * N),
                aero_C=np.asarray(ss.C, dtype=float).reshape(2 * N, na), aero_D=np.asarray(ss.D, dtype=float),
                aero_E=np.asarray(ss.E, dtype=float),
                aero_input_names=[f"w_ref[{j + 1}]" for j in range(N)] + [f"w_slope[{j + 1}]" for j in range(N)],
                aero_output_names=[f"F_n[{j + 1}]" for j in range(N)] + [f"M_p[{j + 1}]" for j in range(N)],
                strip_T_q=system.T_q @ Ti, strip_T_v=system.T_v @ Ti, strip_G=Ti.T @ system.G,
                strip_steady_load=np.asarray(system.y0, dtype=float), aero_K_steady=K_s, aero_D_steady=D_s,
                aero_D_steady_part=D0, aero_mass_in_M=int(coupling.added_mass_object is not None))


def panel_data(lattice):
    """The VLM discretisation of an aero.lattice.Lattice (empty for strip theory): panel corners
    (n_panels, 4, 3) in G in the order leading-inboard, leading-outboard, trailing-outboard,
    trailing-inboard of each panel's geometric quadrilateral (per surface, chordwise rows of
    spanwise panels, as the lattice orders its panels), collocation points, unit normals, areas
    and the strip (1-based) each panel belongs to."""
    if lattice is None:
        return {}
    corners = []
    for surface in lattice.surfaces:
        g = np.asarray(surface.panel_grid_G, dtype=float)
        quad = np.stack([g[:-1, :-1], g[:-1, 1:], g[1:, 1:], g[1:, :-1]], axis=2)   # (M, Ns, 4, 3)
        corners.append(quad.reshape(-1, 4, 3))
    return dict(panel_corners=np.concatenate(corners), panel_collocation=np.asarray(lattice.colloc_G, dtype=float),
                panel_normal=np.asarray(lattice.normal_G, dtype=float), panel_area=np.asarray(lattice.area, dtype=float),
                panel_strip=np.asarray(lattice.panel_strip, dtype=int))


def rebuild_coupled(data):
    """E, A of the coupled system from an exchange dict's structural M, D, K and aero blocks, by
    the formula documented at aero_D_steady_part (what a bespoke code does with an export)."""
    M, D, K = data["M"], data["D"], data["K"]
    G, Tq, Tv = data["strip_G"], data["strip_T_q"], data["strip_T_v"]
    dD = data["aero_D"] - data["aero_D_steady_part"]
    K_eff = K + data["aero_K_steady"] - G @ dD @ Tq
    D_eff = D + data["aero_D_steady"] - G @ (dD @ Tv + data["aero_E"] @ Tq)
    M_eff = M - (1 - int(data["aero_mass_in_M"])) * G @ data["aero_E"] @ Tv
    n, na = M.shape[0], data["aero_A"].shape[0]
    A, E = np.zeros((2 * n + na, 2 * n + na)), np.zeros((2 * n + na, 2 * n + na))
    A[:n, n:2 * n] = E[:n, :n] = np.eye(n)
    A[n:2 * n, :n], A[n:2 * n, n:2 * n], E[n:2 * n, n:2 * n] = -K_eff, -D_eff, M_eff
    if na:
        A[n:2 * n, 2 * n:] = G @ data["aero_C"]
        A[2 * n:, :n], A[2 * n:, n:2 * n], A[2 * n:, 2 * n:] = data["aero_B"] @ Tq, data["aero_B"] @ Tv, data["aero_A"]
        E[2 * n:, 2 * n:] = np.eye(na)
    return E, A


def _settings(case, name):
    from ..pipeline import effective_settings
    if name not in case.analyses:
        raise InputError("--analysis", f"unknown analysis {name!r}; analyses: {', '.join(case.analyses)}")
    settings, _ = effective_settings(case, name, studies=False)
    if settings["type"] not in SUPPORTED:
        raise InputError("--analysis", f"export supports analyses of type {', '.join(SUPPORTED)}; "
                         f"{name!r} is a {settings['type']!r} analysis")
    return settings


def build_exchange(case, name, elements=None, n_modes=None, model_kind=None, progress=QUIET, condition=None):
    """Exchange data (dict of format variables) of analysis `name` of case. elements: element
    count of the analysis' member (default: the case's mesh, a flutter analysis' own `elements`;
    not for flight_modes); n_modes:
    eigenpairs exported (default: the analysis' n_modes, 10 for static and flight_modes);
    model_kind: aerodynamic model of a flutter / flight_modes analysis (default: a flutter
    analysis' first model; for flight_modes strip if it has it); condition: flight condition of a flight_modes analysis
    (default: its first)."""
    from ..analyses.structure_fields import static_settings
    from ..physics.static import solve_static
    settings = _settings(case, name)
    kind = settings["type"]
    head = dict(format_version=VERSION, case_name=case.name, analysis=name, analysis_type=kind,
                producer=f"mbs-wing {__version__}")
    if kind in ("static", "modes"):
        member = case.report_member(settings)
        loads = settings["loads"] if kind == "static" else (settings["preload"] or {})
        model = build_model(case.model_spec(static_loads=loads, elements=elements, member=member))
        state = solve_static(model, static_settings(settings)).state if loads else None
        lin = linearise_structure(model, state=state)
        basis = nodal_basis(model, lin.free, lin.T)
        n = n_modes or settings.get("n_modes") or 10
        data = {**head, **model_data(case, model, basis), **structure_data(model, lin, basis, n)}
        if kind == "modes":
            from ..physics.modes import classify
            data["mode_labels"] = [classify(model, lin.expand(np.linalg.solve(basis.T, data["mode_shape"][basis.free, j])))[1]
                                   for j in range(data["mode_shape"].shape[1])]
        return data
    if kind in RESPONSE:
        return _response_exchange(case, name, settings, head, elements, n_modes, progress)
    if kind == "gust_response":
        return _gust_exchange(case, name, settings, head, elements, n_modes, model_kind, progress)
    if kind == "flight_modes":
        return _flight_exchange(case, name, settings, head, elements, n_modes, model_kind, condition)
    return _flutter_exchange(case, name, settings, head, elements, n_modes, model_kind, progress)


def _model_kind(settings, name, model_kind, prefer=None):
    kind = model_kind or (prefer if prefer in settings["models"] else settings["models"][0])
    if kind not in settings["models"]:
        raise InputError("--model", f"analysis {name!r} has the models {', '.join(settings['models'])}, not {kind!r}")
    return kind


def _flight_exchange(case, name, settings, head, elements, n_modes, model_kind, condition):
    """Trim at one condition, the free-free linearisation about it (trim supports released:
    the rigid-body modes are in M, K), the coupled free-flight system and its flight modes, at the
    analysis' mesh (its `elements`, or --elements)."""
    from ..analyses.flight_modes import selected_conditions
    kind = _model_kind(settings, name, model_kind, prefer="strip")
    flight = case.flight_spec()
    conditions = selected_conditions(case, name, settings)
    if condition is None:
        cond = conditions[0]
    else:
        cond = flight.condition(condition, "--condition")
    ff = case.free_flight(cond, kind=kind, elements=elements or settings.get("elements"))   # the analysis' mesh
    trim = ff.trim(flight.trim)
    system = ff.linearise(trim.state)
    modes, phugoid, short = ff.flight_modes(system, reference_length=ff.coupling.reference_length,
                                            max_frequency=settings["max_frequency"])
    model = ff.model
    ff.supports_active(False)
    try:
        model.mbs.systemData.SetODE2Coordinates(trim.state.q, CFG.Current)
        basis = nodal_basis(model, system.structure.free, system.structure.T)
        structure = structure_data(model, system.structure, basis, n_modes or 10)
        aero = aero_data(ff.coupling, system, basis, trim.state)
        rigid = basis.vectors(ff.rigid_body_modes(system))
        data = {**head, **model_data(case, model, basis)}
    finally:
        ff.supports_active(True)
    structure.update(coupled_data(system, basis))
    nan = complex(float("nan"), float("nan"))
    data.update(structure)
    data.update(aero)
    data.update(aero_model=kind, ref_speed=float(system.speed), flight_condition=cond.name, trim_alpha=trim.alpha,
                trim_thrust=trim.thrust, rigid_body_modes=rigid,
                phugoid_eigenvalue=phugoid.eigenvalue if phugoid else nan,
                short_period_eigenvalue=short.eigenvalue if short else nan)
    names = list(ff.control_gains)
    data.update(control_names=names, trim_control_deflection=np.array([trim.controls[k] for k in names]),
                control_strip_gain=np.array([ff.control_gains[k] for k in names]).reshape(-1, ff.coupling.n_strips))
    if "flap" in trim.controls:
        data.update(trim_flap=trim.flap)
    return data


def _flutter_exchange(case, name, settings, head, elements, n_modes, model_kind, progress):
    from dataclasses import replace
    from ..analyses.base import speed_range
    from ..physics.aeroelastic import static_aeroelastic, linearise_coupled
    from ..physics.stability import sweep
    from ..physics.static import StaticSettings
    kind = _model_kind(settings, name, model_kind)
    speeds = speed_range(settings, f"analyses.{name}")
    static = StaticSettings(n_steps=settings["static_steps"])
    cp = case.coupling(kind, elements=elements or settings.get("elements"))   # default: the analysis' mesh
    task = progress.task(f"{kind} sweep", len(speeds))
    sw = sweep(cp, speeds, n_modes=settings["n_modes"], static_settings=static, progress=task.update)
    speed = sw.flutter.speed if sw.flutter is not None else float(sw.speeds[-1])
    state = static_aeroelastic(cp, replace(static), flow=replace(cp.flow, speed=speed)).state
    system = linearise_coupled(cp, state)
    model = cp.model
    basis = nodal_basis(model, system.structure.free, system.structure.T)
    n = n_modes or settings["n_modes"]
    structure = structure_data(model, system.structure, basis, n)
    structure.update(coupled_data(system, basis))
    structure.update(aero_data(cp, system, basis, state))
    nan = float("nan")
    data = {**head, **model_data(case, model, basis), **structure, "ref_speed": speed, "aero_model": kind,
            "sweep_speeds": sw.speeds, "sweep_eigenvalues": sw.eigenvalues, "sweep_labels": list(sw.labels),
            "flutter_speed": sw.flutter.speed if sw.flutter else nan,
            "flutter_frequency_rad_s": sw.flutter.frequency_rad_s if sw.flutter else nan,
            "divergence_speed": sw.divergence.speed if sw.divergence else nan}
    return data


# ---------------------------------------------------------------------- response analyses
RESPONSE = ("dynamic", "prescribed_root_motion")


def _root_loads(model, constraints):
    """(force (3,), moment (3,)) in G that the clamp's coordinate constraints exert on the wing
    at the current step: force at the root node, moment about the root node's current position.
    The constraint forces on the Tait-Bryan angle coordinates are generalised forces Q = G^T m
    (omega_G = G d(angles)), so m = G^-T Q with G at the root node's current angles."""
    from ..physics.modes import tait_bryan_xyz_rate_matrix
    mbs = model.mbs
    node = constraints[0][0]
    Q = np.zeros(6)
    for _, c, obj in constraints:
        # Exudyn's constraint force acts on the node coordinate with the opposite sign
        Q[c] -= float(np.ravel(mbs.GetObjectOutput(obj, exu.OutputVariableType.Force))[0])
    ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"))[3:]
    q = np.asarray(mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates, CFG.Current))[3:]
    G = tait_bryan_xyz_rate_matrix(ref + q)
    return Q[:3], np.linalg.solve(G.T, Q[3:])


def _node_motion(model, nodes):
    """(n_nodes, 3) displacements in G and (n_nodes, 3) rotation vectors in G (R = exp(phi) R0)
    of the current configuration (nodal.reference_state)."""
    u, phi = [], []
    OVT = exu.OutputVariableType
    for node in nodes:
        node = int(node)
        u.append(np.asarray(model.mbs.GetNodeOutput(node, OVT.Position, CFG.Current))
                 - np.asarray(model.mbs.GetNodeOutput(node, OVT.Position, CFG.Reference)))
        R = np.asarray(model.mbs.GetNodeOutput(node, OVT.RotationMatrix, CFG.Current)).reshape(3, 3)
        R0 = np.asarray(model.mbs.GetNodeOutput(node, OVT.RotationMatrix, CFG.Reference)).reshape(3, 3)
        phi.append(Rotation.from_matrix(R @ R0.T).as_rotvec())
    return np.array(u), np.array(phi)


def _clamped_root(case, model, root_member=None):
    """(root node, its six coordinate constraints, nodal basis of the free coordinates) of a model
    whose root node is held in all six coordinates (InputError otherwise)."""
    held = list(model.constraint_objects)
    root_node = model.members[root_member or case.root_member].nodes[0]
    clamp = [x for x in held if x[0] == root_node]
    if len({c for _, c, _ in clamp}) != 6:
        raise InputError("--analysis", "export of a response run needs the root node held in all six coordinates "
                         "(clamp or prescribed root motion as a boundary condition)")
    free = np.setdiff1d(np.arange(model.n_ode2), [model.mbs.GetNodeODE2Index(n) + c for n, c, _ in held])
    return root_node, clamp, nodal_basis(model, free)


def response_data(case, model, dynamic, member, head, progress=QUIET, structure=None, root_member=None):
    """Model variables and the time histories of a response run of `model` (from its initial
    state; dynamic: DynamicSettings): time, nodal displacements and rotation vectors in G, the
    clamp reaction (force and moment on the wing at the root node, in G) of the root member's
    clamp constraints (all six coordinates of one node), the tip node of `member`. structure:
    optional (LinearStructure, state) about which M, D, K and modes are exported as well."""
    from ..physics.dynamic import simulate
    root_node, clamp, basis = _clamped_root(case, model, root_member)
    data = {**head, **model_data(case, model, basis)}
    if structure is not None:
        lin, n_modes = structure
        data.update(structure_data(model, lin, basis, n_modes))
    outputs = {"motion": lambda m: np.stack(_node_motion(m, basis.nodes)),
               "root": lambda m: np.stack(_root_loads(m, clamp))}
    history = simulate(model, dynamic, outputs=outputs, record_coordinates=True,
                       progress=progress.task("time integration", 1))
    motion, root = history.data["motion"], history.data["root"]
    tip = int(np.nonzero(basis.nodes == model.members[member].nodes[-1])[0][0])
    data.update(time=history.t, time_node_displacement=motion[:, 0], time_node_rotation=motion[:, 1],
                time_root_force=root[:, 0], time_root_moment=root[:, 1], time_tip_node=tip,
                time_root_node=int(np.nonzero(basis.nodes == root_node)[0][0]))
    return data


def _response_exchange(case, name, settings, head, elements, n_modes, progress):
    from ..analyses.structure_fields import static_settings
    from ..physics.dynamic import DynamicSettings
    from ..physics.static import solve_static
    if elements is not None:
        raise InputError("--elements", "response exports use the case's mesh (refine [members] instead)")
    dynamic = DynamicSettings(t_end=settings["t_end"], step_size=settings["step_size"],
                              spectral_radius=settings["spectral_radius"],
                              relative_tolerance=settings["relative_tolerance"])
    if settings["type"] == "dynamic":
        member = case.report_member(settings)
        preload = settings["preload"] or {}
        state = None
        if preload:
            state = solve_static(build_model(case.model_spec(static_loads=preload)), static_settings(settings)).state
        model = build_model(case.model_spec(static_loads=preload, dynamic_loads=settings["loads"]))
        if state is not None:
            model.set_state(state)
        lin = linearise_structure(model, state=model.state())
        data = response_data(case, model, dynamic, member, head, progress, structure=(lin, n_modes or 10))
        return data
    from ..analyses.prescribed_root_motion import root_motion_functions
    from ..physics.linear_response import rigid_motion_initial_state
    member = settings["member"] or case.root_member
    functions = root_motion_functions(settings)
    model = build_model(case.model_spec(prescribed_root=(functions, "boundary")))
    model.set_state(rigid_motion_initial_state(model, member, functions))
    return response_data(case, model, dynamic, member, head, progress, root_member=member)


def _gust_exchange(case, name, settings, head, elements, n_modes, model_kind, progress):
    """A gust_response analysis (its main gust, not the tuned family): the model, the coupled
    descriptor system about the static aeroelastic state at the analysis' speed, and the time
    histories of the nonlinear run (nodal displacements and rotation vectors in G, the clamp
    reaction), as for the other response analyses."""
    from ..analyses.gust_response import gust_field
    from ..physics.response import gust_response
    from ..physics.static import StaticSettings
    if elements is not None:
        raise InputError("--elements", "response exports use the case's mesh (refine [members] instead)")
    kind = _model_kind(settings, name, model_kind)
    cp = case.coupling(kind, speed=settings["speed"])
    model = cp.model
    root_node, clamp, basis = _clamped_root(case, model)
    # scalar outputs (the linear counterpart linearises them); the clamp reaction only from the
    # nonlinear run (a reaction is not a function of the coordinates alone)
    sd, cache = model.mbs.systemData, {}

    def now(m):
        """Node motion (n_nodes, 6) and clamp reaction (6,) of the current coordinates, once each."""
        key = (np.asarray(sd.GetODE2Coordinates()).tobytes(), np.asarray(sd.GetODE2Coordinates_t()).tobytes())
        if cache.get("key") != key:
            u, phi = _node_motion(m, basis.nodes)
            cache.update(key=key, motion=np.hstack([u, phi]), root=np.concatenate(_root_loads(m, clamp)))
        return cache

    outputs = {f"motion_{i}_{j}": (lambda m, i=i, j=j: float(now(m)["motion"][i, j]))
               for i in range(len(basis.nodes)) for j in range(6)}
    outputs.update({f"root_{j}": (lambda m, j=j: float(now(m)["root"][j])) for j in range(6)})
    gust = settings["gust"]
    field, x_start = gust_field(cp, gust, gust["amplitude"], gust["gradient_length"])
    n_steps = int(round(settings["t_end"] / settings["step_size"]))
    task = progress.task(f"{kind} gust response", n_steps)
    r = gust_response(cp, field, settings["t_end"], settings["step_size"], settings["n_chord"], outputs=outputs,
                      relative_tolerance=settings["relative_tolerance"], progress=task.update,
                      static_settings=StaticSettings(n_steps=settings["static_steps"]))
    n_nodes = len(basis.nodes)
    motion = np.transpose(np.array([[r.nonlinear[f"motion_{i}_{j}"] for j in range(6)] for i in range(n_nodes)]),
                          (2, 0, 1))                      # (k, n_nodes, 6)
    root = np.stack([r.nonlinear[f"root_{j}"] for j in range(6)], axis=1)
    system = r.system
    data = {**head, **model_data(case, model, basis), "ref_speed": float(settings["speed"])}
    data.update(structure_data(model, system.structure, basis, n_modes or 10))
    data.update(coupled_data(system, basis))
    tip = int(np.nonzero(basis.nodes == model.members[cp.member].nodes[-1])[0][0])
    data.update(time=r.t_nonlinear, time_node_displacement=motion[:, :, :3], time_node_rotation=motion[:, :, 3:],
                time_root_force=root[:, :3], time_root_moment=root[:, 3:], time_tip_node=tip,
                time_root_node=int(np.nonzero(basis.nodes == root_node)[0][0]))
    return data
