"""Linearised structural matrices of a built model about its initial state (set the static
solution as initial state first, `StaticSettings.update_initial`).

Uses a solver object's Jacobian, which (unlike `exudyn.solver.ComputeLinearizedSystem`)
includes the derivatives of user-function and follower loads. Coordinates held by constant
constraints (clamps, symmetry) are eliminated; the remaining ones are `free`. Coordinates of
nodes held rigidly to another node (joined members, `BeamModel.rigid_links`) are eliminated
too: they follow their master node through the linearised joint, q = T q_free (`reduction`).
"""
from dataclasses import dataclass

import numpy as np
import exudyn as exu
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix


@dataclass
class LinearStructure:
    """M, K, D (n_free x n_free) in the free ODE2 coordinates `free` (indices into the full
    ODE2 vector of size n_ode2). Equation: M q_tt + D q_t + K q = f."""

    M: np.ndarray
    K: np.ndarray
    D: np.ndarray
    free: np.ndarray
    n_ode2: int
    T: np.ndarray = None    # (n_ode2, n_free) with q = T q_free when joints tie coordinates, else None
    #: a free-floating body's admissible rigid-body motions (rigid_body_motions' column numbers,
    #: their columns (n_free, k) and K's exact action on them (n_free, k), rigid_body_tangent)
    rigid_motion_ids: tuple = ()
    rigid_motions: np.ndarray = None
    rigid_stiffness: np.ndarray = None

    @property
    def coordinates(self):
        """The free coordinates as Jacobians take them (aero_geometry.perturbation_directions):
        the indices `free`, or T when joints tie coordinates (a joined node moves with its master)."""
        return self.free if self.T is None else self.T

    def expand(self, x_free):
        """Full ODE2 vector(s) from free-coordinate vector(s) x_free (n_free,) or (n_free, k)."""
        x_free = np.asarray(x_free)
        if self.T is not None:
            return self.T @ x_free
        out = np.zeros((self.n_ode2,) + x_free.shape[1:], dtype=x_free.dtype)
        out[self.free] = x_free
        return out

    def generalised(self, f):
        """Generalised force(s) on the free coordinates of full ODE2 force vector(s) f (n_ode2,)
        or (n_ode2, k): T^T f (f[free] without joints)."""
        f = np.asarray(f)
        return f[self.free] if self.T is None else self.T.T @ f


def initialised_solver(mbs):
    """A static solver object initialised on mbs (dense linear algebra, no files), for Jacobians
    and right-hand sides at given states."""
    ss = exu.SimulationSettings()
    ss.linearSolver.solverType = exu.LinearSolverType.EXUdense
    ss.staticSolver.verboseMode = 0
    ss.solution.file.write = False
    solver = exu.MainSolverStatic()
    # with aerodynamic ODE1 states Exudyn warns on every initialisation that its static solver
    # is untested with ODE1 equations: only mass matrix, Jacobians and RHS are used here
    printing = exu.config.printToConsole
    exu.config.printToConsole = False
    try:
        solver.InitializeSolver(mbs, ss)
    finally:
        exu.config.printToConsole = printing
    return solver


def structural_matrices(model, include_loads=True):
    """Full (n_ode2 x n_ode2) mass M, stiffness K = -d(rhs)/dq and damping D = -d(rhs)/dq_t of
    model about its initial state, as numpy arrays."""
    mbs = model.mbs
    n = model.n_ode2
    solver = initialised_solver(mbs)
    solver.ComputeMassMatrix(mbs)
    M = np.array(solver.GetSystemMassMatrix())[:n, :n]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=-1.0, scalarFactor_ODE2_t=0.0, scalarFactor_ODE1=0.0,
                                  computeLoadsJacobian=int(include_loads))
    K = np.array(solver.GetSystemJacobian())[:n, :n]
    solver.ComputeJacobianODE2RHS(mbs, scalarFactor_ODE2=0.0, scalarFactor_ODE2_t=-1.0, scalarFactor_ODE1=0.0,
                                  computeLoadsJacobian=int(include_loads))
    D = np.array(solver.GetSystemJacobian())[:n, :n]
    if model.section_connectors:
        shadow = model.connector_system()
        sd = mbs.systemData
        q = np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial))
        q_t = np.array(sd.GetODE2Coordinates_t(exu.ConfigurationType.Initial))
        dK, dD = shadow.jacobian_correction(q, q_t)
        K += dK
        D += dD
    return M, K, D


