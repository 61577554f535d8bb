"""Aerodynamics on several members (lifting surfaces) and on joined (attached) members.

Expected numbers come from outside the code under test: the same wing built as one member (no
joints, no surfaces: the long-verified single-member path), and closed-form strip theory for a
stiff wing with a separate tail plane."""
import tomllib
from dataclasses import replace

import numpy as np
import pytest

from conftest import apply_overrides

from mbs_wing.physics.sections import Section
from mbs_wing.physics.geometry import StraightSegment
from mbs_wing.physics.model import ModelSpec, MemberSpec, AttachmentSpec, build_model
from mbs_wing.physics.aero_coupling import AeroCoupling, FlowCondition
from mbs_wing.physics.aeroelastic import static_aeroelastic, linearise_coupled
from mbs_wing.physics.aero_models import make_operator, stacked_operator
from mbs_wing.physics.static import StaticSettings
from mbs_wing.physics.stability import sweep
from mbs_wing.pipeline import validate_case

# Patil, Hodges & Cesnik 2001 wing: half span 16 m, chord 1 m, reference axis at 50 % chord
PATIL = dict(GJ=1.0e4, EI_flat=2.0e4, EI_chord=4.0e6, mass_per_length=0.75, inertia_x=0.1)
RHO = 0.0889


def strip_coupling(model, members, chord, ref_fraction, flow, **options):
    """AeroCoupling over `members` (one strip operator per member, stacked)."""
    providers = [make_operator(model, m, "strip", chord, ref_fraction, **options) for m in members]
    n_strips = [len(model.members[m].elements) for m in members]
    operator = providers[0] if len(members) == 1 else stacked_operator(providers, n_strips)
    return AeroCoupling(model, members if len(members) > 1 else members[0], flow, operator)


def one_member_wing(n=8):
    sec = Section.from_constants(**PATIL, name="wing")
    return build_model(ModelSpec(members=[MemberSpec("wing", (0, 0, 0), [StraightSegment(16.0, (0, 1, 0), n, "wing")])],
                                 sections={"wing": sec}, clamped=[("wing", 0.0)]))


