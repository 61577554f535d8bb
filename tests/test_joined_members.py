"""Joined members ([members.<name>] attach, rigid): frames of several beams, a free-free
aircraft-like structure. Expected numbers come from outside the code under test: the
independent linear frame FE of tests/independent_beam_fe.py (no mbs_wing import; members joined
by shared nodes or rigid offsets in a rotation-vector nodal basis) and closed-form beam theory."""
import copy
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_wing.errors import InputError
from mbs_wing.physics.model import build_model
from mbs_wing.physics.modes import compute_modes
from mbs_wing.physics.static import solve_static
from mbs_wing.pipeline import validate_case

sys.path.insert(0, str(Path(__file__).parent))
import independent_beam_fe as fe  # noqa: E402
from conftest import apply_overrides  # noqa: E402

SECTION = dict(EA=1.0e8, GA_chord=1.0e7, GA_flat=1.0e7, GJ=1.0e4, EI_flat=2.0e4, EI_chord=4.0e5,
               mass_per_length=0.75, inertia_x=0.1, inertia_flat=0.01, inertia_chord=0.02)

# L-frame: member a along +y_G clamped at the origin, member b along +x_G from a's tip
L_FRAME = f"""
[case]
name = "l_frame"
[sections.s]
{chr(10).join(f"{k} = {v!r}" for k, v in SECTION.items())}
[members.a]
chord_direction_G = [1.0, 0.0, 0.0]
segments = [{{type = "straight", length = 4.0, direction_G = [0.0, 1.0, 0.0], elements = 8, section = "s"}}]
[members.b]
start_G = [0.0, 4.0, 0.0]
chord_direction_G = [0.0, -1.0, 0.0]
attach = {{to = "a", s = 4.0}}
segments = [{{type = "straight", length = 3.0, direction_G = [1.0, 0.0, 0.0], elements = 8, section = "s"}}]
[root]
type = "clamped"
member = "a"
[loads.tip]
member = "b"
s = 3.0
force_G = [0.0, 0.0, 1.0]
[analyses.modes]
type = "modes"
"""


def l_frame(**changes):
    return validate_case(apply_overrides(tomllib.loads(L_FRAME), changes), name="l_frame")


def section_matrices():
    K = np.diag([SECTION[k] for k in ("EA", "GA_chord", "GA_flat", "GJ", "EI_flat", "EI_chord")])
    J = np.diag([SECTION["inertia_x"], SECTION["inertia_flat"], SECTION["inertia_chord"]])
    return K, J, SECTION["mass_per_length"]


def independent_l_frame(n):
    K, J, m = section_matrices()
    pa, Ca = fe.straight_nodes((0, 0, 0), (0, 1, 0), 4.0, n)
    pb, Cb = fe.straight_nodes((0, 4.0, 0), (1, 0, 0), 3.0, n)
    b = [n] + list(range(n + 1, 2 * n + 1))             # b's root is a's tip node (shared: rigid joint)
    elements = [(i, i + 1, Ca, K, J, m) for i in range(n)] + [(b[i], b[i + 1], Cb, K, J, m) for i in range(n)]
    return np.vstack([pa, pb[1:]]), elements


def test_l_frame_frequencies_match_an_independent_frame_fe():
    """Two beams joined at a right angle, clamped: the eight lowest frequencies against the
    independent frame FE at the same mesh (Exudyn's geometrically exact beam linearised is the
    same linear Timoshenko element with one-point stiffness and consistent mass). Measured
    1.2e-9 relative at 8 elements per member; tolerance 1e-7."""
    case = l_frame()
    ours = compute_modes(build_model(case.model_spec()), 8).frequencies_rad_s
    positions, elements = independent_l_frame(8)
    theirs = fe.frame_frequencies(positions, elements, clamped=[0], n_modes=8)
    np.testing.assert_allclose(ours, theirs, rtol=1e-7)


def test_l_frame_static_tip_deflection_matches_beam_theory():
    """Tip force F on b: w = F b^3 / 3 EI + F a^3 / 3 EI + F b^2 a / GJ (a twisted by the moment
    F b) + F (a + b) / GA (shear). 1 N: linear. Measured 2.9e-4 / 7.2e-5 relative at 16 / 32
    elements per member (the beam's 1/n^2); tolerance 2e-4 at 32."""
    case = l_frame()
    model = build_model(case.model_spec(static_loads={"tip": 1.0}, elements=32))
    solve_static(model)
    a, b, F = 4.0, 3.0, 1.0
    EI, GJ, GA = SECTION["EI_flat"], SECTION["GJ"], SECTION["GA_flat"]
    expected = F * b ** 3 / (3 * EI) + F * a ** 3 / (3 * EI) + F * b ** 2 * a / GJ + F * (a + b) / GA
    w = model.tip_displacement("b")[2]
    assert w == pytest.approx(expected, rel=2e-4)