class ConnectorSystem:
    """The section connectors of a model (stiffness couplings and damping) alone, on copies of
    their nodes in a separate Exudyn system, for an accurate tangent.

    Exudyn differentiates connectors by forward differences (about 1e-8 of the largest entry:
    frequencies off by up to 2e-4), and the intrinsic connector's tangent is unsymmetric about
    a deformed state. `jacobian_correction` returns the central-difference Jacobian of the
    connectors' right-hand side minus Exudyn's own, to be added to the full system's Jacobian.
    Every connector joins two neighbouring nodes of a member, so nodes three apart are
    perturbed together (graph colouring): 2 x 6 x 3 right-hand sides per derivative, however
    fine the mesh."""

    def __init__(self, model):
        import exudyn.itemInterface as eii
        self.SC = exu.SystemContainer()
        self.mbs = self.SC.AddSystem()
        main = model.mbs
        self.main_index, self.colour, member = [], [], []
        nodes = {}
        for i_member, handle in enumerate(model.members.values()):
            for k, node in enumerate(handle.nodes):
                member.append(i_member)
                ref = main.GetNodeParameter(node, "referenceCoordinates")
                nodes[int(node)] = self.mbs.AddNode(eii.NodeRigidBodyRxyz(referenceCoordinates=list(ref)))
                self.main_index.append(model.node_coordinate_indices(node))
                self.colour.append(k % 3)
        for obj in model.section_connectors:
            item = main.GetObject(obj)
            markers = []
            for m in item["markerNumbers"]:
                markers.append(self.mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=nodes[int(main.GetMarker(m)["nodeNumber"])])))
            self.mbs.AddObject(eii.ObjectConnectorRigidBodySpringDamper(
                markerNumbers=markers, stiffness=item["stiffness"], damping=item["damping"], offset=item["offset"],
                useIntrinsicFormulation=True))
        self.mbs.Assemble()
        self.main_index = np.concatenate(self.main_index)
        self.colour = np.repeat(np.array(self.colour), 6)
        self.member = np.repeat(np.array(member), 6)
        self.solver = initialised_solver(self.mbs)
        self.lengths = np.array([main.GetObject(obj)["offset"][0] for obj in model.section_connectors])

    def _set(self, q, q_t):
        sd = self.mbs.systemData
        sd.SetODE2Coordinates(q, exu.ConfigurationType.Current)
        sd.SetODE2Coordinates_t(q_t, exu.ConfigurationType.Current)

    def _rhs(self, q, q_t):
        self._set(q, q_t)
        self.solver.ComputeODE2RHS(self.mbs)
        return np.array(self.solver.GetSystemResidual())[:q.size]

    def _exudyn_jacobian(self, q, q_t, factor_q, factor_v):
        self._set(q, q_t)
        self.solver.ComputeJacobianODE2RHS(self.mbs, scalarFactor_ODE2=factor_q, scalarFactor_ODE2_t=factor_v,
                                           scalarFactor_ODE1=0.0, computeLoadsJacobian=0)
        return np.array(self.solver.GetSystemJacobian())[:q.size, :q.size]

    def _central(self, q, q_t, velocity, h):
        """-d(rhs)/dq (or /dq_t) by coloured central differences."""
        n = q.size
        node = np.arange(n) // 6
        J = np.zeros((n, n))
        for component in range(6):
            for colour in range(3):
                cols = np.nonzero((self.colour == colour) & (np.arange(n) % 6 == component))[0]
                e = np.zeros(n)
                e[cols] = h
                if velocity:
                    d = self._rhs(q, q_t + e) - self._rhs(q, q_t - e)
                else:
                    d = self._rhs(q + e, q_t) - self._rhs(q - e, q_t)
                # each row belongs to one node; it sees the perturbed node among its neighbours
                for j in cols:
                    rows = np.nonzero((np.abs(node - node[j]) <= 1) & (self.member == self.member[j]))[0]
                    J[rows, j] = -d[rows] / (2 * h)
        return J

    def jacobian_correction(self, q_main, q_t_main):
        """(dK, dD) (n_ode2 x n_ode2 of the main model): central-difference stiffness and
        damping of the connectors minus Exudyn's forward-difference ones, at the main model's
        coordinates q_main, q_t_main."""
        idx = self.main_index
        q, q_t = q_main[idx], q_t_main[idx]
        h = 1e-6 * max(1.0, float(np.max(self.lengths)))
        K = self._central(q, q_t, False, h) - self._exudyn_jacobian(q, q_t, -1.0, 0.0)
        D = self._central(q, q_t, True, h) - self._exudyn_jacobian(q, q_t, 0.0, -1.0)
        n = q_main.size
        dK, dD = np.zeros((n, n)), np.zeros((n, n))
        ix = np.ix_(idx, idx)
        dK[ix], dD[ix] = K, D
        return dK, dD


