"""Full-span models mirrored from a symmetric half model ([root] full_span, analysis full_span):
the mirror reflection of the sections (a bend-twist coupled wing's static response to a symmetric
load must be mirror-symmetric and its right half must equal the clamped half model), the half and
full models of the bundled Helios flying wing and BWB (same trim and longitudinal modes), and the
antisymmetric inputs a half model refuses."""
import copy
import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mbs_wing.analyses.flight_modes import flight_point
from mbs_wing.errors import InputError
from mbs_wing.full_span import MIRROR_G, MIRRORED, POLAR_S, mirrored_section
from mbs_wing.physics.model import build_model
from mbs_wing.physics.static import StaticSettings, solve_static
from mbs_wing.pipeline import load_case, validate_case

CASES = Path(__file__).resolve().parents[1] / "cases"

HALF_WING = """
[case]
name = "coupled_half"
[sections.coupled]
GJ = 2.0e4
EI_flat = 4.0e4
EI_chord = 4.0e6
bend_twist_coupling = 0.6
mass_per_length = 1.0
inertia_flat = 0.01
inertia_chord = 0.1
[members.wing]
start_G = [0.0, 0.0, 0.0]
chord_direction_G = [1.0, 0.0, 0.0]
[[members.wing.segments]]
type = "straight"
length = 4.0
direction_G = [0.0, 1.0, 0.0]     # straight at the centre (a kink there: see the BWB below)
elements = 6
section = "coupled"
[[members.wing.segments]]
type = "straight"
length = 2.0
direction_G = [0.3, 0.9, 0.2]     # a swept dihedral kink
elements = 4
section = "coupled"
twist_deg = [1.0, -2.0]
[root]
type = "free_body"
member = "wing"
mass = 1.0
cg_G = [0.0, 0.0, 0.0]
inertia_G = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
symmetric_half = true
[[point_masses]]
name = "store"
member = "wing"
s = 3.0
mass = 2.0
offset_S = [0.1, 0.3, -0.2]
inertia_S = [[0.02, 0.003, 0.001], [0.003, 0.03, 0.002], [0.001, 0.002, 0.04]]
[loads.tip]
member = "wing"
s = 6.0
force_G = [5.0, 8.0, 100.0]
moment_G = [15.0, -20.0, 5.0]
offset_S = [0.0, 0.2, 0.05]
[loads.mid]
member = "wing"
s = 3.0
force_S = [0.0, -3.0, 40.0]
moment_S = [10.0, 0.0, 0.0]
[analyses.modes]
type = "modes"
"""


def _case(text, **root):
    raw = tomllib.loads(text)
    raw["root"].update(root)
    return validate_case(raw, name="test")


def _static_clamped(case, clamp_s, loads):
    spec = case.model_spec(static_loads=loads)
    spec = replace(spec, body=None, clamped=[("wing", clamp_s)])
    model = build_model(spec)
    solve_static(model, StaticSettings(n_steps=4))
    return model


def test_mirrored_section_couplings_change_sign_diagonal_does_not():
    section = _case(HALF_WING).sections()["coupled"]
    mirrored = mirrored_section(section)
    K, Km = section.stiffness, mirrored.stiffness
    assert np.allclose(np.diag(K), np.diag(Km), rtol=0, atol=0)
    assert Km[3, 4] == -K[3, 4] != 0.0              # bend (flatwise) - twist coupling
    assert np.allclose(mirrored_section(mirrored).stiffness, K, rtol=0, atol=0)


