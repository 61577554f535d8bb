"""Exudyn node coordinates <-> the nodal basis of the exchange format.

Exudyn's NodeRigidBodyRxyz coordinates per node are [u (3) in G, changes of the Tait-Bryan xyz
angles (3)]. The nodal basis is [u_x, u_y, u_z, theta_x, theta_y, theta_z] in G with theta the
incremental rotation vector: theta_G = G(angles) d(angles) (modes.tait_bryan_xyz_rate_matrix),
so per node x = blockdiag(I, G) q = T q, and the linearised matrices transform by congruence:
M_nodal = T^-T M T^-1 (likewise D, K). At a static equilibrium (zero residual on the free
coordinates) this is the exact tangent in the nodal basis.
"""
from dataclasses import dataclass

import numpy as np
import exudyn as exu
from scipy.spatial.transform import Rotation

from ..errors import InputError
from ..physics.modes import tait_bryan_xyz_rate_matrix

CFG = exu.ConfigurationType


@dataclass
class NodalBasis:
    """nodes: Exudyn node numbers (n_nodes,), member names per node, arc lengths s (n_nodes,);
    coordinate (n_dof,): Exudyn ODE2 index of each nodal DOF; T_full (n_dof, n_dof): nodal DOFs
    from Exudyn coordinates (in `coordinate` order); free (n_free,) nodal DOFs and
    exudyn_free (n_free,) the Exudyn coordinates they map to (the LinearStructure's `free`);
    T (n_free, n_free) with x_free = T q_free."""

    nodes: np.ndarray
    node_member: list
    s: np.ndarray
    coordinate: np.ndarray
    T_full: np.ndarray
    free: np.ndarray
    exudyn_free: np.ndarray
    T: np.ndarray
    dependent: np.ndarray = None     # nodal DOFs of nodes joined rigidly to others (neither free nor fixed)
    dependency: np.ndarray = None    # (n_dependent, n_free): x_dependent = dependency @ x_free

    @property
    def n_dof(self):
        return self.coordinate.size

    def matrix(self, X):
        """Exudyn free-coordinate matrix (M, D, K) -> nodal basis, T^-T X T^-1."""
        Ti = np.linalg.inv(self.T)
        return Ti.T @ X @ Ti

    def vectors(self, q_free):
        """Exudyn free-coordinate vector(s) (n_free,) or (n_free, k) -> full nodal vector(s)
        (n_dof,) / (n_dof, k), fixed DOFs zero."""
        q_free = np.asarray(q_free)
        out = np.zeros((self.n_dof,) + q_free.shape[1:], dtype=np.result_type(q_free, float))
        out[self.free] = self.T @ q_free
        if self.dependent is not None and self.dependent.size:
            out[self.dependent] = self.dependency @ out[self.free]
        return out


def nodal_basis(model, exudyn_free, exudyn_T=None):
    """NodalBasis of a built model about its current configuration; exudyn_free: the free ODE2
    coordinates of its linearisation (LinearStructure.free); exudyn_T: its T (joined members:
    the coordinates of joined nodes from the free ones), whose joined nodes' DOFs become the
    basis' dependent DOFs. InputError when the model has ODE2
    coordinates that are not beam-node coordinates (a free-flying body) or constraints that
    split a node's rotation coordinates."""
    nodes, members, s, coord = [], [], [], []
    seen = set()
    for name, h in model.members.items():
        for node, si in zip(h.nodes, h.axis.s):
            if node in seen:
                continue
            seen.add(node)
            nodes.append(node)
            members.append(name)
            s.append(si)
            coord.extend(model.node_coordinate_indices(node))
    coord = np.array(coord, dtype=int)
    if coord.size != model.n_ode2 or np.unique(coord).size != coord.size:
        raise InputError("--analysis", "export needs a model whose coordinates are all beam-node coordinates "
                         f"({coord.size} of {model.n_ode2}); free-flying bodies are not supported yet")
    q = np.array(model.mbs.systemData.GetODE2Coordinates(CFG.Current))
    n = coord.size
    T_full = np.eye(n)
    for i, node in enumerate(nodes):
        ref = np.asarray(model.mbs.GetNodeParameter(node, "referenceCoordinates"))[3:]
        idx = coord[6 * i + 3:6 * i + 6]
        T_full[6 * i + 3:6 * i + 6, 6 * i + 3:6 * i + 6] = tait_bryan_xyz_rate_matrix(ref + q[idx])
    # nodal DOF d holds Exudyn coordinate coord[d]; position of each Exudyn coordinate in nodal order
    where = np.empty(n, dtype=int)
    where[coord] = np.arange(n)
    cols = where[np.asarray(exudyn_free, dtype=int)]          # nodal-order columns of the free coordinates
    fixed_cols = np.setdiff1d(np.arange(n), cols)
    # round-off couplings (e.g. 1e-17 from a pitch angle of 1e-17 rad at a symmetry-constrained
    # node) are not couplings: below 1e-12 (T is O(1)) they are dropped
    T_full[np.abs(T_full) < 1e-12] = 0.0
    coupled = np.abs(T_full[:, cols]).sum(axis=1) > 0
    free = np.nonzero(coupled)[0]
    if free.size != cols.size or (fixed_cols.size and np.abs(T_full[np.ix_(free, fixed_cols)]).max() > 1e-12):
        raise InputError("--analysis", "the constraints hold only some rotation angles of a node at a non-trivial "
                         "rotation: the free set has no nodal-basis equivalent")
    T = T_full[np.ix_(free, cols)]
    dependent = dependency = None
    if exudyn_T is not None:
        X = T_full @ np.asarray(exudyn_T)[coord, :]            # all nodal DOFs from the free coordinates
        X[np.abs(X) < 1e-12] = 0.0
        dependent = np.setdiff1d(np.nonzero(np.abs(X).sum(axis=1) > 0)[0], free)
        dependency = X[dependent] @ np.linalg.inv(T)
    return NodalBasis(np.array(nodes), members, np.array(s), coord, T_full, free,
                      np.asarray(exudyn_free, dtype=int), T, dependent, dependency)


def reference_state(model, basis):
    """Nodal displacements (n_nodes, 3) in G and rotation vectors (n_nodes, 3) (R = exp(phi) R0)
    of the model's current configuration."""
    u, phi = [], []
    for node in basis.nodes:
        r = np.asarray(model.mbs.GetNodeOutput(int(node), exu.OutputVariableType.Position, CFG.Current))
        r0 = np.asarray(model.mbs.GetNodeOutput(int(node), exu.OutputVariableType.Position, CFG.Reference))
        R = np.asarray(model.mbs.GetNodeOutput(int(node), exu.OutputVariableType.RotationMatrix, CFG.Current)).reshape(3, 3)
        R0 = np.asarray(model.mbs.GetNodeOutput(int(node), exu.OutputVariableType.RotationMatrix,
                                                CFG.Reference)).reshape(3, 3)
        u.append(r - r0)
        phi.append(Rotation.from_matrix(R @ R0.T).as_rotvec())
    return np.array(u), np.array(phi)
