"""Model builder: geometry, frame invariance, centre-of-mass offsets and lumped masses, each
against an independent computation written here."""
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.spatial.transform import Rotation

from mbs_wing.errors import InputError
from mbs_wing.physics.geometry import ArcSegment, StraightSegment, discretise_axis
from mbs_wing.physics.model import MemberSpec, ModelSpec, PointForceSpec, PointMassSpec, build_model
from mbs_wing.physics.modes import compute_modes
from mbs_wing.physics.sections import Section
from mbs_wing.physics.static import StaticSettings, solve_static

PATIL = Section.from_constants(GJ=1e4, EI_flat=2e4, EI_chord=4e6, mass_per_length=0.75, inertia_x=0.1, name="wing")


def beam(direction, chord, n=8, section=PATIL, length=16.0, forces=(), masses=(), gravity=None):
    member = MemberSpec("wing", (0.0, 0.0, 0.0), [StraightSegment(length, tuple(direction), n, "wing")], tuple(chord))
    return build_model(ModelSpec([member], {"wing": section}, clamped=[("wing", 0.0)], point_forces=list(forces),
                                 point_masses=list(masses), gravity_G=gravity))


def test_arc_geometry_is_on_the_circle_with_orthonormal_frames():
    axis = discretise_axis((0, 0, 0), [ArcSegment(100.0, 45.0, (0, 1, 0), 8, "s", start_tangent_G=(1, 0, 0))], (0, -1, 0))
    centre = np.array([0.0, 100.0, 0.0])
    assert np.allclose(np.linalg.norm(axis.r_G - centre, axis=1), 100.0)
    assert axis.s[-1] == pytest.approx(100 * np.pi / 4)
    for C in axis.C_GS:
        assert np.allclose(C.T @ C, np.eye(3)) and np.linalg.det(C) == pytest.approx(1.0)
    # tangent at the tip is rotated by 45 degrees; y_S points to the centre
    assert np.allclose(axis.C_GS[-1][:, 0], [np.cos(np.pi / 4), np.sin(np.pi / 4), 0])
    assert np.allclose(axis.C_GS[-1][:, 1], (centre - axis.r_G[-1]) / 100.0)


def test_builder_errors_name_the_item():
    member = MemberSpec("wing", (0, 0, 0), [StraightSegment(1.0, (1, 0, 0), 2, "nope")], (0, -1, 0))
    with pytest.raises(InputError) as info:
        build_model(ModelSpec([member], {"wing": PATIL}, clamped=[("wing", 0.0)]))
    assert info.value.field == "members.wing.segments[0].section"


def random_rotation(seed):
    return Rotation.random(random_state=seed).as_matrix()


@pytest.mark.parametrize("R", [Rotation.from_euler("z", -90, degrees=True).as_matrix(), random_rotation(3),
                               random_rotation(11)], ids=["along_x", "random_3", "random_11"])
def test_frame_invariance_of_modes_and_static_answer(R):
    """The Patil wing along +y, and the same wing rotated by R: same frequencies (undeformed and
    about the loaded equilibrium) and the rotated static tip displacement, to 1e-6 relative.
    (Modes are only meaningful about an equilibrium: a model with loads but not yet solved is not
    one, and its linearisation depends on the rotation parameters.)"""
    f_ref = compute_modes(beam((0, 1, 0), (1, 0, 0)), 8).frequencies_rad_s
    f_rot = compute_modes(beam(R @ [0, 1, 0], R @ [1, 0, 0]), 8).frequencies_rad_s
    assert np.allclose(f_rot, f_ref, rtol=1e-6, atol=0)
    F_G, M_G = np.array([30.0, 0.0, 400.0]), np.array([0.0, 200.0, 0.0])
    ref = beam((0, 1, 0), (1, 0, 0), forces=[PointForceSpec("wing", 16.0, tuple(F_G), tuple(M_G))])
    rot = beam(R @ [0, 1, 0], R @ [1, 0, 0], forces=[PointForceSpec("wing", 16.0, tuple(R @ F_G), tuple(R @ M_G))])
    settings = StaticSettings(n_steps=5, relative_tolerance=1e-9)
    solve_static(ref, settings)
    solve_static(rot, settings)
    u_ref, u_rot = ref.tip_displacement("wing"), rot.tip_displacement("wing")
    assert np.linalg.norm(u_ref) > 1.0  # geometrically nonlinear
    assert np.linalg.norm(R.T @ u_rot - u_ref) < 1e-6 * np.linalg.norm(u_ref)
    # modes about the loaded equilibrium (the dead moment makes the load stiffness non-symmetric)
    ref = beam((0, 1, 0), (1, 0, 0), forces=[PointForceSpec("wing", 16.0, tuple(F_G), tuple(M_G))])
    rot = beam(R @ [0, 1, 0], R @ [1, 0, 0], forces=[PointForceSpec("wing", 16.0, tuple(R @ F_G), tuple(R @ M_G))])
    solve_static(ref, settings)
    solve_static(rot, settings)
    # (1e-5 here: the deformed-state frequencies carry the static Newton tolerance and the
    # general eigen-solve of a singular mass matrix - massless bending rotations - to ~1e-6)
    f_ref, f_rot = compute_modes(ref, 8).frequencies_rad_s, compute_modes(rot, 8).frequencies_rad_s
    assert np.allclose(f_rot, f_ref, rtol=1e-5, atol=0)