@pytest.mark.parametrize("centre_direction", [[0.0, 1.0, 0.0], [-0.15, 0.98, 0.1]], ids=["straight", "kinked"])
def test_bend_twist_coupled_full_span_is_mirror_symmetric_and_its_right_half_is_the_half_model(centre_direction):
    """Independent checks: (1) the mirror image of the loaded full-span wing is itself (left node
    positions y -> -y, frames C_left = M C_right D); (2) its right half, clamped at the centre,
    equals the half model clamped at its root under the same loads (a different model: one half
    member, no mirrored sections, no left member joined to it). With the inner segment swept
    forward and with dihedral ('kinked': a V at the centre, sharp in the half model) the right
    half's first element keeps the half model's frame, the left member's last element its mirror
    image. Measured: asymmetry 1.3e-13 m (straight) / 2.4e-13 m (kinked), 9e-15 / 3.3e-13 m from
    the half model at tip deflections of 0.25 / 0.22 m; tolerance 1e-9 m. Without the section mirroring the asymmetry is 117 mm
    (checked below)."""
    raw = tomllib.loads(HALF_WING)
    raw["members"]["wing"]["segments"][0]["direction_G"] = centre_direction
    half = validate_case(copy.deepcopy(raw), name="test")
    raw["root"]["full_span"] = True
    full = validate_case(raw, name="test")
    assert full.is_full_span and "tip~left" in full.data["loads"]
    assert full.data["members"]["wing~left"]["attach"] == {"to": "wing", "s": 0.0, "end": True}
    n = half.member_elements("wing")
    loads = {"tip": 1.0, "mid": 1.0}
    model = _static_clamped(full, 0.0, {"tip": 1.0, "tip~left": 1.0, "mid": 1.0, "mid~left": 1.0})
    r, C = model.node_positions("wing"), model.node_rotations("wing")
    # the left member from its tip to the plane, reversed: node k is the image of the right's node k
    r_left, C_left = model.node_positions("wing~left")[::-1], model.node_rotations("wing~left")[::-1]
    assert r.shape[0] == r_left.shape[0] == n + 1
    reference = _static_clamped(half, 0.0, loads)
    tip = reference.tip_displacement("wing")
    assert np.abs(r_left @ MIRROR_G - r).max() < 1e-9
    assert np.abs(MIRROR_G @ C @ POLAR_S - C_left).max() < 1e-9
    assert np.abs(reference.node_positions("wing") - r).max() < 1e-9
    assert np.abs(reference.node_rotations("wing") - C).max() < 1e-9
    assert abs(tip[2]) > 0.2                             # a large deflection: the check is not trivial
    # the same full span with the right half's section on the left (no mirror reflection)
    unmirrored = dict(full.sections())
    unmirrored["coupled" + MIRRORED] = unmirrored["coupled"]
    spec = replace(full.model_spec(static_loads={"tip": 1.0, "tip~left": 1.0, "mid": 1.0, "mid~left": 1.0}),
                   body=None, clamped=[("wing", 0.0)], sections=unmirrored)
    wrong = build_model(spec)
    solve_static(wrong, StaticSettings(n_steps=4))
    r_wrong = wrong.node_positions("wing~left")[::-1]
    assert np.abs(r_wrong @ MIRROR_G - wrong.node_positions("wing")).max() > 0.05


def test_half_model_of_joined_members_mirrors_member_by_member():
    """A half model of two joined members (the swept dihedral outer part attached at the kink, a
    tip load on it) mirrors member by member: each image joined by its end where the original's
    start is (the outer image to the inner image's node at the kink). Independent checks as
    above: the loaded full span, clamped at the centre, is mirror-symmetric and its right half is
    the clamped half model. Measured 1.2e-12 m asymmetry, 5.9e-13 m from the half model (tip
    deflection 0.22 m); tolerance 1e-9 m."""
    raw = tomllib.loads(HALF_WING)
    inner, outer = raw["members"]["wing"]["segments"]
    inner["direction_G"] = [-0.15, 0.98, 0.1]                  # a kinked centre as well
    raw["members"]["outer"] = {"start_G": list(4.0 * np.array(inner["direction_G"]) / np.linalg.norm(
        inner["direction_G"])), "segments": [outer], "attach": {"to": "wing", "s": 4.0}}
    raw["members"]["wing"]["segments"] = [inner]
    raw["loads"]["tip"].update(member="outer", s=2.0)
    half = validate_case(copy.deepcopy(raw), name="test")
    raw["root"]["full_span"] = True
    full = validate_case(raw, name="test")
    members = full.data["members"]
    assert list(members) == ["wing", "outer", "wing~left", "outer~left"]
    assert members["outer~left"]["attach"] == {"to": "wing~left", "s": pytest.approx(0.0), "end": True}
    loads = {"tip": 1.0, "tip~left": 1.0, "mid": 1.0, "mid~left": 1.0}
    model = _static_clamped(full, 0.0, loads)
    reference = _static_clamped(half, 0.0, {"tip": 1.0, "mid": 1.0})
    assert abs(reference.tip_displacement("outer")[2]) > 0.2          # a large deflection
    for name in ("wing", "outer"):
        r, r_left = model.node_positions(name), model.node_positions(name + "~left")[::-1]
        assert np.abs(r_left @ MIRROR_G - r).max() < 1e-9
        assert np.abs(reference.node_positions(name) - r).max() < 1e-9


