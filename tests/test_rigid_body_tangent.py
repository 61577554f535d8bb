"""The structure's exact action on the rigid-body motions of a free aircraft (linear.rigid_body_tangent),
on the conventional test aircraft of tests/test_free_flight_surfaces.py (wing, fuselage, tail plane,
fin; strip theory) about its undeformed reference state."""
import copy

import numpy as np
import pytest
import exudyn as exu
from exudyn.rigidBodyUtilities import RotXYZ2RotationMatrix

from mbs_wing.physics.linear import linearise_structure, rigidly_moved_coordinates
from mbs_wing.pipeline import validate_case
from test_free_flight_surfaces import conventional_aircraft

CFG = exu.ConfigurationType


def _trimmed(stiffness_factor):
    """(FreeFlight, its linear system about trim) of the aircraft with every stiffness x factor."""
    case = validate_case(copy.deepcopy(conventional_aircraft()))
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0], stiffness_factor=stiffness_factor, kind="strip")
    trim = ff.trim(flight.trim)
    return ff, ff.linearise(trim.state)


@pytest.fixture(scope="module")
def soft():
    return _trimmed(1.0)


@pytest.fixture(scope="module")
def stiff():
    return _trimmed(1e4)


def test_rigid_motion_moves_every_node_exactly(soft):
    """A finite rotation of 0.3 rad about z_G through the body node: node positions and section
    frames turned by the closed-form rotation (to round-off)."""
    ff, _ = soft
    model = ff.model
    mbs = model.mbs
    q0 = np.array(mbs.systemData.GetODE2Coordinates(CFG.Initial))
    pivot = np.asarray(mbs.GetNodeOutput(model.body_node, exu.OutputVariableType.Position, CFG.Initial))
    q = rigidly_moved_coordinates(model, q0, pivot, 5, 0.3)
    C_h = np.asarray(RotXYZ2RotationMatrix([0.0, 0.0, 0.3]))
    for handle in model.members.values():
        for node in handle.nodes:
            idx = model.node_coordinate_indices(node)
            ref = np.asarray(mbs.GetNodeParameter(node, "referenceCoordinates"), float)
            r0, r = ref[:3] + q0[idx[:3]], ref[:3] + q[idx[:3]]
            np.testing.assert_allclose(r, pivot + C_h @ (r0 - pivot), atol=1e-12)
            C0 = np.asarray(RotXYZ2RotationMatrix(ref[3:] + q0[idx[3:]]))
            np.testing.assert_allclose(np.asarray(RotXYZ2RotationMatrix(ref[3:] + q[idx[3:]])), C_h @ C0, atol=1e-12)


def test_rigid_body_columns_equal_the_tangent_of_a_soft_structure(soft):
    """All six motions are admissible in free flight, and on the unstiffened aircraft at trim,
    whose tangent's round-off is small, the exact columns equal Exudyn's tangent times the motions
    (an independent computation of the same derivative). Measured: 1.7e-7 of the largest
    column entry (257 N); tolerance 1e-6."""
    _, system = soft
    lin = system.structure
    assert lin.rigid_motion_ids == (0, 1, 2, 3, 4, 5)
    K_R = lin.rigid_stiffness
    scale = np.abs(K_R).max()
    error = np.abs(K_R - lin.K @ lin.rigid_motions).max() / scale
    print(f"exact columns against the tangent's products: {error:.1e} of {scale:.3g}")
    assert error < 1e-6


def _heading_residual(ff, system, columns):
    """Linearised yawing moment of a rotation about the vertical with the relative wind turned the
    same way (zero analytically: gravity is along the axis, the loads turn with the aircraft), and
    its position part, in the quasi-steady system; columns: its position columns on
    rigid_body_modes (x, z, pitch, y, roll, yaw)."""
    n = system.n_q
    R = ff.rigid_body_modes(system)
    Fq = R.T @ columns[n:2 * n]
    Fv = R.T @ system.A[n:2 * n, n:2 * n] @ R
    V = np.asarray(ff.coupling.flow.velocity_G, dtype=float)
    up = np.array([-V[2], 0.0, V[0]]) / np.linalg.norm(V)
    dV = np.cross(up, V)
    position = np.zeros(6)
    position[4], position[5] = up[0], up[2]
    velocity = np.zeros(6)
    velocity[0], velocity[1], velocity[3] = -dV[0], -dV[2], -dV[1]
    return (Fq @ position + Fv @ velocity)[5], (Fq @ position)[5]


def test_stiffened_aircraft_keeps_its_heading_neutral(stiff):
    """Every stiffness x 1e4: the heading residual of the quasi-steady linearisation with its exact
    rigid-body columns vanishes (closed form: zero). Measured -1.7e-5 N m/rad, 5e-9 of its position
    part (3493 N m/rad); tolerance 3e-8 (with the tangent's products instead: 1.7e-6, printed)."""
    ff, system = stiff
    qs = system.quasi_steady()
    n = qs.n_q
    residual, part = _heading_residual(ff, qs, ff.rigid_position_columns(qs))
    products, _ = _heading_residual(ff, qs, qs.A[:, :n] @ ff.rigid_body_modes(qs))
    print(f"heading residual {residual:.3e} N m/rad of {part:.4g}; with the tangent's products {products:.3e}")
    assert abs(residual) < 3e-8 * abs(part)