def two_member_wing(n=8):
    """The same wing as an inner member (clamped) and an outer member attached to its tip."""
    sec = Section.from_constants(**PATIL, name="wing")
    inner = MemberSpec("inner", (0, 0, 0), [StraightSegment(8.0, (0, 1, 0), n // 2, "wing")])
    outer = MemberSpec("outer", (0, 8.0, 0), [StraightSegment(8.0, (0, 1, 0), n // 2, "wing")],
                       attach=AttachmentSpec("inner", 8.0))
    return build_model(ModelSpec(members=[inner, outer], sections={"wing": sec}, clamped=[("inner", 0.0)]))


def flow_at(speed, alpha_deg):
    a = np.deg2rad(alpha_deg)
    return FlowCondition(speed, RHO, direction_G=(np.cos(a), 0.0, np.sin(a)))


def test_split_wing_static_solution_equals_the_one_member_wing():
    """Strip theory (quasi-steady) at 2 deg, 25 m/s: the wing split into two joined members with
    aerodynamics on both gives the one-member wing's static tip deflection and resultant load.
    Measured: tip 2.7e-11 relative, force and moment 2.8e-11; tolerance 1e-6."""
    one = one_member_wing()
    cp1 = strip_coupling(one, ["wing"], 1.0, 0.5, flow_at(25.0, 2.0), unsteady="quasi_steady")
    static_aeroelastic(cp1, StaticSettings(n_steps=5, relative_tolerance=1e-10))
    two = two_member_wing()
    cp2 = strip_coupling(two, ["inner", "outer"], 1.0, 0.5, flow_at(25.0, 2.0), unsteady="quasi_steady")
    static_aeroelastic(cp2, StaticSettings(n_steps=5, relative_tolerance=1e-10))
    tip1, tip2 = one.tip_displacement("wing"), two.tip_displacement("outer")
    assert tip1[2] > 0.5   # a nonlinear static state
    np.testing.assert_allclose(tip2, tip1, rtol=0, atol=1e-6 * np.linalg.norm(tip1))
    F1, M1 = cp1.total_load_G()
    F2, M2 = cp2.total_load_G()
    np.testing.assert_allclose(F2, F1, rtol=0, atol=1e-6 * np.linalg.norm(F1))
    np.testing.assert_allclose(M2, M1, rtol=0, atol=1e-6 * np.linalg.norm(M1))


@pytest.mark.parametrize("unsteady", ["quasi_steady", "fit"])
def test_split_wing_coupled_eigenvalues_equal_the_one_member_wing(unsteady):
    """The coupled linear system about the deformed static state (2 deg, 28 m/s) of the split
    wing (outer member's root node a joined, dependent node: its strip Jacobians chain through
    q = T q_free) has the one-member wing's eigenvalues. Measured (the lowest oscillatory ones,
    below 200 rad/s): 4.1e-8 (quasi-steady) / 9.0e-8 (fitted lags) relative, the central
    differences of the strip Jacobians; tolerance 1e-6."""
    def eigenvalues(model, members):
        cp = strip_coupling(model, members, 1.0, 0.5, flow_at(28.0, 2.0), unsteady=unsteady)
        state = static_aeroelastic(cp, StaticSettings(n_steps=5, relative_tolerance=1e-10)).state
        system = linearise_coupled(cp, state)
        import scipy.linalg as sl
        lam = sl.eigvals(system.A, system.E)
        lam = lam[np.isfinite(lam) & (np.abs(lam) < 200.0) & (np.abs(lam.imag) > 1e-3)]
        return np.sort_complex(lam[lam.imag > 0])[:10]
    lam1 = eigenvalues(one_member_wing(), ["wing"])
    lam2 = eigenvalues(two_member_wing(), ["inner", "outer"])
    assert lam1.size == lam2.size >= 4
    np.testing.assert_allclose(lam2, lam1, rtol=1e-6)


@pytest.mark.slow
def test_split_wing_flutter_and_divergence_equal_the_one_member_wing():
    """Flutter and divergence speeds (strip theory, Theodorsen-fitted lags, zero angle) of the
    split wing equal the one-member wing's (same mesh). Tolerance 1e-6 relative (bisection
    tolerance 1e-8)."""
    results = []
    for model, members in ((one_member_wing(), ["wing"]), (two_member_wing(), ["inner", "outer"])):
        cp = strip_coupling(model, members, 1.0, 0.5, FlowCondition(20.0, RHO), unsteady="fit")
        results.append(sweep(cp, np.arange(30.0, 39.5, 1.5), n_modes=5, tolerance=1e-8))
    one, two = results
    assert one.flutter is not None and one.divergence is not None
    assert abs(two.flutter.speed - one.flutter.speed) <= 1e-6 * one.flutter.speed
    assert abs(two.divergence.speed - one.divergence.speed) <= 1e-6 * one.divergence.speed


def test_wing_and_tail_plane_total_lift_and_moment_against_closed_form_strip_theory():
    """A stiff wing (clamped, stiffness x 1e5) and a rigid tail plane attached to ground 10 m aft,
    one coupling over both (strip theory, quasi-steady, no downwash between the surfaces), at
    0.5 deg: the normal force F_z = q 2 pi sin(alpha) (c_w b_w + c_t b_t) (strip theory's normal
    velocity V sin(alpha) on the undeformed surfaces) and the pitching moment about the origin
    (each strip's normal force at its quarter chord, 0.15 c ahead of the reference axis at 40 %
    chord). Measured 2.9e-6 (force) and 5.0e-7 (moment) relative, the stiff wing's residual twist
    (3e-4 at stiffness x 1e3), chordwise force 2.5e-8 of the normal one; tolerance 2e-5."""
    stiff = {k: (v * 1e5 if k in ("GJ", "EI_flat", "EI_chord") else v) for k, v in PATIL.items()}
    sec = Section.from_constants(**stiff, name="s")
    c_w, b_w, c_t, b_t, x_t = 1.0, 16.0, 0.6, 3.0, 10.0
    wing = MemberSpec("wing", (0, 0, 0), [StraightSegment(b_w, (0, 1, 0), 8, "s")])
    tail = MemberSpec("tail", (x_t, 0, 0), [StraightSegment(b_t, (0, 1, 0), 4, "s")],
                      attach=AttachmentSpec("ground"), rigid=True)
    model = build_model(ModelSpec(members=[wing, tail], sections={"s": sec}, clamped=[("wing", 0.0)]))
    alpha = np.deg2rad(0.5)
    V = 30.0
    flow = FlowCondition(V, RHO, direction_G=(np.cos(alpha), 0.0, np.sin(alpha)))
    providers = [make_operator(model, "wing", "strip", c_w, 0.4, unsteady="quasi_steady"),
                 make_operator(model, "tail", "strip", c_t, 0.4, unsteady="quasi_steady")]
    cp = AeroCoupling(model, ("wing", "tail"), flow, stacked_operator(providers, [8, 4]),
                      chord=np.r_[np.full(8, c_w), np.full(4, c_t)])
    static_aeroelastic(cp, StaticSettings(n_steps=2, relative_tolerance=1e-10))
    F, M = cp.total_load_G()
    q = 0.5 * RHO * V ** 2
    L_w, L_t = (q * 2 * np.pi * np.sin(alpha) * c * b for c, b in ((c_w, b_w), (c_t, b_t)))
    # a force +z at x gives -x F_z about +y; quarter chords at x = -0.15 c_w and x_t - 0.15 c_t
    M_y = -((-0.15 * c_w) * L_w + (x_t - 0.15 * c_t) * L_t)
    assert abs(F[2] - (L_w + L_t)) <= 2e-5 * (L_w + L_t)
    assert abs(M[1] - M_y) <= 2e-5 * abs(M_y)
    assert abs(F[0]) <= 2e-5 * (L_w + L_t)   # strip theory without drag: the force is normal


# ------------------------------------------------------------------ [aero.surfaces.<name>] in a case
WING_TAIL = """
[case]
name = "wing_tail"
[sections.s]
GJ = 1.0e9
EI_flat = 2.0e9
EI_chord = 4.0e11
mass_per_length = 0.75
inertia_x = 0.1
[members.wing]
chord_direction_G = [1.0, 0.0, 0.0]
segments = [{type = "straight", length = 16.0, direction_G = [0.0, 1.0, 0.0], elements = 8, section = "s"}]
[members.tail]
start_G = [10.0, 0.0, 0.0]
chord_direction_G = [1.0, 0.0, 0.0]
attach = {to = "ground"}
rigid = true
segments = [{type = "straight", length = 3.0, direction_G = [0.0, 1.0, 0.0], elements = 4, section = "s"}]
[root]
type = "clamped"
member = "wing"
[aero]
member = "wing"
chord = 1.0
reference_axis_chord = 0.4
density = 0.0889
[aero.strip]
unsteady = "quasi_steady"
[aero.surfaces.tail]
member = "tail"
chord = 0.6
reference_axis_chord = 0.4
downwash_gradient = 0.3
[aero.surfaces.tail.strip]
lift_slope = 5.0
unsteady = "quasi_steady"
[analyses.modes]
type = "modes"
"""


def wing_tail(**changes):
    return validate_case(apply_overrides(tomllib.loads(WING_TAIL), changes), name="wing_tail")


def test_case_wing_and_tail_surface_with_downwash_against_closed_form():
    """A case with [aero.surfaces.tail] (own lift slope 5/rad, d(epsilon)/d(alpha) = 0.3) on a
    rigid tail plane and a stiff wing, at 1 deg (the root pitched): normal force
    F_z = q sin(alpha) (2 pi c_w b_w + 5 (1 - 0.3) c_t b_t) and the pitching moment about the
    origin of the normal forces at the quarter chords (strip theory closed form, undeformed).
    Measured 2.9e-6 (force), 2.8e-6 (moment) relative (the stiff wing's residual twist; the
    tail carries 6 % of the force, so a missing downwash would be 1.8 %); tolerance 2e-5."""
    case = wing_tail()
    alpha = np.deg2rad(1.0)
    cp = case.coupling("strip", speed=30.0)
    cp.set_flow(FlowCondition(30.0, RHO, direction_G=(np.cos(alpha), 0.0, np.sin(alpha))))
    static_aeroelastic(cp, StaticSettings(n_steps=2, relative_tolerance=1e-10))
    assert cp.members == ("wing", "tail")
    F, M = cp.total_load_G()
    q = 0.5 * RHO * 30.0 ** 2
    L_w = q * 2 * np.pi * np.sin(alpha) * 1.0 * 16.0
    L_t = q * 5.0 * (1 - 0.3) * np.sin(alpha) * 0.6 * 3.0
    M_y = -((-0.15 * 1.0) * L_w + (10.0 - 0.15 * 0.6) * L_t)
    assert abs(F[2] - (L_w + L_t)) <= 2e-5 * (L_w + L_t)
    assert abs(M[1] - M_y) <= 2e-5 * abs(M_y)


@pytest.mark.parametrize("changes, field", [
    ({"aero.surfaces.tail.member": "wing"}, "aero.surfaces.tail.member"),
    ({"aero.surfaces.tail.member": "fin"}, "aero.surfaces.tail.member"),
    ({"aero.surfaces.tail.downwash_gradient": 1.5}, "aero.surfaces.tail.downwash_gradient"),
])
def test_bad_surfaces_name_the_field(changes, field):
    from mbs_wing.errors import InputError
    with pytest.raises(InputError) as e:
        wing_tail(**changes)
    assert e.value.field == field


def test_two_surfaces_on_one_member_name_the_field():
    from mbs_wing.errors import InputError
    raw = tomllib.loads(WING_TAIL)
    raw["aero"]["surfaces"]["stabiliser"] = dict(raw["aero"]["surfaces"]["tail"])
    with pytest.raises(InputError) as e:
        validate_case(raw, name="wing_tail")
    assert e.value.field == "aero.surfaces.stabiliser.member"


def test_vlm_with_a_downwash_gradient_is_refused_naming_the_field():
    from mbs_wing.errors import InputError
    with pytest.raises(InputError) as e:
        wing_tail().coupling("vlm")
    assert e.value.field == "aero.surfaces.tail.downwash_gradient"


def test_case_vlm_coupling_holds_all_surfaces_in_one_lattice():
    cp = wing_tail(**{"aero.surfaces.tail.downwash_gradient": 0.0}).coupling("vlm")
    assert cp.members == ("wing", "tail") and len(cp.operator.lattice.surfaces) == 2
    assert cp.n_strips == 12


@pytest.mark.slow
def test_case_tail_on_its_own_support_leaves_the_wing_flutter_unchanged():
    """A flexible tail plane attached to ground (no structural or downwash coupling with the wing)
    in the case's coupling: the wing's flutter and divergence speeds equal those of the same
    case without [aero.surfaces] (two decoupled subsystems; the tail's own modes lie far above).
    Tolerance 1e-6 relative (bisection tolerance 1e-8)."""
    flexible = {"sections.s.GJ": 1.0e4, "sections.s.EI_flat": 2.0e4, "sections.s.EI_chord": 4.0e6,
                "aero.reference_axis_chord": 0.5, "aero.strip.unsteady": "fit", "members.tail.rigid": False}
    results = []
    for surfaces in (True, False):
        case = wing_tail(**flexible, **({} if surfaces else {"aero.surfaces": {}}))
        cp = case.coupling("strip", speed=20.0)
        results.append(sweep(cp, np.arange(30.0, 39.5, 1.5), n_modes=5, tolerance=1e-8))
    with_tail, alone = results
    assert alone.flutter is not None and alone.divergence is not None
    assert abs(with_tail.flutter.speed - alone.flutter.speed) <= 1e-6 * alone.flutter.speed
    assert abs(with_tail.divergence.speed - alone.divergence.speed) <= 1e-6 * alone.divergence.speed


# ------------------------------------------------------------------ VLM: several surfaces, one lattice
def _flat_sections(y0, y1, n, x, z, c, ref=0.4):
    """Undeformed stations of a straight surface along +y_G (chord +x_G, normal +z_G)."""
    r = np.column_stack([np.full(n + 1, x), np.linspace(y0, y1, n + 1), np.full(n + 1, z)])
    return r, np.tile([1.0, 0.0, 0.0], (n + 1, 1)), np.tile([0.0, 0.0, 1.0], (n + 1, 1)), np.full(n + 1, c), \
        np.full(n + 1, ref)


def test_wing_and_tail_in_one_lattice_against_the_aero_package_multi_surface_steady_solve():
    """A stiff wing (clamped) and a rigid tail plane (attached to ground, 4 m aft, 0.3 m up) in ONE
    lattice (make_operator with both members): the steady strip loads of the coupling at its static
    solution against the aero package's own multi-surface steady VLM, its lattice built here from
    the undeformed planform (same panels, mirror plane, wake length 40 mean chords). Measured:
    normal forces 7.6e-5, pitching moments 5.5e-5 of the largest, the same as the wing alone
    (7.9e-5: the wake-ring state space against the steady solver's wake, not the surfaces);
    tolerance 3e-4. The tail sits in the wing's wake: its lift is 16 % below the tail alone."""
    from aero.lattice import build_lattice_from_sections
    from aero.vlm_steady import solve_steady
    stiff = {k: (v * 1e5 if k in ("GJ", "EI_flat", "EI_chord") else v) for k, v in PATIL.items()}
    sec = Section.from_constants(**stiff, name="s")
    c_w, b_w, c_t, b_t, x_t, z_t = 1.0, 16.0, 0.6, 3.0, 4.0, 0.3
    wing = MemberSpec("wing", (0, 0, 0), [StraightSegment(b_w, (0, 1, 0), 8, "s")])
    tail = MemberSpec("tail", (x_t, 0, z_t), [StraightSegment(b_t, (0, 1, 0), 4, "s")],
                      attach=AttachmentSpec("ground"), rigid=True)
    model = build_model(ModelSpec(members=[wing, tail], sections={"s": sec}, clamped=[("wing", 0.0)]))
    alpha, V = np.deg2rad(2.0), 30.0
    v_G = V * np.array([np.cos(alpha), 0.0, np.sin(alpha)])
    operator = make_operator(model, ["wing", "tail"], "vlm", [c_w, c_t], [0.4, 0.4], n_chordwise=4,
                             mirror_plane="xz", wake_length_chords=40.0)
    cp = AeroCoupling(model, ("wing", "tail"), FlowCondition(V, RHO, direction_G=v_G / V), operator)
    assert len(operator.lattice.surfaces) == 2
    static_aeroelastic(cp, StaticSettings(n_steps=2, relative_tolerance=1e-10))
    with cp.aero_mode("steady"):
        y = cp.D_ss @ cp.kinematics()
    N = cp.n_strips
    w, t = _flat_sections(0, b_w, 8, 0, 0, c_w), _flat_sections(0, b_t, 4, x_t, z_t, c_t)
    lattice = build_lattice_from_sections(*[[a, b] for a, b in zip(w, t)], 4, mirror_plane="xz", name=["wing", "tail"])
    loads = solve_steady(lattice, v_G, RHO, wake_length=40.0 * lattice.mean_chord).strip_loads()
    F_n, M_p = loads.normal_force(lattice.strip_e_normal_G), loads.pitch_moment(lattice.strip_e_span_G)
    assert np.abs(y[:N] - F_n).max() <= 3e-4 * np.abs(F_n).max()
    assert np.abs(y[N:] - M_p).max() <= 3e-4 * np.abs(M_p).max()
    alone = build_lattice_from_sections(*t, 4, mirror_plane="xz")
    tail_alone = solve_steady(alone, v_G, RHO, wake_length=40.0 * lattice.mean_chord).strip_loads()
    assert y[8:N].sum() < 0.9 * tail_alone.normal_force(alone.strip_e_normal_G).sum()   # the wing's downwash


def test_overlapping_surfaces_in_one_lattice_are_refused_naming_the_field():
    from mbs_wing.errors import InputError
    sec = Section.from_constants(**PATIL, name="s")
    wing = MemberSpec("wing", (0, 0, 0), [StraightSegment(16.0, (0, 1, 0), 8, "s")])
    copy = MemberSpec("copy", (0, 4.0, 0), [StraightSegment(3.0, (0, 1, 0), 4, "s")],
                      attach=AttachmentSpec("ground"), rigid=True)
    model = build_model(ModelSpec(members=[wing, copy], sections={"s": sec}, clamped=[("wing", 0.0)]))
    with pytest.raises(InputError) as e:
        make_operator(model, ["wing", "copy"], "vlm", [1.0, 1.0], [0.4, 0.4], n_chordwise=2)
    assert e.value.field == "aero.surfaces"


# ------------------------------------------------------------------ surfaces meeting in the lattice
def _segments(direction, length=3.0, elements=4):
    return [{"type": "straight", "length": length, "direction_G": direction, "elements": elements, "section": "s"}]


@pytest.mark.parametrize("changes, message", [
    # a fin put through the wing (its station at the wing's plane: no edge crosses inside a strip)
    ({"members.tail.start_G": [0.0, 2.0, -0.5], "members.tail.segments": _segments([0.0, 0.0, 1.0], 1.0)},
     "intersects the [aero] surface"),
    # the same fin between stations of both
    ({"members.tail.start_G": [0.1, 3.0, -0.45], "members.tail.segments": _segments([0.0, 0.0, 1.0], 1.0, 3)},
     "intersects the [aero] surface"),
    ({"members.tail.start_G": [0.0, 4.0, 0.0]}, "overlaps the [aero] surface"),            # in the wing's plane
    ({"members.tail.start_G": [0.0, 0.0, 0.0], "aero.surfaces.tail.chord": 1.0}, "overlaps"),   # on the wing
    # continuing the wing at its tip with the chord reversed
    ({"members.tail.start_G": [0.0, 16.0, 0.0], "members.tail.chord_direction_G": [-1.0, 0.0, 0.0],
      "aero.surfaces.tail.chord": 1.0}, "at a station with its chord the other way"),
    # half models: a surface across the symmetry plane, in it, over the image of another
    ({"aero.mirror_plane": "xz", "members.tail.start_G": [10.0, -1.5, 0.0]}, "crosses the symmetry plane"),
    ({"aero.mirror_plane": "xz", "members.tail.segments": _segments([0.0, 0.0, 1.0])}, "lies in the symmetry plane"),
    ({"aero.mirror_plane": "xz", "members.tail.start_G": [0.0, -4.0, 0.0],
      "members.tail.segments": _segments([0.0, -1.0, 0.0])}, "the mirror image of surface 'tail'"),
])
def test_surfaces_meeting_in_the_lattice_are_refused_naming_the_surface(changes, message):
    """Crafted overlaps of the wing and tail case, refused when the case is read (before anything
    is built), one line naming the later surface's table."""
    from mbs_wing.errors import InputError
    with pytest.raises(InputError) as e:
        wing_tail(**changes)
    assert e.value.field == "aero.surfaces.tail"
    assert message in str(e.value) and "\n" not in str(e.value)


@pytest.mark.parametrize("changes", [
    {"aero.surfaces.tail.chord": 1.0, "members.tail.start_G": [0.0, 16.0, 0.0]},    # a tip member in line
    {"aero.surfaces.tail.chord": 1.0, "members.tail.start_G": [0.0, 16.0, 0.0],      # a dihedral tip
     "members.tail.segments": _segments([0.0, 0.9396926207859084, 0.3420201433256687])},
    # a winglet standing up from the tip station, a fin under the wing tip with a shorter chord
    {"aero.surfaces.tail.chord": 1.0, "members.tail.start_G": [0.0, 16.0, 0.0], "members.tail.segments":
     _segments([0.0, 0.0, 1.0], 1.0)},
    {"members.tail.start_G": [0.0, 16.0, 0.0], "members.tail.segments": _segments([0.0, 0.0, -1.0], 1.0)},
    # an end plate through the wing tip's station (the wing ends in the middle of the plate)
    {"members.tail.start_G": [0.0, 16.0, -0.5], "members.tail.segments": _segments([0.0, 0.0, 1.0], 1.0, 3)},
    # a tip member whose root section is twisted against the wing's tip: the chords cross at the axis
    {"aero.surfaces.tail.chord": 1.0, "members.tail.start_G": [0.0, 16.0, 0.0], "members.tail.segments":
     [dict(_segments([0.0, 1.0, 0.0])[0], twist_deg=[5.0, 5.0])]},
    {"aero.mirror_plane": "xz"},                                                        # a half model
    {"aero.mirror_plane": "xz", "members.tail.start_G": [10.0, 0.0, 0.0]},
])
def test_surfaces_joined_at_a_station_or_apart_are_accepted(changes):
    assert wing_tail(**changes).aero_spec().surfaces[0].member == "tail"


HALE_SURFACES = {"right_wing_tip": (1.0, 0.3), "left_wing": (1.0, 0.3), "left_wing_tip": (1.0, 0.3),
                 "fin": (0.5, 0.5), "right_tail": (0.5, 0.5), "left_tail": (0.5, 0.5)}


def hale_with_surfaces(**changes):
    """SHARPy's HALE aircraft structure (cases/hale_aircraft.toml: wing halves with dihedral tip
    members, fin on the fuselage, T-tail halves on the fin tip) with every lifting member a surface
    of its own (chord, reference axis of SHARPy's generator), and dotted-path overrides."""
    from pathlib import Path
    raw = tomllib.loads((Path(__file__).parents[1] / "cases" / "hale_aircraft.toml").read_text())
    raw["aero"] = {"member": "right_wing", "chord": 1.0, "reference_axis_chord": 0.3, "density": 1.225,
                   "surfaces": {name: {"member": name, "chord": c, "reference_axis_chord": r}
                                for name, (c, r) in HALE_SURFACES.items()}}
    for key in ("references", "analyses", "controls", "flight"):     # the structure and its surfaces only
        raw.pop(key, None)
    raw["analyses"] = {"modes": {"type": "modes"}}
    return validate_case(apply_overrides(raw, changes), name="hale_surfaces")


def test_hale_aircraft_surfaces_join_at_the_root_kinks_and_t_tail():
    """The wing's four surfaces meet at the root and the dihedral kinks, the fin's tip chord is
    the tail halves' root chord (a T junction): all legal joins; so is a cruciform tail (the fin
    continuing above the tail halves' root chord)."""
    from mbs_wing.physics.aero_geometry import surface_contact, edge_points
    case = hale_with_surfaces()
    assert len(case.aero_spec().surfaces) == 6
    assert hale_with_surfaces(**{"members.fin.segments.0.length": 3.0, "members.fin.segments.0.elements": 12})
    # the same stations straight from the kernel: no contact, and their junctions coincide
    axes, spec = case.member_axes(), case.aero_spec()
    from aero.interface import SectionFrames
    edges = [edge_points(SectionFrames.from_rotations(axes[s.member].r_G, axes[s.member].C_GS,
                                                      *s.distribution(axes[s.member].s)))
             for s in (spec, *spec.surfaces)]
    assert surface_contact([e[0] for e in edges], [e[1] for e in edges]) is None
    fin, right_tail = edges[4], edges[5]
    np.testing.assert_allclose(fin[0][-1], right_tail[0][0], atol=1e-12)


@pytest.mark.parametrize("changes, field", [
    # the T-tail's plane put through the wing: a short fin right behind the wing root, anhedral tail
    # halves reaching down through the wing's plane
    ({"members.fuselage.segments.0.length": 0.2, "members.fin.start_G": [0.2, 0.0, 0.0],
      "members.fin.attach.s": 0.2, "members.fin.segments.0.length": 0.5,
      "members.right_tail.start_G": [0.2, 0.0, 0.5], "members.right_tail.attach.s": 0.5,
      "members.right_tail.segments.0.direction_G": [0.0, 0.7071067811865476, -0.7071067811865476],
      "members.left_tail.start_G": [0.2, 0.0, 0.5], "members.left_tail.attach.s": 0.5}, "aero.surfaces.right_tail"),
    # a tail plane put through the fin below its tip
    ({"members.right_tail.attach": {"to": "body"}, "members.right_tail.start_G": [10.0, -1.0, 2.0]},
     "aero.surfaces.right_tail"),
    # the left tail half folded back onto the right one
    ({"members.left_tail.segments.0.direction_G": [0.0, 1.0, 0.0]}, "aero.surfaces.left_tail"),
])
def test_hale_aircraft_crafted_overlaps_are_refused_naming_the_surface(changes, field):
    from mbs_wing.errors import InputError
    with pytest.raises(InputError) as e:
        hale_with_surfaces(**changes)
    assert e.value.field == field
    assert ("intersects" in str(e.value) or "overlaps" in str(e.value)) and "\n" not in str(e.value)


@pytest.mark.parametrize("geometry", ["reference", "deformed"])
def test_split_wing_in_one_lattice_equals_the_one_member_wing_vlm(geometry):
    """The split wing (two joined members, two surfaces of one lattice, VLM) against the
    one-member wing on the reference geometry and under the 'deformed' rule (the lattice rebuilt
    on the curved wing, where the chordwise vortex segments at the junction carry a normal-force
    share): static tip deflection at 3 deg, 25 m/s and the coupled oscillatory eigenvalues (above
    1 rad/s, 27 / 28 with the wake modes) about it. Measured: tip 1.1e-11 (reference) / 1.5e-13
    (deformed) relative, the static solver's tolerance 1e-10; eigenvalues 1.0e-6 / 3.8e-6 relative
    at worst (wake modes, whose balanced wake reductions differ with the panel order; the
    structural ones 2.8e-7); tolerance 1e-10 / 1e-5. (With the junction's segments kept each on
    its own surface's end strip, the deformed split wing's tip would differ by 3.0e-4.)"""
    import scipy.linalg as sl

    def solve(model, members):
        several = len(members) > 1
        operator = make_operator(model, members if several else members[0], "vlm", [1.0] * len(members) if several
                                 else 1.0, [0.5] * len(members) if several else 0.5, n_chordwise=2,
                                 mirror_plane="xz", geometry=geometry, wake_length_chords=10.0)
        cp = AeroCoupling(model, members if several else members[0], flow_at(25.0, 3.0), operator)
        state = static_aeroelastic(cp, StaticSettings(n_steps=5, relative_tolerance=1e-10)).state
        lam = sl.eigvals(*(lambda s: (s.A, s.E))(linearise_coupled(cp, state)))
        lam = lam[np.isfinite(lam) & (np.abs(lam) < 200.0) & (lam.imag > 1.0)]
        return model.tip_displacement(members[-1]), np.sort_complex(lam)
    tip1, lam1 = solve(one_member_wing(), ["wing"])
    tip2, lam2 = solve(two_member_wing(), ["inner", "outer"])
    np.testing.assert_allclose(tip2, tip1, rtol=0, atol=1e-10 * np.linalg.norm(tip1))
    assert lam1.size == lam2.size >= 4
    np.testing.assert_allclose(lam2, lam1, rtol=1e-5)