def test_member_in_the_symmetry_plane_is_not_mirrored():
    raw = tomllib.loads(HALF_WING)
    raw["members"]["keel"] = {"start_G": [0.0, 0.0, 0.0], "attach": {"to": "body"}, "chord_direction_G": [0.0, 0.0, -1.0],
                              "segments": [{"type": "straight", "length": 1.0, "direction_G": [1.0, 0.0, 0.0],
                                            "elements": 2, "section": "coupled"}]}
    raw["root"]["full_span"] = True
    with pytest.raises(InputError) as error:
        validate_case(raw, name="test")
    assert error.value.field == "members.keel" and "symmetry plane" in str(error.value)


def test_full_span_mass_properties_are_twice_the_half_model():
    half = _case(HALF_WING)
    full = _case(HALF_WING, full_span=True)
    m_half = build_model(half.model_spec()).total_mass()
    m_full = build_model(full.model_spec()).total_mass()
    # closed form: beam 6 m x 1 kg/m + store 2 kg + body 1 kg, doubled
    assert m_half == pytest.approx(9.0, rel=1e-12)
    assert m_full == pytest.approx(18.0, rel=1e-12)


# ---------------------------------------------------------------- antisymmetric inputs on a half model
@pytest.mark.parametrize("edit, field", [
    (lambda raw: raw["root"].update(cg_G=[0.0, 0.1, 0.0]), "root.cg_G"),
    (lambda raw: raw["root"].update(inertia_G=[[1.0, 0.1, 0.0], [0.1, 1.0, 0.0], [0.0, 0.0, 1.0]]), "root.inertia_G"),
    (lambda raw: raw["loads"].update(centre={"member": "wing", "s": 0.0, "force_G": [0.0, 5.0, 0.0]}),
     "loads.centre.force_G"),
    (lambda raw: raw["loads"].update(centre={"member": "wing", "s": 0.0, "moment_G": [5.0, 0.0, 0.0]}),
     "loads.centre.moment_G"),
])
def test_antisymmetric_input_on_a_half_model_is_refused(edit, field):
    raw = tomllib.loads(HALF_WING)
    edit(raw)
    with pytest.raises(InputError) as error:
        validate_case(raw, name="test")
    assert error.value.field == field
    assert "\n" not in str(error.value)


def test_antisymmetric_flight_inputs_on_a_half_model_are_refused():
    raw = tomllib.loads((CASES / "flying_wing.toml").read_text())
    raw["aero"]["flow_direction_G"] = [1.0, 0.1, 0.0]
    with pytest.raises(InputError) as error:
        validate_case(raw, name="flying_wing")
    assert error.value.field == "aero.flow_direction_G"
    raw = tomllib.loads((CASES / "flying_wing.toml").read_text())
    raw["flight"]["propulsors"][0]["direction_S"] = [0.3, 1.0, 0.0]   # lateral thrust on the plane
    with pytest.raises(InputError) as error:
        validate_case(raw, name="flying_wing")
    assert error.value.field == "flight.propulsors[0].direction_S"


def test_full_span_of_a_clamped_case_is_refused():
    raw = tomllib.loads(HALF_WING)
    raw["root"] = {"type": "clamped", "member": "wing"}
    raw["analyses"]["modes"]["full_span"] = True
    with pytest.raises(InputError) as error:
        validate_case(raw, name="test")
    assert error.value.field == "root.full_span"