def test_joined_split_beam_linearises_about_a_deformed_state_like_one_beam():
    """A straight beam split into two joined members whose section frames differ by a roll (a
    round section: the same beam), under a large tip load: the frequencies about the deformed
    state equal those of the single member (the joint's turning is in the reduced tangent).
    Measured 1e-7 relative (without the joint's geometric stiffness: 1 %); tolerance 1e-5."""
    one = l_frame(**{"members.a.segments": [dict(type="straight", length=8.0, direction_G=[0.0, 1.0, 0.0],
                                                 elements=16, section="s")], "members.b": None,
                     "loads.tip.member": "a", "loads.tip.s": 8.0})
    two = l_frame(**{"members.b.segments": [dict(type="straight", length=4.0, direction_G=[0.0, 1.0, 0.0],
                                                 elements=8, section="s")],
                     "members.b.chord_direction_G": [1.0, 0.0, 1.0], "loads.tip.s": 4.0})
    freqs = []
    for case, tip in ((one, "a"), (two, "b")):
        case.data["sections"]["s"]["EI_chord"] = SECTION["EI_flat"]
        case.data["sections"]["s"]["GA_chord"] = SECTION["GA_flat"]
        case.data["sections"]["s"]["inertia_chord"] = SECTION["inertia_flat"]
        case.data["loads"]["tip"]["force_G"] = [300.0, 0.0, 1500.0]
        model = build_model(case.model_spec(static_loads={"tip": 1.0}))
        state = solve_static(model).state
        assert np.linalg.norm(model.tip_displacement(tip)) > 5.0        # large deflection
        freqs.append(compute_modes(model, 8, state=state).frequencies_rad_s)
    np.testing.assert_allclose(freqs[1], freqs[0], rtol=1e-5)


# free-free aircraft-like structure: wing halves on a body, fuselage from an offset point, a fin
# on the fuselage tip and a rigid tail plane on the fin tip, point masses on every member
AIRCRAFT = f"""
[case]
name = "aircraft"
[sections.s]
{chr(10).join(f"{k} = {v!r}" for k, v in SECTION.items())}
[sections.stiff]
{chr(10).join(f"{k} = {10 * v if k[0] in 'EG' else v!r}" for k, v in SECTION.items())}
[members.right_wing]
segments = [{{type = "straight", length = 8.0, direction_G = [0.0, 1.0, 0.0], elements = 8, section = "s"}}]
[members.left_wing]
attach = {{to = "body"}}
segments = [{{type = "straight", length = 8.0, direction_G = [0.0, -1.0, 0.0], elements = 8, section = "s"}}]
[members.fuselage]
start_G = [0.5, 0.0, -0.2]
chord_direction_G = [0.0, -1.0, 0.0]
attach = {{to = "body"}}
segments = [{{type = "straight", length = 5.0, direction_G = [1.0, 0.0, 0.0], elements = 4, section = "stiff"}}]
[members.fin]
start_G = [5.5, 0.0, -0.2]
attach = {{to = "fuselage", s = 5.0}}
segments = [{{type = "straight", length = 1.5, direction_G = [0.0, 0.0, 1.0], elements = 3, section = "s"}}]
[members.tail]
start_G = [5.5, 0.0, 1.3]
attach = {{to = "fin", s = 1.5}}
rigid = true
segments = [{{type = "straight", length = 1.0, direction_G = [0.0, 1.0, 0.0], elements = 2, section = "s"}}]
[root]
type = "free_body"
member = "right_wing"
s = 0.0
mass = 20.0
cg_G = [0.2, 0.0, -0.1]
inertia_G = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 3.0]]
[[point_masses]]
name = "pod"
member = "left_wing"
s = 4.0
mass = 2.0
offset_S = [0.0, 0.3, 0.0]
[[point_masses]]
name = "fin_mass"
member = "fin"
s = 1.0
mass = 0.5
[[point_masses]]
name = "tail_mass"
member = "tail"
s = 1.0
mass = 0.4
[[point_masses]]
name = "fuselage_mass"
member = "fuselage"
s = 2.5
mass = 1.0
[analyses.modes]
type = "modes"
"""