def linearise_structure(model, include_loads=True, state=None, balanced_loads=None):
    """LinearStructure of model about `state` (SystemState; default: the model's initial
    state), constrained coordinates eliminated. With the loads included, a model with a
    free-floating body also carries the tangent's exact action on its admissible rigid-body
    motions (rigid_body_tangent; products of K with them carry K's round-off), of the state in
    equilibrium with its loads and balanced_loads ((n_ode2,) loads beyond the model's own in the
    current mode, e.g. the steady aerodynamics; None: none)."""
    if state is not None:
        model.set_state(state)
    M, K, D = structural_matrices(model, include_loads)
    n = M.shape[0]
    free, T = reduction(model)
    if T is None:
        ix = np.ix_(free, free)
        lin = LinearStructure(M=M[ix], K=K[ix], D=D[ix], free=free, n_ode2=n)
    else:
        lin = LinearStructure(M=T.T @ M @ T, K=T.T @ K @ T - joint_geometric_stiffness(model, T), D=T.T @ D @ T,
                              free=free, n_ode2=n, T=T)
    if include_loads and getattr(model, "body_node", None) is not None:
        lin.rigid_motion_ids, lin.rigid_motions, lin.rigid_stiffness = exact_rigid_body_stiffness(model, lin, balanced_loads)
    return lin


#: step of the exact rigid motions (rad, or m per metre of the model's extent): the elastic forces
#: are turned exactly, the loads' central difference is O(h^2)
RIGID_MOTION_STEP = 1e-3