# ---------------------------------------------------------------- half vs full span of the bundled aircraft
SETTINGS = {"max_frequency": 50.0}


#: trim tolerance (residual / weight) of the half-vs-full comparisons: the modes of a trim carry its
#: residual (at the default 1e-6 the Helios phugoid of the two models differs by 8.5e-7, at 1e-9 by 1.1e-7)
TIGHT_TRIM = 1e-9


def _tight_trim_case(name):
    path = CASES / f"{name}.toml"
    raw = tomllib.loads(path.read_text())
    raw["flight"]["trim"]["tolerance"] = TIGHT_TRIM
    return validate_case(raw, name=name, path=path)


@pytest.fixture(scope="module")
def helios():
    case = _tight_trim_case("flying_wing")
    full = case.for_analysis({"full_span": True})
    condition = case.flight_spec().conditions[0]
    return flight_point(case, condition, SETTINGS), flight_point(full, condition, SETTINGS)


@pytest.fixture(scope="module")
def bwb():
    case = load_case(CASES / "bwb.toml")
    full = case.for_analysis({"full_span": True})
    condition = case.flight_spec().conditions[0]
    return flight_point(case, condition, SETTINGS), flight_point(full, condition, SETTINGS)


def _trim_error(pair):
    half, full = pair
    return max(abs(full["trim"][k] / half["trim"][k] - 1) for k in ("alpha", "thrust", "flap"))


def _longitudinal_error(pair):
    """Largest relative distance of a half-model eigenvalue (phugoid, short period and every
    symmetric flexible / aerodynamic mode of the JSON's list, 20 slowest) to the nearest full-span one
    (the full span's list, with its antisymmetric modes, reaches less far: compared up to its end)."""
    half, full = pair
    lam_half = np.array([complex(e[0], e[1]) for e in half["eigenvalues"]])
    lam_full = np.array([complex(e[0], e[1]) for e in full["eigenvalues"]])
    lam_half = lam_half[np.abs(lam_half) < 0.95 * np.abs(lam_full).max()]
    assert lam_half.size >= 3, lam_half
    return max(np.min(np.abs(lam_full - lam)) / abs(lam) for lam in lam_half)


def test_helios_full_span_trim_equals_the_half_model(helios):
    # acceptance 1e-6; measured 1.8e-10 (thrust), 1.3e-10 (alpha), 9e-12 (flap); trim tolerance 1e-9 of the weight
    assert _trim_error(helios) < 1e-6


def test_helios_full_span_longitudinal_modes_equal_the_half_model_to_1e_6(helios):
    """Acceptance 1e-6 over the phugoid, the short period and every symmetric mode of the 20
    slowest: measured 5.3e-8 (phugoid), 3e-9 (short period), below 4e-8 for the others. The two
    models are built independently (the half member and its mirrored image joined at the plane,
    no symmetry constraint, against the half member with its plane constraints), so their
    agreement checks the mirroring and the
    linearisation's accuracy: the flight modes' eigen-solve is refined (extended-precision
    stiffness residual) and solved in exact rigid-body / elastic coordinates; without either the
    two differ by 2e-5 (round-off of the 1e10 N/m axial stiffness beside 0.1 1/s flight modes)."""
    assert _longitudinal_error(helios) < 1e-6


def test_helios_full_span_adds_the_lateral_modes(helios):
    half, full = helios
    for key in ("phugoid", "short_period"):
        assert abs(complex(*full[key]) / complex(*half[key]) - 1) < 1e-6
    assert full["modes"]["phugoid"] == full["phugoid"]
    assert half["modes"].keys() == {"phugoid", "short_period"}
    assert {"roll", "spiral", "dutch_roll"} <= full["modes"].keys()
    assert all(full["modes"][k] is not None for k in ("roll", "spiral", "dutch_roll"))


@pytest.mark.slow
def test_bwb_full_span_trim_equals_the_half_model_to_1e_6(bwb):
    """The BWB's reference axis has a kink (V) at the centre (the body swept 8 deg forward on
    either side): the full span's right member keeps the half model's frame at the plane node and
    the mirrored left member its image, so the kink is as sharp as in the half model. Acceptance
    1e-6; measured 7.8e-11 (flap), 2.9e-11 (alpha), 5e-12 (thrust) at the default trim tolerance
    (1e-6 of the weight). One member through the centre (a bisector frame there, the kink spread
    over the two centre elements) was 8.2 % (flap) apart."""
    assert _trim_error(bwb) < 1e-6