def independent_aircraft(case):
    """The same structure in the independent frame FE, built from the case's numbers by hand."""
    K, J, m = section_matrices()
    K_stiff = K.copy()
    K_stiff[np.diag_indices(6)] *= 10.0
    nodes, elements, links, masses = [], [], [], []

    def member(start, direction, length, n, stiffness, up=(0.0, 0.0, 1.0), first=None):
        p, C = fe.straight_nodes(start, direction, length, n, up)
        idx = [] if first is None else [first]
        for r in (p if first is None else p[1:]):
            nodes.append(r)
            idx.append(len(nodes) - 1)
        elements.extend((idx[i], idx[i + 1], C, stiffness, J, m) for i in range(n))
        return idx, C

    rw, _ = member((0, 0, 0), (0, 1, 0), 8.0, 8, K)
    # section frames as the case's: y toward the leading edge (-x_G for chord_direction +x_G)
    lw, C_lw = member((0, 0, 0), (0, -1, 0), 8.0, 8, K, up=(0.0, 0.0, -1.0), first=rw[0])  # on the body node
    fus, _ = member((0.5, 0, -0.2), (1, 0, 0), 5.0, 4, K_stiff)
    links.append((rw[0], fus[0]))                                              # offset root on the body
    fin, _ = member((5.5, 0, -0.2), (0, 0, 1), 1.5, 3, K, up=(0.0, -1.0, 0.0), first=fus[-1])
    tail, _ = member((5.5, 0, 1.3), (0, 1, 0), 1.0, 2, K)
    links.extend((fin[-1], i) for i in tail)                                   # rigid: every node follows
    masses.append((rw[0], 20.0, np.array([0.2, 0.0, -0.1]), np.diag([2.0, 1.0, 3.0])))
    # pod: offset_S = 0.3 along y_S (toward the leading edge, -x_G on this left wing: C_lw's y)
    masses.append((lw[4], 2.0, 0.3 * C_lw[:, 1], np.zeros((3, 3))))
    masses.append((fin[2], 0.5, np.zeros(3), np.zeros((3, 3))))
    masses.append((tail[2], 0.4, np.zeros(3), np.zeros((3, 3))))
    masses.append((fus[2], 1.0, np.zeros(3), np.zeros((3, 3))))
    return np.array(nodes), elements, masses, links


def test_free_free_aircraft_structure_has_six_rigid_modes_and_independent_elastic_frequencies():
    """Six zero modes (measured |omega| < 4e-4 rad/s, the independent FE's 8e-4; tolerance 2e-3)
    and the ten lowest elastic frequencies against the independent frame FE at the same mesh
    (measured 1.9e-9 relative; tolerance 1e-7); the total mass counts every member, the body and
    the point masses."""
    case = validate_case(tomllib.loads(AIRCRAFT), name="aircraft")
    model = build_model(case.model_spec())
    assert model.total_mass() == pytest.approx(0.75 * 23.5 + 20.0 + 2.0 + 0.5 + 0.4 + 1.0)
    ours = compute_modes(model, 16).frequencies_rad_s
    positions, elements, masses, links = independent_aircraft(case)
    theirs = fe.frame_frequencies(positions, elements, masses, links, n_modes=16)
    assert np.all(np.abs(ours[:6]) < 2e-3)
    assert np.all(theirs[:6] < 2e-3)
    np.testing.assert_allclose(ours[6:], theirs[6:], rtol=1e-7)


@pytest.mark.parametrize("changes, field", [
    ({"members.b.attach": {"to": "c", "s": 4.0}}, "members.b.attach.to"),
    ({"members.b.attach": {"to": "b"}}, "members.b.attach.to"),
    ({"members.b.attach": {"to": "a", "s": 5.0}}, "members.b.attach.s"),
    ({"members.b.attach": {"to": "a", "s": 3.7}}, "members.b.attach.s"),
    ({"members.b.attach": {"to": "a", "s": 3.5}}, "members.b.start_G"),
    ({"members.a.attach": {"to": "b", "s": 0.0}}, "members.a.attach"),
    ({"members.b.attach": {"to": "body"}}, "members.b.attach.to"),
    ({"members.b.attach": None, "members.b.rigid": True}, "members.b.rigid"),
    ({"members.b.attach": {"to": "a", "s": 4.0, "point": 1}}, "members.b.attach.point"),
])
def test_bad_attachments_are_one_line_errors_naming_the_field(changes, field):
    with pytest.raises(InputError) as error:
        l_frame(**changes)
    assert error.value.field == field
    assert "\n" not in str(error.value)


def test_attachment_cycle_is_an_error():
    raw = tomllib.loads(L_FRAME)
    raw["members"]["c"] = copy.deepcopy(raw["members"]["b"])
    raw["members"]["b"]["attach"] = {"to": "c", "s": 3.0}
    raw["members"]["c"]["attach"] = {"to": "b", "s": 3.0}
    with pytest.raises(InputError, match="cycle") as error:
        validate_case(raw, name="x")
    assert error.value.field in ("members.b.attach.to", "members.c.attach.to")