def coupled_bending_torsion_fe(L, EI, GJ, m, I_cg, e, n):
    """Independent clamped-free bending-torsion FE: Hermite cubic flatwise deflection w, linear
    twist theta; kinetic energy 1/2 int m (w_t + e theta_t)^2 + I_cg theta_t^2 (centre of mass
    at chordwise offset e; rotation about the axis lifts it by e theta). Returns sorted w (rad/s)."""
    h = L / n
    kb = EI / h ** 3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                                 [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    mb = m * h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                                 [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    kt = GJ / h * np.array([[1, -1], [-1, 1]])
    mt = (I_cg + m * e * e) * h / 6 * np.array([[2, 1], [1, 2]])
    # coupling int m e w theta: Hermite (w) x linear (theta) shape functions
    xg, wg = np.polynomial.legendre.leggauss(6)
    mc = np.zeros((4, 2))
    for x, wq in zip(0.5 * (xg + 1), 0.5 * wg):
        N = np.array([1 - 3 * x ** 2 + 2 * x ** 3, h * (x - 2 * x ** 2 + x ** 3), 3 * x ** 2 - 2 * x ** 3, h * (x ** 3 - x ** 2)])
        mc += m * e * h * wq * np.outer(N, [1 - x, x])
    ndof = 3 * (n + 1)  # per node: w, w', theta
    K, M = np.zeros((ndof, ndof)), np.zeros((ndof, ndof))
    for k in range(n):
        b = [3 * k, 3 * k + 1, 3 * k + 3, 3 * k + 4]
        t = [3 * k + 2, 3 * k + 5]
        K[np.ix_(b, b)] += kb
        M[np.ix_(b, b)] += mb
        K[np.ix_(t, t)] += kt
        M[np.ix_(t, t)] += mt
        M[np.ix_(b, t)] += mc
        M[np.ix_(t, b)] += mc.T
    free = np.arange(3, ndof)
    w2 = sl.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)], eigvals_only=True)
    return np.sqrt(w2)


def test_centre_of_mass_offset_matches_coupled_bending_torsion_fe():
    L, EI, GJ, m, I_cg, e = 1.0, 100.0, 20.0, 1.0, 0.01, 0.05
    section = Section.from_constants(GJ=GJ, EI_flat=EI, EI_chord=1e5, mass_per_length=m, inertia_x=I_cg,
                                     cg_offset=(e, 0.0), name="wing")
    model = beam((1, 0, 0), (0, -1, 0), n=48, section=section, length=L)
    modal = compute_modes(model, 6)
    ours = np.array([f for f, lab in zip(modal.frequencies_rad_s, modal.labels) if lab in ("flap", "torsion")])[:3]
    expected = coupled_bending_torsion_fe(L, EI, GJ, m, I_cg, e, 200)[:3]
    uncoupled = coupled_bending_torsion_fe(L, EI, GJ, m, I_cg + m * e * e, 0.0, 200)[:3]
    assert np.min(np.abs(uncoupled / expected - 1)) > 0.02, "the offset must matter for the test to mean anything"
    # translational offset mass is lumped at nodes: O(h^2) error, 0.5 % at 48 elements
    assert np.all(np.abs(ours / expected - 1) < 5e-3)