@pytest.mark.slow
def test_bwb_full_span_longitudinal_modes_equal_the_half_model_to_1e_6(bwb):
    """Acceptance 1e-6 over the phugoid, the short period and every symmetric mode of the 20
    slowest (as for the Helios): measured 3.5e-9 (short period), 1.8e-9 (phugoid), below 3e-9 for
    the others (an independent build: the half member with its plane constraints against the
    two joined members without them)."""
    assert _longitudinal_error(bwb) < 1e-6
    half, full = bwb
    for key in ("phugoid", "short_period"):
        assert abs(complex(*full[key]) / complex(*half[key]) - 1) < 1e-6


@pytest.mark.slow
def test_bwb_full_span_adds_the_lateral_modes(bwb):
    # measured (condition id1, 68 m/s, strip, max_frequency 50 rad/s): roll -11.27 + 6.55i (coupled
    # with the wing's antisymmetric bending), spiral -0.0060, Dutch roll +0.0034 + 1.055i 1/s
    half, full = bwb
    assert half["modes"].keys() == {"phugoid", "short_period"}
    assert all(full["modes"][k] is not None for k in ("roll", "spiral", "dutch_roll"))


@pytest.mark.slow
def test_helios_of_joined_members_full_span_equals_its_half_model():
    """The Helios half model with its dihedral part a member of its own (attached at the kink, a
    lifting surface [aero.surfaces] with a flap following the inner one) mirrored to full span
    member by member (four members, four surfaces, the flaps' images following 'flap'): trim and
    longitudinal modes as the half model's. Measured: trim 8.4e-11, longitudinal eigenvalues
    7.1e-8; acceptance 1e-6 (as for the one-member half model)."""
    raw = tomllib.loads((CASES / "flying_wing.toml").read_text())
    raw["flight"]["trim"]["tolerance"] = TIGHT_TRIM
    inner, outer = raw["members"]["half_wing"]["segments"]
    raw["members"]["half_wing"]["segments"] = [inner]
    raw["members"]["outer_wing"] = {"start_G": [0.0, 24.384, 0.0], "attach": {"to": "half_wing", "s": 24.384},
                                    "segments": [outer]}
    for item in raw["point_masses"] + raw["flight"]["drag_points"]:
        if item["s"] > 0:
            item["offset_S"] = [0.0, 0.0, -0.9144]      # the kink node's frame is the inner member's now
    raw["aero"]["surfaces"] = {"outer_wing": {"member": "outer_wing", "chord": 2.4384, "reference_axis_chord": 0.25}}
    for key in ("flap_deg", "flap_bounds_deg"):
        raw["flight"]["trim"].pop(key, None)
    raw["controls"] = {"flap": {"member": "half_wing", "s_range": [0.0, 24.384], "deflection_deg": 5.73},
                       "flap_outer": {"member": "outer_wing", "s_range": [0.0, 12.192], "follows": "flap"}}
    case = validate_case(raw, name="split_helios")
    full = case.for_analysis({"full_span": True})
    assert list(full.data["members"]) == ["half_wing", "outer_wing", "half_wing~left", "outer_wing~left"]
    assert full.data["controls"]["flap_outer~left"]["follows"] == "flap"
    condition = case.flight_spec().conditions[0]
    pair = flight_point(case, condition, SETTINGS), flight_point(full, condition, SETTINGS)
    assert _trim_error(pair) < 1e-6
    assert _longitudinal_error(pair) < 1e-6
    assert all(pair[1]["modes"][k] is not None for k in ("roll", "spiral", "dutch_roll"))


