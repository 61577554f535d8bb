"""Linear structural response helpers: generalised load vectors of point loads, the Newmark
average-acceleration integration of M x'' + D x' + K x = f(t), and the initial state of a
structure rigidly carried by a prescribed root motion."""
import numpy as np
import scipy.linalg as sl
import exudyn as exu
from exudyn.rigidBodyUtilities import RotationMatrix2RotXYZ, RotXYZ2RotationMatrix

from ..errors import InputError
from .model import SystemState
from .modes import tait_bryan_xyz_rate_matrix

CFG = exu.ConfigurationType


def nodal_load_vector(model, lin, point_forces, state=None):
    """Generalised load vector (n_free,) of dead point forces/moments acting at nodes, in the
    free coordinates of lin (LinearStructure), about `state` (default: the model's initial state).

    Forces enter the node's displacement coordinates; moments M_G enter the Tait-Bryan angle
    coordinates as G(angles)^T M_G. Raises InputError for follower loads or loads off a node."""
    b = np.zeros(lin.n_ode2)
    q0 = np.asarray(model.mbs.systemData.GetODE2Coordinates(CFG.Initial) if state is None else state.q)
    for pf in point_forces:
        h = model.members[pf.member]
        i = int(np.argmin(np.abs(h.axis.s - pf.s)))
        if pf.follower or abs(h.axis.s[i] - pf.s) > 1e-9 * h.axis.s[-1] or np.any(pf.offset_S):
            raise InputError(f"loads.{pf.name.split(':')[0]}", "the linearised response supports dead loads "
                             "at nodes on the reference axis only")
        node = h.nodes[i]
        idx = model.node_coordinate_indices(node)
        angles = np.asarray(model.mbs.GetNodeParameter(node, "referenceCoordinates"))[3:] + q0[idx[3:]]
        b[idx[:3]] += pf.force
        b[idx[3:]] += tait_bryan_xyz_rate_matrix(angles).T @ np.asarray(pf.moment, dtype=float)
    return lin.generalised(b)


def newmark_linear(M, D, K, load, t):
    """Integrate M x'' + D x' + K x = load(t) from rest (x = x' = 0) with the average-
    acceleration Newmark rule (trapezoidal; unconditionally stable, no numerical damping).

    t: (k,) equidistant times; load: f(t) -> (n,). Returns x (k, n)."""
    dt = t[1] - t[0]
    n = M.shape[0]
    x, v = np.zeros(n), np.zeros(n)
    a = np.linalg.lstsq(M, load(t[0]) - D @ v - K @ x, rcond=None)[0]
    lu = sl.lu_factor(K + (2.0 / dt) * D + (4.0 / dt ** 2) * M)
    out = np.zeros((t.size, n))
    for k in range(1, t.size):
        rhs = load(t[k]) + M @ ((4.0 / dt ** 2) * x + (4.0 / dt) * v + a) + D @ ((2.0 / dt) * x + v)
        x_new = sl.lu_solve(lu, rhs)
        v_new = (2.0 / dt) * (x_new - x) - v
        a = (4.0 / dt ** 2) * (x_new - x) - (4.0 / dt) * v - a
        x, v = x_new, v_new
        out[k] = x
    return out


def rigid_motion_initial_state(model, member, functions, eps=1e-6):
    """SystemState of the model rigidly carried by the prescribed root motion at t = 0: every node of
    member (and the reference body node, if any) at r0 + u(0) + R(0)(r - r0) with frame R(0) C,
    velocities from central differences of that motion. functions: six f(t) (x, y, z, phi,
    theta, psi) as in PrescribedRootSpec."""
    h = model.members[member]
    r0 = h.axis.r_G[0]
    q = np.array(model.mbs.systemData.GetODE2Coordinates(CFG.Initial))
    v = np.zeros_like(q)

    def pose(t, r, C):
        u = np.array([f(t) for f in functions[:3]])
        R = RotXYZ2RotationMatrix([f(t) for f in functions[3:]])
        return r0 + u + R @ (r - r0), np.asarray(RotationMatrix2RotXYZ(R @ C))

    nodes = list(h.nodes) + ([model.reference_body_node] if model.reference_body_node is not None else [])
    wrap = lambda a: (a + np.pi) % (2 * np.pi) - np.pi  # noqa: E731
    for node in nodes:
        ref = np.asarray(model.mbs.GetNodeParameter(node, "referenceCoordinates"), dtype=float)
        r, angles_ref = ref[:3], ref[3:]
        C = RotXYZ2RotationMatrix(angles_ref)
        p, angles = pose(0.0, r, C)
        (p1, a1), (p0, a0) = pose(eps, r, C), pose(-eps, r, C)
        idx = model.node_coordinate_indices(node)
        q[idx] = np.concatenate([p - r, wrap(angles - angles_ref)])
        v[idx] = np.concatenate([(p1 - p0) / (2 * eps), wrap(a1 - a0) / (2 * eps)])
    return SystemState(q=q, q_t=v)