def test_lumped_point_mass_with_offset_matches_rigid_body_statics():
    """Tip mass with its centre of mass off the node, under gravity: force m g at the CG is
    equivalent to m g at the node plus the moment d x m g. Linear Timoshenko cantilever."""
    EI, GJ, GA, mass = 1e4, 5e3, 1e9, 2.0
    section = Section.from_constants(GJ=GJ, EI_flat=EI, EI_chord=EI, GA_chord=GA, GA_flat=GA, EA=1e9,
                                     mass_per_length=1e-6, name="wing")
    d_S = np.array([0.1, 0.2, -0.05])
    g = np.array([0.0, 0.0, -9.81])
    # low-order geometrically exact elements: O(h^2) tip-deflection error, ~0.02 % at 32 elements
    model = beam((1, 0, 0), (0, -1, 0), n=32, section=section, length=1.0, gravity=tuple(g),
                 masses=[PointMassSpec("wing", 1.0, mass, tuple(d_S))])
    solve_static(model, StaticSettings(n_steps=2))
    F = mass * g
    moment = np.cross(d_S, F)  # section frame = G here
    L = 1.0
    w = F[2] * L ** 3 / (3 * EI) + F[2] * L / GA - moment[1] * L ** 2 / (2 * EI)
    twist = moment[0] * L / GJ
    u = model.tip_displacement("wing")
    C0, C = model.node_rotations("wing", configuration=__import__("exudyn").ConfigurationType.Reference)[-1], \
        model.node_rotations("wing")[-1]
    R = C @ C0.T
    assert u[2] == pytest.approx(w, rel=1e-3)
    assert 0.5 * (R[2, 1] - R[1, 2]) == pytest.approx(twist, rel=1e-3)
    assert model.total_mass() == pytest.approx(mass + 1e-6)


@pytest.mark.parametrize("elements, load", [(32, 0.3), (8, 0.05), (8, 1e-4)])
def test_tiny_tip_loads_converge_to_the_linear_cantilever(elements, load):
    """Tiny loads used to stall Newton at its round-off floor (1e-9..1e-8 N for this beam, above
    the absolute tolerance 1e-10 N), failing the solve; the absolute tolerance now follows the
    model's round-off floor. Reference: Euler-Bernoulli P L^3 / (3 EI) plus shear P L / GA (the
    nonlinear correction is of order (P L^2 / EI)^2 <= 4e-5). Measured error: -3.9e-3 / -9.8e-4 /
    -2.4e-4 at 8 / 16 / 32 elements, the elements' O(h^2) error 1 / (4 n^2), the same at 0.05 and
    1e-4 N; tolerance twice that."""
    from mbs_wing.pipeline import load_case
    case = load_case(Path(__file__).resolve().parents[1] / "cases" / "su_cantilever.toml")
    model = build_model(case.model_spec(elements=elements, static_loads={"tip": load}))
    solve_static(model)
    EI, GA, L = 50.0, 1000 * 1250.0, 1.0
    assert model.tip_displacement("beam")[2] == pytest.approx(load * L ** 3 / (3 * EI) + load * L / GA,
                                                              rel=0.5 / elements ** 2)


def test_elastic_forces_off_leaves_only_the_loads_in_the_right_hand_side():
    """BeamModel.elastic_forces_off (the steady-load derivatives difference right-hand sides in
    it): a coupled (connector) section wing under its dead tip load and gravity. Inside, the ODE2
    right-hand side at a deformed state equals the one at the reference state in the translation
    rows (a dead force and gravity do not depend on the shape), where outside the elastic forces
    make it 1e3 times larger; on exit it is restored bit for bit. Measured 0 (tolerance 1e-13 of
    the loads) / 0."""
    import tomllib
    from mbs_wing.physics.aeroelastic import nonlinear_rhs
    from mbs_wing.pipeline import validate_case
    from test_full_span import HALF_WING

    raw = tomllib.loads(HALF_WING)
    raw["root"] = {"type": "clamped", "member": "wing", "s": 0.0}
    raw["environment"] = {"gravity_G": [0.0, 0.0, -9.81]}
    case = validate_case(raw, name="test")
    model = build_model(case.model_spec(static_loads={"tip": 1.0}))      # a dead force_G
    assert model.section_connectors

    class Coupling:   # nonlinear_rhs needs only .model
        pass
    c = Coupling()
    c.model = model
    free = np.setdiff1d(np.arange(model.n_ode2), model.fixed_coordinates)
    q = np.zeros(model.n_ode2)
    q[free] = 1e-3 * np.random.default_rng(0).normal(size=free.size)
    zero = np.zeros_like(q)
    translations = np.concatenate([model.node_coordinate_indices(n)[:3] for n in model.members["wing"].nodes])
    translations = np.intersect1d(translations, free)
    before = nonlinear_rhs(c, q, zero)
    with model.elastic_forces_off():
        loads_deformed, loads_reference = nonlinear_rhs(c, q, zero), nonlinear_rhs(c, zero, zero)
    scale = np.abs(loads_reference).max()
    assert np.abs(loads_deformed[translations] - loads_reference[translations]).max() <= 1e-13 * scale
    assert np.abs(before - loads_deformed).max() > 1e3 * np.abs(loads_deformed).max()
    assert np.array_equal(nonlinear_rhs(c, q, zero), before)