def test_image_lattice_equals_the_full_lattice_under_a_symmetric_onset_with_lateral_components():
    """A half lattice with its image (mirror plane xz) against the full lattice of the same wing
    mirrored (built independently, no images) under a mirror-symmetric onset field with lateral
    components (v_y(-y) = -v_y(y), as a bending dihedral wing's motion gives): the strip forces
    and the Trefftz-plane strip drags of the right half agree. Measured 2e-13 (forces) and 8e-13
    (drag); tolerance 1e-10. The Trefftz plane of the half model is normal to the mean onset over
    its panels and their images (no y component): with the half panels' mean alone it was tilted
    and the drag 5 % off."""
    from aero.lattice import build_lattice_from_sections
    from aero.vlm_steady import solve_steady
    n = 7
    y = np.linspace(0.0, 10.0, n)
    r = np.c_[0.1 * y, y, 0.02 * y ** 2]
    e_chord = np.tile([1.0, 0.0, 0.0], (n, 1))
    e_normal = np.c_[np.zeros(n), -0.04 * y, np.ones(n)]
    e_normal /= np.linalg.norm(e_normal, axis=1)[:, None]
    chord, ref = np.linspace(1.5, 0.8, n), np.full(n, 0.25)
    half = build_lattice_from_sections(r, e_chord, e_normal, chord, ref, 4, mirror_plane="xz")

    def both(a):
        return np.vstack([(a @ MIRROR_G)[::-1][:-1], a])
    full = build_lattice_from_sections(both(r), both(e_chord), both(e_normal), np.r_[chord[::-1][:-1], chord],
                                       np.r_[ref[::-1][:-1], ref], 4)

    def onset(lattice):
        p = lattice.colloc_G
        v = np.tile([10.0, 0.0, 0.3], (len(p), 1))
        v[:, 1] = 0.02 * p[:, 1] * (1 + 0.1 * p[:, 0])
        v[:, 2] += 0.05 * np.abs(p[:, 1])
        return v
    e_wake = np.array([1.0, 0.0, 0.0])
    r_half = solve_steady(half, onset(half), 1.2, wake_direction=e_wake)
    r_full = solve_steady(full, onset(full), 1.2, wake_direction=e_wake)
    F_half, F_full = r_half.strip_loads().force_G, r_full.strip_loads().force_G[n - 1:]
    assert np.abs(F_full - F_half).max() < 1e-10 * np.abs(F_half).max()
    D_half, D_full = r_half.induced_drag_trefftz_strips, r_full.induced_drag_trefftz_strips[n - 1:]
    assert np.abs(D_full - D_half).max() < 1e-10 * np.abs(D_half).max()


@pytest.fixture(scope="module")
def helios_vlm():
    """The VLM Helios, half and full span, trimmed to 1e-9 of the weight, the linear lattice
    rebuilt on every shape change (geometry_tolerance 1e-7 chords: at the default 0.01 each model's
    lattice belongs to the last shape it was rebuilt on, which differs between them: trims 1.2e-7
    apart) and its wake states kept (reduction_tolerance 0; about 2 min).

    The wake reduction is a convergence setting, and the half / full identity is one of the
    models: reduced, each model's short period carries its own reduction's error, which is larger
    than their gap (the half model's short period moves by 8.7e-3 / 1.2e-4 / 1.3e-5 at
    reduction_tolerance 1e-4 / 1e-6 / 1e-8). The full lattice's reduction keeps its symmetric part apart
    (aero.model_reduction.reduce_mirror_symmetric, the half lattice's order and Hankel singular
    values): the two short periods are then 2.6e-6 / 4.8e-6 / 1.6e-5 apart at 1e-4 / 1e-6 / 1e-8
    (4.6e-3 / 1.9e-5 at 1e-4 / 1e-6 reducing the full lattice at once), the difference of two
    Gramian computations at that sensitivity; the phugoid does not see the reduction (4.4e-7 /
    4.0e-7 at 1e-4 / 1e-6, 4.2e-7 without)."""
    path = CASES / "flying_wing.toml"
    raw = tomllib.loads(path.read_text())
    raw["flight"]["trim"]["tolerance"] = TIGHT_TRIM
    raw["aero"]["vlm"]["geometry_tolerance"] = 1e-7
    raw["aero"]["vlm"]["reduction_tolerance"] = 0.0
    case = validate_case(raw, name="flying_wing", path=path)
    full = case.for_analysis({"full_span": True})
    condition = case.flight_spec().conditions[0]
    return flight_point(case, condition, SETTINGS, kind="vlm"), flight_point(full, condition, SETTINGS, kind="vlm")