def rigid_body_motions(model, q, pivot_G):
    """(n_ode2, 6) first-order rigid-body motions of all member nodes about ODE2 coordinates q:
    translations along x_G, y_G, z_G and rotations about x_G, y_G, z_G through pivot_G (the node
    displacements and Tait-Bryan xyz angle changes)."""
    from .modes import tait_bryan_xyz_rate_matrix
    mbs = model.mbs
    R = np.zeros((q.size, 6))
    for node in {n for h in model.members.values() for n in h.nodes}:
        idx = model.node_coordinate_indices(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        r = ref[:3] + q[idx[:3]]
        rate = tait_bryan_xyz_rate_matrix(ref[3:] + q[idx[3:]])
        for axis in range(3):
            e = np.eye(3)[axis]
            R[idx[axis], axis] = 1.0
            R[idx[:3], 3 + axis] = np.cross(e, r - pivot_G)
            R[idx[3:], 3 + axis] = np.linalg.solve(rate, e)
    return R


def rigidly_moved_coordinates(model, q, pivot_G, motion, h):
    """ODE2 coordinates of the whole model moved rigidly from q by the finite motion `motion`
    (rigid_body_motions' column: 0-2 a translation by h m, 3-5 a rotation by h rad through
    pivot_G): node positions and orientations exactly moved, angles on the branch of q's."""
    from exudyn.rigidBodyUtilities import RotationMatrix2RotXYZ
    mbs = model.mbs
    moved = np.array(q, dtype=float)
    C_h = np.asarray(RotXYZ2RotationMatrix(h * np.eye(3)[motion - 3])) if motion >= 3 else np.eye(3)
    shift = h * np.eye(3)[motion] if motion < 3 else np.zeros(3)
    for node in {n for hd in model.members.values() for n in hd.nodes}:
        idx = model.node_coordinate_indices(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        r = ref[:3] + q[idx[:3]]
        angles = ref[3:] + q[idx[3:]]
        moved[idx[:3]] = pivot_G + C_h @ (r - pivot_G) + shift - ref[:3]
        turned = np.asarray(RotationMatrix2RotXYZ(C_h @ np.asarray(RotXYZ2RotationMatrix(angles))))
        moved[idx[3:]] = angles + (turned - angles + np.pi) % (2 * np.pi) - np.pi - ref[3:]
    return moved


def ode2_rhs(mbs, q, q_t):
    """The ODE2 right-hand side (n,) of mbs (all forces and loads as they are now) at coordinates
    q, q_t (the current configuration is left at them): M q_tt = rhs."""
    sd = mbs.systemData
    solver = initialised_solver(mbs)
    sd.SetODE2Coordinates(np.asarray(q, dtype=float), exu.ConfigurationType.Current)
    sd.SetODE2Coordinates_t(np.asarray(q_t, dtype=float), exu.ConfigurationType.Current)
    solver.ComputeODE2RHS(mbs)
    return np.array(solver.GetSystemResidual())[:len(q)]


def turned_elastic_forces(model, q, q_moved, f_elastic, motion, h):
    """The elastic generalised forces f_elastic (n_ode2,) of coordinates q after the whole model
    moved rigidly to q_moved (rigidly_moved_coordinates' motion and h): the internal forces are
    objective, so each node's force and moment turn with the motion (a translation leaves them),
    F -> C_h F and, on the Tait-Bryan angle coordinates, Q = G(a)^T M -> G(a_moved)^T C_h M
    (G the rate matrix, omega_G = G da/dt)."""
    turned = np.array(f_elastic, dtype=float)
    if motion < 3:
        return turned
    from .modes import tait_bryan_xyz_rate_matrix
    mbs = model.mbs
    C_h = np.asarray(RotXYZ2RotationMatrix(h * np.eye(3)[motion - 3]))
    for node in {n for hd in model.members.values() for n in hd.nodes}:
        idx = model.node_coordinate_indices(node)
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)[3:]
        moment_G = np.linalg.solve(tait_bryan_xyz_rate_matrix(ref + q[idx[3:]]).T, f_elastic[idx[3:]])
        turned[idx[:3]] = C_h @ f_elastic[idx[:3]]
        turned[idx[3:]] = tait_bryan_xyz_rate_matrix(ref + q_moved[idx[3:]]).T @ (C_h @ moment_G)
    return turned


def rigid_body_tangent(model, free, T, motions, pivot_G, q, q_t, balanced_loads=None):
    """-d f_free / d a (n_free, k): the reduced tangent's action on rigid-body motions `motions`
    (rigid_body_motions' columns), by central differences of the reduced right-hand side
    f_free = T(q)^T rhs(q) (rhs[free] without joints) along the exact rigid motions: the loads
    and inertia evaluated on the moved shapes with the elastic forces off
    (BeamModel.elastic_forces_off), the elastic forces those of the state in equilibrium, turned
    with the motion (turned_elastic_forces).

    The state's elastic forces are taken in equilibrium with all its loads: Exudyn's less the
    state's reduced residual r (the right-hand side with balanced_loads, (n_ode2,) the loads
    beyond the model's own in the current mode, e.g. the steady aerodynamics; None: none), spread
    as T (T^T T)^-1 r. A rigid motion would otherwise turn that residual: the Helios flying wing
    trimmed with every stiffness x 1e4 is left with 1.1 N (the static Newton's tolerance on a
    stiff structure), 0.3 % of its rolling stiffness on the rigid motions.

    A stiff structure's tangent from Exudyn acts on a rigid motion as a cancellation of large
    terms, and so does any product with it: with every stiffness x 1e4 the HALE aircraft's
    yawing moment of a rotation about the vertical comes out 1.5 N m/rad off its 758.6 (against
    the steady loads' -758.6 the heading is then not neutral, and the spiral moves by 15 %).
    """
    sd = model.mbs.systemData
    CUR = exu.ConfigurationType.Current
    extent = 1.0
    positions = [np.asarray(model.node_positions(m, exu.ConfigurationType.Initial)) for m in model.members]
    if positions:
        points = np.vstack(positions)
        extent = max(1.0, float(np.max(points.max(axis=0) - points.min(axis=0))))

    def loads_rhs(q_at):
        with model.elastic_forces_off():
            return ode2_rhs(model.mbs, q_at, q_t)

    out = np.zeros((len(free) if T is None else T.shape[1], len(motions)))
    try:
        total = ode2_rhs(model.mbs, q, q_t)
        f_elastic = total - loads_rhs(q)
        if balanced_loads is not None:
            total = total + balanced_loads
        if T is None:
            f_elastic[free] -= total[free]
        else:
            f_elastic -= T @ np.linalg.solve(T.T @ T, T.T @ total)
        for j, motion in enumerate(motions):
            h = RIGID_MOTION_STEP * (extent if motion < 3 else 1.0)
            parts = []
            for step in (h, -h):
                q_moved = rigidly_moved_coordinates(model, q, pivot_G, motion, step)
                f = loads_rhs(q_moved) + turned_elastic_forces(model, q, q_moved, f_elastic, motion, step)
                parts.append(f[free] if T is None else reduction(model, q_moved)[1].T @ f)
            out[:, j] = -(parts[0] - parts[1]) / (2 * h)
    finally:
        sd.SetODE2Coordinates(q, CUR)
        sd.SetODE2Coordinates_t(q_t, CUR)
    return out


def exact_rigid_body_stiffness(model, lin, balanced_loads=None):
    """(ids, R, K_R) of lin's model about its initial state: the admissible rigid-body motions
    through the body node (rigid_body_motions' columns the fixed coordinates allow: all six of a
    free aircraft, three of a symmetric half model, none while the trim supports hold the body),
    their columns R (n_free, k) and the structure's exact K R (rigid_body_tangent, with
    balanced_loads)."""
    sd = model.mbs.systemData
    INI = exu.ConfigurationType.Initial
    q = np.array(sd.GetODE2Coordinates(INI), dtype=float)
    q_t = np.array(sd.GetODE2Coordinates_t(INI), dtype=float)
    pivot_G = np.asarray(model.mbs.GetNodeOutput(model.body_node, exu.OutputVariableType.Position, INI), dtype=float)
    R_full = rigid_body_motions(model, q, pivot_G)
    fixed = model.fixed_coordinates
    ids = tuple(j for j in range(6) if not np.any(np.abs(R_full[fixed, j]) > 1e-12 * np.abs(R_full[:, j]).max()))
    if not ids:
        return (), None, None
    return ids, R_full[lin.free][:, ids], rigid_body_tangent(model, lin.free, lin.T, ids, pivot_G, q, q_t,
                                                             balanced_loads)


def joint_geometric_stiffness(model, T, f=None):
    """(n_free, n_free) -(dT/dq_free)^T f: the part of the reduced tangent of T(q)^T f(q) that
    comes from the joints turning with the structure (f: the right-hand side without joint
    reactions, i.e. the force a slave node passes to its master; default the model's at its
    initial state, or a part of it given as f (n_ode2,), e.g. the aerodynamic loads). Zero in an
    unloaded state; the derivative of T (its joined rows) by central differences along its own
    columns."""
    mbs = model.mbs
    q0 = np.array(mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
    if f is None:
        solver = initialised_solver(mbs)
        solver.ComputeODE2RHS(mbs)
        f = np.array(solver.GetSystemResidual())[:q0.size]
    free, _ = reduction(model, q0)
    dependent, _ = _joined_rows(model, q0)
    if not np.any(f[dependent]):
        return np.zeros((T.shape[1], T.shape[1]))
    h = 1e-6
    G = np.zeros((T.shape[1], T.shape[1]))
    for j in range(T.shape[1]):
        d_rows = (_joined_rows(model, q0 + h * T[:, j])[1] - _joined_rows(model, q0 - h * T[:, j])[1]) / (2 * h)
        G[:, j] = d_rows[:, free].T @ f[dependent]
    return G


def _joined_rows(model, q):
    """(dependent (k,), rows (k, n_ode2)): the ODE2 coordinates of the joined (slave) nodes and
    their rows of the full first-order map q = T_full q (see reduction) about coordinates q."""
    from .modes import tait_bryan_xyz_rate_matrix
    mbs = model.mbs
    n = model.n_ode2

    def angles(node):
        ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)[3:6]
        return ref + q[model.node_coordinate_indices(node)[3:]]

    rows = {}                         # coordinate index -> its row of T_full (dependent coordinates only)
    pending = list(model.rigid_links)
    slaves = {int(link[1]) for link in pending}
    while pending:                    # masters first (a master may itself be a slave of another link)
        ready = [link for link in pending if int(link[0]) not in slaves]
        if not ready:
            raise ValueError("rigid links form a cycle")
        for master, slave, d_M, _ in ready:
            a_m, a_s = angles(master), angles(slave)
            G_m = tait_bryan_xyz_rate_matrix(a_m)
            d_G = np.asarray(RotXYZ2RotationMatrix(a_m)) @ d_M
            skew = np.array([[0.0, -d_G[2], d_G[1]], [d_G[2], 0.0, -d_G[0]], [-d_G[1], d_G[0], 0.0]])
            A = np.zeros((6, 6))
            A[:3, :3] = np.eye(3)
            A[:3, 3:] = -skew @ G_m
            A[3:, 3:] = np.linalg.solve(tait_bryan_xyz_rate_matrix(a_s), G_m)
            i_m, i_s = model.node_coordinate_indices(master), model.node_coordinate_indices(slave)
            master_rows = np.array([rows[i] if i in rows else np.eye(1, n, i)[0] for i in i_m])
            for i, row in zip(i_s, A @ master_rows):
                rows[int(i)] = row
            slaves.discard(int(slave))
        pending = [link for link in pending if int(link[1]) in slaves]
    dependent = np.array(sorted(rows), dtype=int)
    return dependent, np.array([rows[i] for i in dependent])


def reduction(model, q=None):
    """(free, T) of a model about ODE2 coordinates q (default its initial state): the free
    coordinates (not held by constant constraints nor by a rigid link) and T (n_ode2, n_free)
    with q = T q_free to first order (None when the model has no rigid links: q[free] = q_free).

    A slave node held rigidly to its master with offset d (master frame) moves as
    du_s = du_m + dphi x d_G and turns by dphi_s = dphi_m (d_G: the offset turned with the master,
    dphi = G(angles) dangles the rotation increment in G of Tait-Bryan xyz angle changes), so its
    rows of T are [[I, -[d_G]x G_m], [0, G_s^-1 G_m]] times its master's rows. About a loaded
    state the joints' turning adds joint_geometric_stiffness to the reduced tangent."""
    n = model.n_ode2
    fixed = model.fixed_coordinates
    if not model.rigid_links:
        return np.setdiff1d(np.arange(n), fixed), None
    if q is None:
        q = np.array(model.mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
    dependent, rows = _joined_rows(model, q)
    T_full = np.eye(n)
    T_full[dependent] = rows
    free = np.setdiff1d(np.arange(n), np.union1d(fixed, dependent))
    return free, T_full[:, free]