def test_l_frame_free_vibration_follows_the_independent_modal_superposition():
    """Nonlinear time integration of the joined frame: released from the static shape of a 1 N
    tip force (5 mm, linear range), the tip's flatwise motion against the modal superposition of
    the independent frame FE at the same mesh, q(t) = sum phi_i phi_i^T M q0 cos(w_i t), over one
    period of mode 1. Measured 1.2e-3 of the amplitude at most (step 0.5 ms; 3.1e-3 at 1 ms: the
    trapezoidal rule's phase error of the higher modes); tolerance 4e-3."""
    from mbs_wing.physics.dynamic import DynamicSettings, simulate
    import scipy.linalg as sl
    case = l_frame()
    model = build_model(case.model_spec(dynamic_loads={"tip": lambda t: 0.0}))   # factor 1 in statics only
    solve_static(model)
    history = simulate(model, DynamicSettings(t_end=0.5, step_size=5e-4),
                       outputs={"tip": lambda m: m.tip_displacement("b")})
    positions, elements = independent_l_frame(8)
    M, K, _ = fe.assemble_frame(positions, elements)
    free = np.arange(6, M.shape[0])
    f = np.zeros(M.shape[0])
    f[6 * (len(positions) - 1) + 2] = 1.0
    q0 = np.linalg.solve(K[np.ix_(free, free)], f[free])
    w2, X = sl.eigh(K[np.ix_(free, free)], M[np.ix_(free, free)])
    amplitudes = X.T @ M[np.ix_(free, free)] @ q0
    tip = 6 * (len(positions) - 1) + 2 - 6
    expected = (X[tip] * amplitudes) @ np.cos(np.outer(np.sqrt(w2), history.t))
    got = history.data["tip"][:, 2]
    assert np.max(np.abs(got - expected)) < 4e-3 * np.max(np.abs(expected))


def test_export_of_a_joined_frame_covers_every_member():
    """The exchange export of the L-frame: every member's nodes, the joined root as dependent DOFs
    (equal to its master's: the joint has no offset), M and K on the free DOFs giving the
    independent FE's frequencies (measured 1.3e-9; tolerance 1e-7), and mode shapes at all nodes."""
    import scipy.linalg as sl
    from mbs_wing.exchange.export import build_exchange
    case = l_frame()
    data = build_exchange(case, "modes")
    assert sorted(set(data["node_member"])) == [0, 1]
    dependent, free = data["dependent_dof"], data["free_dof"]
    assert dependent.size == 6 and np.intersect1d(dependent, free).size == 0
    assert np.intersect1d(dependent, data["fixed_dof"]).size == 0
    w = np.sqrt(np.sort(sl.eigvalsh(data["K"], data["M"]))[:8])
    positions, elements = independent_l_frame(8)
    np.testing.assert_allclose(w, fe.frame_frequencies(positions, elements, clamped=[0], n_modes=8), rtol=1e-7)
    shapes = data["mode_shape"]
    np.testing.assert_allclose(shapes[dependent], data["dependency"] @ shapes[free], atol=1e-12)
    tip_of_a = 6 * 8                      # node 9 of a (nodes listed member by member)
    np.testing.assert_allclose(shapes[dependent], shapes[tip_of_a:tip_of_a + 6], atol=1e-9)


def test_rigid_member_static_tip_deflection_matches_beam_theory():
    """b rigid (no flexible coordinates): its tip follows a's tip, w = F a^3 / 3 EI + F b^2 a / GJ
    + F a / GA (b's own bending and shear gone). Measured 5.7e-5 relative at 32 elements of a (the
    beam's 1/n^2); tolerance 2e-4; b's nodes stay on a straight line."""
    case = l_frame(**{"members.b.rigid": True})
    model = build_model(case.model_spec(static_loads={"tip": 1.0}, elements=32))
    solve_static(model)
    a, b, F = 4.0, 3.0, 1.0
    EI, GJ, GA = SECTION["EI_flat"], SECTION["GJ"], SECTION["GA_flat"]
    expected = F * a ** 3 / (3 * EI) + F * b ** 2 * a / GJ + F * a / GA
    assert model.tip_displacement("b")[2] == pytest.approx(expected, rel=2e-4)
    r = model.node_positions("b")
    chord = (r[-1] - r[0]) / np.linalg.norm(r[-1] - r[0])
    off_line = (r - r[0]) - np.outer((r - r[0]) @ chord, chord)
    assert np.abs(off_line).max() < 1e-9