@pytest.mark.slow
def test_helios_vlm_full_span_trim_equals_the_half_model(helios_vlm):
    # the image lattice and the full lattice give the same steady loads: measured 1e-12; acceptance 1e-6
    assert _trim_error(helios_vlm) < 1e-6


@pytest.mark.slow
def test_helios_vlm_full_span_longitudinal_modes_equal_the_half_model_to_1e_6(helios_vlm):
    """Acceptance 1e-6. Measured: phugoid 4.2e-7, short period 2.0e-10. The nonlinear steady
    lattice's load derivatives are central differences of the aerodynamic loads alone (the
    elastic forces off: with them in the difference their round-off put the phugoids 6.3e-6
    apart; steady_load_derivatives) at a step of 1e-5 (the lattice solve's own round-off over a
    step of 1e-6: 4.7e-6)."""
    half, full = helios_vlm
    for key in ("phugoid", "short_period"):
        assert abs(complex(*full[key]) / complex(*half[key]) - 1) < 1e-6


@pytest.mark.slow
def test_helios_vlm_full_span_longitudinal_modes_regression(helios_vlm):
    # measured 4.2e-7 (phugoid), 2.0e-10 (short period); tolerance 1e-6 / 1e-9
    half, full = helios_vlm
    for key, tol in (("phugoid", 1e-6), ("short_period", 1e-9)):
        assert abs(complex(*full[key]) / complex(*half[key]) - 1) < tol
    assert {"roll", "spiral", "dutch_roll"} <= full["modes"].keys()


def test_full_span_flap_strips_are_the_half_models_mirrored():
    # the BWB's elevon on the inner 3/4 of the wing (not at the centre): on the right member the
    # half model's strips, on the left member their mirror images (a control following 'flap'):
    # one control 'flap' over the coupling's strips
    case = load_case(CASES / "bwb.toml")
    full = case.for_analysis({"full_span": True})
    (half_control,) = case.control_surfaces()
    half_gain = case._gains(case.member_axes())["flap"]
    model = build_model(full.model_spec())
    assert full.lifting_members() == ["half_wing", "half_wing~left"]
    gains = full.coupling_gains(full.control_gains(model), full.control_surfaces(), model, full.lifting_members())
    assert gains.keys() == {"flap"}
    n = half_gain.size
    assert np.array_equal(gains["flap"][:n], half_gain)
    assert np.array_equal(gains["flap"][n:], half_gain[::-1])
    assert 0 < np.count_nonzero(half_gain) < half_gain.size and not half_gain[0]


def test_yaw_moment_doublet_excites_the_dutch_roll_at_its_linear_frequency():
    """A yaw-moment doublet (+-100 N m about z_G on the body node, each half a quarter of the
    Dutch roll period) on the full-span Helios (strip), integrated by the trapezoidal rule on the
    linear free-free system about trim: the body's side velocity after the doublet (from 40 s
    after it, the roll and spiral decayed) is a damped sinusoid whose fitted frequency and decay
    rate (response.fit_damped_sinusoid: Prony start, least squares) equal the eigenvalue labelled
    dutch_roll by the lateral-mode identification. The aircraft has no fin (no rudder to move): the
    moment stands for one. Measured: frequency 3e-5, decay rate 1e-4; tolerance 1e-3 (the
    acceptance: a few %). The Dutch roll of this aircraft is a slow (32 s) sideslip oscillation."""
    import exudyn as exu
    import exudyn.itemInterface as eii
    from mbs_wing.physics.response import fit_damped_sinusoid, input_vector, output_jacobian, trapezoidal_descriptor
    full = load_case(CASES / "flying_wing.toml").for_analysis({"full_span": True})
    flight = full.flight_spec()
    ff = full.free_flight(flight.conditions[0])
    mbs, body = ff.model.mbs, ff.model.body_node
    load = mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=body)),
                                            loadVector=[0.0, 0.0, 0.0]))
    ff.model.assemble()
    ff.trim(flight.trim)
    ff.coupling.enable_unsteady()
    state = ff.model.state()
    system = ff.linearise(state)
    ff.flight_modes(system)
    lam = ff.lateral_modes["dutch_roll"].eigenvalue
    b = input_vector(ff.coupling, system, state, lambda v: mbs.SetLoadParameter(load, "loadVector", [0.0, 0.0, v]), 10.0)
    side = {"side_velocity": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.Velocity)[1])}
    _, J_q, J_v = output_jacobian(ff.model, side, system.structure.free, state, T=system.structure.T)
    half = np.pi / lam.imag / 2          # each half of the doublet
    t = np.arange(0.0, 200.0 + 1e-9, 0.1)
    moment = 100.0 * (np.where(t < half, 1.0, 0.0) - np.where((t >= half) & (t < 2 * half), 1.0, 0.0))
    z = trapezoidal_descriptor(system.A, system.E, np.outer(moment, b), t)
    n = system.n_q
    v = (z[:, :n] @ J_q.T + z[:, n:2 * n] @ J_v.T)[:, 0]
    after = t >= 2 * half + 40.0
    fit = fit_damped_sinusoid(t[after], v[after])
    assert fit.amplitude > 1e-2                       # m/s: the doublet excites it
    assert fit.omega == pytest.approx(lam.imag, rel=1e-3)
    assert fit.sigma == pytest.approx(lam.real, rel=1e-3)


@pytest.mark.slow
def test_nonlinear_yaw_moment_doublet_excites_the_dutch_roll_at_its_linear_frequency():
    """The same yaw-moment doublet on the full-span Helios integrated nonlinearly (Exudyn, the
    trim supports released, 120 s at 0.05 s: about 2 min): the fitted side-velocity sinusoid after
    the doublet has the frequency and decay rate of the linear dutch_roll eigenvalue. Measured:
    frequency 1.4e-5, decay rate 2.3e-4; tolerance 1e-3 (the acceptance: a few %)."""
    import exudyn as exu
    import exudyn.itemInterface as eii
    from mbs_wing.physics.response import ResponseInputs, fit_damped_sinusoid, flight_response
    full = load_case(CASES / "flying_wing.toml").for_analysis({"full_span": True})
    flight = full.flight_spec()
    linear = full.free_flight(flight.conditions[0])          # the eigenvalue, on a model of its own
    linear.trim(flight.trim)
    linear.coupling.enable_unsteady()
    linear.flight_modes(linear.linearise(linear.model.state()))
    lam = linear.lateral_modes["dutch_roll"].eigenvalue
    half = np.pi / lam.imag / 2
    ff = full.free_flight(flight.conditions[0])
    mbs, body = ff.model.mbs, ff.model.body_node

    def yaw_moment(mbs_, t, load):
        if ff.model.in_static_solve:
            return [0.0, 0.0, 0.0]
        return [0.0, 0.0, 100.0 if t < half else -100.0 if t < 2 * half else 0.0]
    mbs.AddLoad(eii.LoadTorqueVector(markerNumber=mbs.AddMarker(eii.MarkerNodeRigid(nodeNumber=body)),
                                     loadVector=[0.0, 0.0, 0.0], loadVectorUserFunction=yaw_moment))
    ff.model.assemble()
    trim = ff.trim(flight.trim)
    side = {"side_velocity": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.Velocity)[1])}
    settings = replace(flight.trim, initial={**flight.trim.initial, **trim.values()})
    r = flight_response(ff, settings, ResponseInputs(), t_end=120.0, step_size=0.05, outputs=side)
    t, v = r.t_nonlinear, r.nonlinear["side_velocity"]
    assert t[-1] == pytest.approx(120.0)
    after = t >= 2 * half + 40.0
    fit = fit_damped_sinusoid(t[after], v[after])
    assert fit.amplitude > 1e-2
    assert fit.omega == pytest.approx(lam.imag, rel=1e-3)
    assert fit.sigma == pytest.approx(lam.real, rel=1e-3)
