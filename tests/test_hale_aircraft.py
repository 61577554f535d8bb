"""SHARPy's flexible HALE aircraft with its aerodynamics (cases/hale_aircraft.toml): the lattice
against the independent one built from SHARPy's exported model (tests/independent_rigid_aircraft.py,
benchmarks/peers/data/hale_aircraft.json), the steady loads of free flight's lattice against it and
against SHARPy's own static sideslip loads, then trim and flight-dynamic eigenvalues of the flexible
aircraft against SHARPy 2.4 on the same model (benchmarks/peers/hale_aircraft.py ->
benchmarks/peers/results/hale_aircraft.json: StaticTrim, then the linearised aeroelastic system
with the unsteady lattice, roots labelled by the rigid-body content of their eigenvectors).

Everything is compared at SHARPy's mesh: 6 elements on right_wing give SHARPy's 33 nodes and its
lattice (one spanwise panel per node interval, 4 chordwise, the 5 m wake)."""
import copy
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from independent_rigid_aircraft import lattice_from_model, rigid_mass_properties
from aero.vlm_steady import SteadyVLM
from mbs_wing.errors import InputError
from mbs_wing.pipeline import load_case, validate_case
from mbs_wing.schema.document import read_document

ROOT = Path(__file__).resolve().parents[1]
PEERS = ROOT / "benchmarks" / "peers"
sys.path.insert(0, str(PEERS))
import hale_project  # noqa: E402  (the project's side of the comparison; labels roots as SHARPy's script)

MODEL = json.loads((PEERS / "data" / "hale_aircraft.json").read_text())
# SHARPy 2.4 on its own HALE model (generate_hale.py, n_elem_multiplier 1, M = 4, 20 wake panels,
# dt 0.025 s): StaticTrim from 3.5 deg / 0 / 5 N, then LinearAeroelastic + AsymptoticStability
SHARPY = json.loads((PEERS / "results" / "hale_aircraft.json").read_text())
# SHARPy 2.4 StaticCoupled at alpha 3.976 deg, elevator -1.500 deg, yaw -1 / 0 / +1 deg, every
# stiffness x 1e4, no gravity (benchmarks/peers/hale_sideslip.py)
SIDESLIP = json.loads((PEERS / "results" / "hale_sideslip.json").read_text())
CASE = ROOT / "cases" / "hale_aircraft.toml"
SHARPY_ELEMENTS = hale_project.SHARPY_ELEMENTS


def euler_to_A(alpha_deg, yaw_deg):
    """SHARPy's euler2rot(0, alpha, yaw) transposed times the free stream: the onset direction in
    the A frame (x aft, y right, z up) of a body pitched by alpha and yawed by yaw."""
    a, p = np.radians(alpha_deg), np.radians(yaw_deg)
    Ry = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    Rz = np.array([[np.cos(p), -np.sin(p), 0], [np.sin(p), np.cos(p), 0], [0, 0, 1]])
    return (Rz @ Ry).T @ np.array([1.0, 0.0, 0.0])


def test_hale_lattice_is_sharpys():
    """At SHARPy's 33 nodes the case's lattice (all seven lifting members in one lattice) is the
    independent one built from SHARPy's exported surfaces: 112 panels, the same collocation points,
    areas and normals (measured 1.1e-16 m; tolerance 1e-12), 35.75 m^2, and the wake of
    wake_length_chords x the lattice's mean chord is SHARPy's 5 m (20 panels of 0.25 m)."""
    case = load_case(CASE)
    lattice = case.coupling("vlm", elements=SHARPY_ELEMENTS).operator.lattice
    independent = lattice_from_model(MODEL, 0.0)

    def ordered(lat):
        o = np.lexsort(np.round(lat.colloc_G, 9).T[::-1])
        return lat.colloc_G[o], lat.area[o], np.abs(lat.normal_G[o])

    assert lattice.n_panels == independent.n_panels == 112
    for ours, theirs in zip(ordered(lattice), ordered(independent)):
        np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)
    assert lattice.reference_area == pytest.approx(35.75, rel=1e-12)
    wake_m = case.aero_spec().vlm.wake_length_chords * lattice.mean_chord
    assert wake_m == pytest.approx(20 * 0.25, rel=1e-12)


def steady_loads(ff, alpha_deg, elevator_deg, yaw_deg=0.0):
    """(F (3,), M (3,) about the centre of mass) of free flight's nonlinear steady lattice on the
    undeformed aircraft, the flow at alpha and yaw, the elevator deflected."""
    ff.set_state(np.radians(alpha_deg), 0.0, {"elevator": np.radians(elevator_deg)})
    cp = ff.coupling
    cp.set_flow(type(cp.flow)(cp.flow.speed, cp.flow.density, direction_G=tuple(euler_to_A(alpha_deg, yaw_deg))))
    _, r_cm, _ = rigid_mass_properties(MODEL)
    return cp.total_load_G(about_G=r_cm)


@pytest.fixture(scope="module")
def free_flight():
    case = load_case(CASE)
    return case.free_flight(case.flight_spec().conditions[0], None, "vlm", elements=SHARPY_ELEMENTS)


def split_at_the_kinks(model):
    """The neutral model with each wing half's lattice split at its dihedral kink (node 6 / 14)
    into two surfaces, as the case's members are (the wing and its tip)."""
    split = copy.deepcopy(model)
    surfaces = []
    for s in split["lifting_surfaces"]:
        if s["name"] in ("right_wing", "left_wing"):
            surfaces += [dict(s, span_nodes=s["span_nodes"][:7]),
                         dict(s, name=s["name"] + "_tip", span_nodes=s["span_nodes"][6:])]
        else:
            surfaces.append(s)
    split["lifting_surfaces"] = surfaces
    return split


def test_hale_free_flight_lattice_loads_match_the_independent_lattice(free_flight):
    """Free flight's nonlinear steady lattice (near-field Kutta-Joukowski forces on every bound
    segment, straight 5 m wake along the flow) on the undeformed aircraft at alpha 3.976 deg, yaw 0
    and +-1 deg, against the independent steady lattice (SteadyVLM, 5 m wake) of the same surfaces
    split at the dihedral kinks as the case's members are. Elevator 0: measured 4e-16 of the lift
    in every force and moment (m) component (tolerance 1e-12). Elevator -1.5 deg: the case's control
    turns the tail plane's panel normals, the independent model rotates the tail plane about its
    hinge (panel positions too): measured 1.5e-5 / 1.5e-4 (tolerance 5e-5 / 5e-4); the pitching
    moments differ by 0.11 N m, 0.001 deg of elevator.
    A lattice surface through the kink instead (SHARPy's and the independent model's wing half):
    the coinciding chordwise bound segments of a junction are one vortex line shared by both end
    strips, so the split lattice equals the one-surface wing half (lift and side force at 1 deg of
    yaw measured 3e-14; tolerance 1e-10)."""
    _, r_cm, _ = rigid_mass_properties(MODEL)
    split = split_at_the_kinks(MODEL)
    for elevator, tol_F, tol_M in ((0.0, 1e-12, 1e-12), (-1.49970, 5e-5, 5e-4)):
        lattice = lattice_from_model(split, np.radians(elevator))
        for yaw in (-1.0, 0.0, 1.0):
            F, M = steady_loads(free_flight, 3.97583, elevator, yaw)
            onset = 10.0 * euler_to_A(3.97583, yaw)
            res = SteadyVLM(lattice, onset, wake_length=5.0).solve(onset, 1.225, moment_point_G=r_cm, v_ref_G=onset)
            lift = abs(res.total_force_G[2])
            np.testing.assert_allclose(F, res.total_force_G, rtol=0, atol=tol_F * lift)
            np.testing.assert_allclose(M, res.total_moment_G, rtol=0, atol=tol_M * lift * 1.0)
    whole = lattice_from_model(MODEL, 0.0)
    loads = {}
    for yaw in (-1.0, 0.0):
        onset = 10.0 * euler_to_A(3.97583, yaw)
        loads[yaw] = SteadyVLM(whole, onset, wake_length=5.0).solve(onset, 1.225, moment_point_G=r_cm, v_ref_G=onset)
    F0, _ = steady_loads(free_flight, 3.97583, 0.0, 0.0)
    F1, _ = steady_loads(free_flight, 3.97583, 0.0, -1.0)
    assert abs(F0[2] / loads[0.0].total_force_G[2] - 1) < 1e-10
    assert abs(F1[1] / loads[-1.0].total_force_G[1] - 1) < 1e-10


def test_hale_sideslip_derivatives_match_sharpys_static_lattice(free_flight):
    """Side force, rolling and yawing moment per degree of yaw at SHARPy's rigid-limit trim
    attitude (alpha 3.976 deg, elevator -1.500 deg), central differences over +-1 deg, against
    SHARPy's StaticCoupled loads (results/hale_sideslip.json): side force measured +1.23 % (the
    rolling and yawing moments within it; the independent lattice, which now equals the case's:
    +1.2 %, -0.4 %, -0.6 %); tolerance 3 %. Lift at yaw 0: tolerance 0.2 %."""
    alpha, elevator = SIDESLIP["alpha_deg"], SIDESLIP["elevator_deg"]
    lo, mid, hi = (steady_loads(free_flight, alpha, elevator, yaw) for yaw in (-1.0, 0.0, 1.0))
    ours = {"dY_dyaw_N_per_deg": (hi[0][1] - lo[0][1]) / 2, "dMx_dyaw_Nm_per_deg": (hi[1][0] - lo[1][0]) / 2,
            "dMz_dyaw_Nm_per_deg": (hi[1][2] - lo[1][2]) / 2}
    theirs = SIDESLIP["per_degree_of_yaw"]["sharpy"]
    for key, value in ours.items():
        assert value == pytest.approx(theirs[key], rel=0.03), key
    assert mid[0][2] == pytest.approx(SIDESLIP["sharpy"][1]["force_A_N"][2], rel=2e-3)


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["controls"]["elevator_left"].update(follows="canard"), "controls.elevator_left.follows"),
    (lambda d: d["controls"]["elevator_left"].update(follows="elevator_left"), "controls.elevator_left.follows"),
    (lambda d: d["controls"]["rudder"].update(follows="elevator_left", hinge_chord=0.01), "controls.rudder.follows"),
    (lambda d: d["controls"]["elevator_left"].update(hinge_chord=0.25), "controls.elevator_left.hinge_chord"),
    (lambda d: d["flight"]["trim"].update(variables=["alpha", "thrust", "elevator_left"]), "flight.trim.variables"),
])
def test_hale_following_control_bad_input(edit, field):
    """A following control names another control that does not follow one itself, has its leader's
    hinge and is no trim variable: one-line errors naming the field, when the case is loaded."""
    raw = read_document(CASE)
    edit(raw)
    with pytest.raises(InputError) as error:
        validate_case(raw, name="hale_aircraft")
    assert error.value.field == field


def test_hale_elevator_deflects_both_tail_halves_trailing_edge_down(free_flight):
    """The elevator's gains: +1 on the right tail plane's strips (z_S up), -1 on the left's (z_S
    down, the following control's gearing), none elsewhere; the rudder's -1 on the fin's (z_S to
    the left: trailing edge left positive)."""
    cp, gains = free_flight.coupling, free_flight.control_gains
    strips = cp.geometry.member_strips
    assert set(gains) == {"elevator", "rudder"}
    for name, member, value in (("elevator", "right_tail", 1.0), ("elevator", "left_tail", -1.0), ("rudder", "fin", -1.0)):
        assert np.all(gains[name][strips[member]] == value)
    assert np.count_nonzero(gains["elevator"]) == 8 and np.count_nonzero(gains["rudder"]) == 4


# ---------------------------------------------------------------- flexible aircraft: trim and flight modes
@pytest.fixture(scope="module")
def flexible():
    """The project's trim and labelled roots at SHARPy's mesh (hale_project.run_variant)."""
    return hale_project.run_variant("sharpy_mesh")


def _root(result, name):
    m = result["flight_modes"][name]
    return complex(m["real"], m["imag"])


def _sharpy(name):
    m = SHARPY["flight_modes"][name]
    return complex(m["real"], m["imag"])


@pytest.mark.slow
def test_hale_trim_matches_sharpy(flexible):
    """Trim of the flexible aircraft (alpha, elevator, thrust) against SHARPy's StaticTrim at the same
    model, mesh and 5 m wake: 4.3314 deg / -2.1792 deg / 6.0047 N. Acceptance 0.2 deg / 0.3 deg / 5 %;
    measured -0.007 deg, +0.013 deg, -1.27 %."""
    t, s = flexible["trim"], SHARPY["trim"]
    assert t["alpha_deg"] == pytest.approx(s["alpha_deg"], abs=0.2)
    assert t["elevator_deg"] == pytest.approx(s["elevator_deg"], abs=0.3)
    assert t["thrust_N"] == pytest.approx(s["thrust_N"], rel=0.05)


def _frequency_and_damping(lam):
    """(|lambda| rad/s, damping ratio -Re/|lambda|) of a root (a real root: its rate, ratio 1)."""
    return abs(lam), -lam.real / abs(lam)


@pytest.mark.slow
def test_hale_phugoid_matches_sharpy(flexible):
    """Phugoid against SHARPy's (-0.0591 +- 0.3018i rad/s): acceptance 5 % in frequency, 10 % in
    damping ratio; measured -1.4 % / +1.0 % (our -0.0589 +- 0.2975i)."""
    (w, z), (w_s, z_s) = _frequency_and_damping(_root(flexible, "phugoid")), _frequency_and_damping(_sharpy("phugoid"))
    assert w == pytest.approx(w_s, rel=0.05)
    assert z == pytest.approx(z_s, rel=0.10)


@pytest.mark.slow
def test_hale_short_period_frequency_matches_sharpy(flexible):
    """Short period (the slowest longitudinal oscillation led by w, as SHARPy's script labels it)
    against SHARPy's -3.745 +- 4.074i rad/s: acceptance 5 % in frequency; measured +0.6 %."""
    w, _ = _frequency_and_damping(_root(flexible, "short_period"))
    assert w == pytest.approx(_frequency_and_damping(_sharpy("short_period"))[0], rel=0.05)


@pytest.mark.slow
def test_hale_dutch_roll_damping_matches_sharpy(flexible):
    """Dutch roll damping ratio against SHARPy's (0.807): acceptance 10 %; measured +1.2 %."""
    _, z = _frequency_and_damping(_root(flexible, "dutch_roll"))
    assert z == pytest.approx(_frequency_and_damping(_sharpy("dutch_roll"))[1], rel=0.10)


def _residual(result, name, part):
    """Relative difference of a root's frequency (part 0) or damping ratio (part 1) from SHARPy's."""
    ours, theirs = _frequency_and_damping(_root(result, name))[part], _frequency_and_damping(_sharpy(name))[part]
    return ours / theirs - 1.0


SHORT_PERIOD_CAUSE = ("SHARPy's discrete-time lattice (dt = chord / (4 U) = 0.025 s) is not converged in time for "
                      "this 0.18 s mode: at dt 0.0125 s (8 chordwise and 40 wake panels, "
                      "results/hale_aircraft_x1_M8_w40.json) its damping ratio rises 4.3 % toward this one's, which "
                      "moves -0.3 % from 4 to 8 chordwise panels (continuous time); SHARPy extrapolated to dt -> 0 "
                      "(first order) 0.735, 1.7 % below this one at 8 panels")
ROLL_CAUSE = ("SHARPy's time step: at dt 0.0125 s (M = 8) its roll root is -3.197 rad/s, 5.2 % faster, toward this "
              "one's -3.267 (-3.244 at M = 8: 1.5 % apart); extrapolated to dt -> 0 (first order) -3.354; the four "
              "slowest roll-led real roots correspond: -3.27 / -7.68 / -9.58 / -11.5 against SHARPy's -3.04 / -7.24 / "
              "-9.19 / -10.76")
DUTCH_ROLL_CAUSE = ("SHARPy 2.4's linear Euler-angle propagation: its LinearBeam (use_euler) propagates the Euler "
                    "angles with algebra.deuler_dt, which is not the inverse of the angular-velocity map of the "
                    "rotation matrix algebra.euler2rot its weight terms use (the tan(theta) and sin(phi) couplings "
                    "have the opposite sign; algebra.deuler_dt_NED is the inverse: hale_aircraft.py --check-euler). "
                    "The gap is whole in the aircraft frozen in its trimmed shape (this code -1.034 +- 0.690i, SHARPy "
                    "-0.757 +- 0.491i; the classical rigid model on SHARPy's deformed shape -0.979 +- 0.705i "
                    "quasi-steady, this code's 0.1 % from it); without the linearised weight SHARPy's frozen shape "
                    "meets the classical model (0.4 %), and the classical model with SHARPy's kinematics reproduces "
                    "SHARPy's rigid-limit and frozen-shape roots. With deuler_dt_NED swapped into SHARPy "
                    "(results/hale_aircraft_linear_variants_eulerNED.json) this Dutch roll is -5.7 % in frequency "
                    "from SHARPy's -1.061 +- 0.642i, +2.0 % quasi-steady (the wake states' share: +11 % in SHARPy, "
                    "+3 % here, in the rigid limit alike). SHARPy's own nonlinear simulation (DynamicCoupled through "
                    "a lateral gust, benchmarks/peers/hale_lateral_gust.py) flies its Dutch roll at -1.017 +- 0.636i, "
                    "within 4 % of this root: the error is in SHARPy's linearisation only")
SPIRAL_CAUSE = ("SHARPy 2.4's linear Euler-angle propagation (DUTCH_ROLL_CAUSE): with algebra.deuler_dt_NED swapped "
                "into SHARPy its spiral is -0.396 rad/s flexible (this one -0.378, -4.5 %) and -0.0199 in the rigid "
                "limit (the classical model's with the wake frozen along the trim velocity, as SHARPy's linear lattice has it: "
                "-0.0193); with its deuler_dt the classical model reproduces SHARPy's "
                "rigid-limit -0.143 (-0.141); SHARPy's nonlinear gust response has its spiral at -0.388 rad/s")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=SHORT_PERIOD_CAUSE)
def test_hale_short_period_damping_matches_sharpy(flexible):
    """Short-period damping ratio against SHARPy's 0.677: acceptance 10 %."""
    assert abs(_residual(flexible, "short_period", 1)) <= 0.10


@pytest.mark.slow
def test_hale_short_period_damping_regression(flexible):
    """Today's short-period damping ratio 0.750, +10.9 % off SHARPy's (see SHORT_PERIOD_CAUSE)."""
    assert _residual(flexible, "short_period", 1) == pytest.approx(0.109, abs=0.005)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=ROLL_CAUSE)
def test_hale_roll_matches_sharpy(flexible):
    """Roll subsidence root against SHARPy's -3.039 rad/s: acceptance 5 %."""
    assert abs(_residual(flexible, "roll", 0)) <= 0.05


@pytest.mark.slow
def test_hale_roll_regression(flexible):
    """Today's roll root -3.267 rad/s, +7.5 % off SHARPy's (see ROLL_CAUSE)."""
    assert _residual(flexible, "roll", 0) == pytest.approx(0.0750, abs=0.005)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=DUTCH_ROLL_CAUSE)
def test_hale_dutch_roll_frequency_matches_sharpy(flexible):
    """Dutch-roll frequency against SHARPy's 0.871 rad/s: acceptance 5 %."""
    assert abs(_residual(flexible, "dutch_roll", 0)) <= 0.05


@pytest.mark.slow
def test_hale_dutch_roll_frequency_regression(flexible):
    """Today's Dutch roll, +34.2 % off SHARPy's linear root in frequency (DUTCH_ROLL_CAUSE)."""
    assert _residual(flexible, "dutch_roll", 0) == pytest.approx(0.342, abs=0.01)


SHARPY_EULER_NED = json.loads((PEERS / "results" / "hale_aircraft_linear_variants_eulerNED.json").read_text())


def _sharpy_euler_ned(name):
    """SHARPy's root with its linear Euler-angle propagation made consistent with its rotation
    matrix (algebra.deuler_dt_NED; variant nodal_eulerNED, same trim and model)."""
    m = SHARPY_EULER_NED["nodal_eulerNED"]["flight_modes"][name]
    return complex(m["real"], m["imag"])


def _residual_euler_ned(result, name, part):
    ours, theirs = (_frequency_and_damping(_root(result, name))[part],
                    _frequency_and_damping(_sharpy_euler_ned(name))[part])
    return ours / theirs - 1.0


WAKE_SHARE_CAUSE = ("the wake states' share at the Dutch-roll frequency: they raise SHARPy's Dutch-roll frequency "
                    "by 11 % (frozen shape, flexible and rigid limit alike), this code's by 3 %; quasi-steady the two "
                    "are +2.0 % / -0.7 % apart flexible, -0.5 % / -0.4 % in the rigid limit. SHARPy's wake is "
                    "discrete in time (dt = 0.025 s) and its share is its time step: at dt / 2 (8 chordwise, 40 wake "
                    "panels, results/hale_aircraft_x1_M8_w40_linear_variants_eulerNED.json) its Dutch roll is "
                    "1.192 rad/s (this one -1.9 %), extrapolated to dt -> 0 1.144 (this one +2.2 %)")


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=WAKE_SHARE_CAUSE)
def test_hale_dutch_roll_frequency_matches_sharpy_consistent_euler(flexible):
    """Dutch-roll frequency against SHARPy's with algebra.deuler_dt_NED (1.240 rad/s): acceptance 5 %."""
    assert abs(_residual_euler_ned(flexible, "dutch_roll", 0)) <= 0.05


@pytest.mark.slow
def test_hale_dutch_roll_frequency_consistent_euler_regression(flexible):
    """Today's Dutch roll, -5.7 % in frequency off SHARPy's with deuler_dt_NED (WAKE_SHARE_CAUSE)."""
    assert _residual_euler_ned(flexible, "dutch_roll", 0) == pytest.approx(-0.057, abs=0.005)


@pytest.mark.slow
def test_hale_dutch_roll_damping_and_spiral_match_sharpy_consistent_euler(flexible):
    """Dutch-roll damping ratio (SHARPy with deuler_dt_NED: 0.856) and spiral (-0.396 rad/s):
    acceptance 10 % and 5 %; measured -4.6 % and -4.5 %."""
    assert abs(_residual_euler_ned(flexible, "dutch_roll", 1)) <= 0.10
    assert abs(_residual_euler_ned(flexible, "spiral", 0)) <= 0.05


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason=SPIRAL_CAUSE)
def test_hale_spiral_matches_sharpy(flexible):
    """Spiral root against SHARPy's -1.127 rad/s: acceptance 5 %."""
    assert abs(_residual(flexible, "spiral", 0)) <= 0.05


@pytest.mark.slow
def test_hale_spiral_regression(flexible):
    """Today's spiral root, -66.5 % off SHARPy's (SPIRAL_CAUSE). The slower root at
    -0.0043 rad/s is the neutral heading mode (a pure heading change, zero analytically; the
    finite-difference Jacobians leave it there), left out below 0.01 rad/s as SHARPy's exact zero."""
    lam = _root(flexible, "spiral")
    assert lam.imag == 0.0
    assert _residual(flexible, "spiral", 0) == pytest.approx(-0.665, abs=0.01)


# SHARPy 2.4 at half its time step: 8 chordwise and 40 wake panels (the same 5 m wake), dt = c / (8 U)
# = 0.0125 s (benchmarks/peers/hale_aircraft.py --chordwise 8 --wake 40)
SHARPY_M8 = json.loads((PEERS / "results" / "hale_aircraft_x1_M8_w40.json").read_text())


@pytest.fixture(scope="module")
def flexible_m8():
    """The project's trim and labelled roots at SHARPy's mesh with 8 chordwise panels (about 1 min)."""
    return hale_project.run_variant("sharpy_mesh_M8")


def _sharpy_m8(name):
    m = SHARPY_M8["flight_modes"][name]
    return complex(m["real"], m["imag"])


SHARPY_M8_EULER_NED = json.loads((PEERS / "results" / "hale_aircraft_x1_M8_w40_linear_variants_eulerNED.json")
                                 .read_text())["nodal_eulerNED"]


@pytest.mark.slow
def test_hale_short_period_and_roll_match_sharpy_at_half_its_time_step(flexible_m8):
    """Short period and roll against SHARPy at 8 chordwise panels, where its discrete-time lattice
    steps at 0.0125 s (SHORT_PERIOD_CAUSE, ROLL_CAUSE: at 0.025 s, 1-3 steps per time constant of
    these modes, it is not converged in time; this project's lattice is continuous in time).
    SHARPy: short period -3.879 +- 3.890i, roll -3.197 rad/s. Acceptance 5 % in frequency, 10 % in
    damping ratio; measured short period +0.9 % / +5.9 % (-4.145 +- 3.678i), roll +1.5 % (-3.244)."""
    (w, z), (w_s, z_s) = (_frequency_and_damping(_root(flexible_m8, "short_period")),
                          _frequency_and_damping(_sharpy_m8("short_period")))
    assert w == pytest.approx(w_s, rel=0.05)
    assert z == pytest.approx(z_s, rel=0.10)
    assert abs(_root(flexible_m8, "roll")) == pytest.approx(abs(_sharpy_m8("roll")), rel=0.05)


@pytest.mark.slow
@pytest.mark.parametrize("mode", ["phugoid", "short_period", "roll", "spiral", "dutch_roll"])
def test_hale_flight_modes_match_sharpy_at_half_its_time_step_with_consistent_euler_kinematics(flexible_m8, mode):
    """Every flight mode against SHARPy at half its time step (8 chordwise panels, dt 0.0125 s) with
    its linear Euler-angle propagation made the inverse of its rotation matrix's rate map
    (algebra.deuler_dt_NED swapped in: DUTCH_ROLL_CAUSE; results/hale_aircraft_x1_M8_w40_linear_
    variants_eulerNED.json, same trim and model; the longitudinal and roll roots are unchanged by
    the swap). Acceptance 5 % in frequency, 10 % in damping ratio. Measured (stored runs of both):
    phugoid -1.5 % / +1.7 %, short period +0.9 % / +5.9 %, roll +1.5 %, spiral -4.1 %, Dutch roll
    -2.3 % / -2.8 % (ours -0.953 +- 0.669i)."""
    m = SHARPY_M8_EULER_NED["flight_modes"][mode]
    (w, z), (w_s, z_s) = (_frequency_and_damping(_root(flexible_m8, mode)),
                          _frequency_and_damping(complex(m["real"], m["imag"])))
    assert w == pytest.approx(w_s, rel=0.05)
    assert z == pytest.approx(z_s, rel=0.10)


# ---------------------------------------------------------------- stiffened aircraft (the rigid limit)
# The classical rigid-aircraft model of the same lattice (benchmarks/peers/hale_rigid_model.py: the
# aero package's steady lattice from SHARPy's exported model, tests/independent_rigid_aircraft.py,
# Etkin & Reid small-perturbation equations, 5 m wake)
RIGID_MODEL = json.loads((PEERS / "results" / "hale_aircraft_rigid_model.json").read_text())["independent"]["wake_5m"]


def test_stiffened_section_scales_every_stiffness_by_the_factor():
    """stiffened(section, f) multiplies the whole section stiffness by f (closed form). The HALE's
    sections have bending stiffness 40 x their axial / shear stiffness ratio allows under a cap at
    the axial stiffness (EI_z 6e6 N m^2, GA 1.5e5 N): a cap there turned every factor into x 0.025,
    a softened aircraft whose first static solve failed."""
    from mbs_wing.build import laminates_from_data, section_from_table, stiffened
    case = load_case(CASE)
    for name, table in case.data["sections"].items():
        section = section_from_table(table, name, laminates_from_data(case.data))
        for factor in (10.0, 1e4):
            np.testing.assert_array_equal(stiffened(section, factor).stiffness, factor * section.stiffness)


@pytest.fixture(scope="module")
def stiffened_trim():
    case = load_case(CASE)
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0], 1e4, "vlm", elements=SHARPY_ELEMENTS)
    return ff.trim(flight.trim)


def test_hale_stiffened_free_flight_trims_as_the_classical_rigid_model(stiffened_trim):
    """Free flight of the joined-member aircraft with every stiffness x 1e4 (wing, tips, fuselage,
    fin and tail plane, the 50 kg point mass at the root) trims; angle of attack and elevator against
    the classical rigid model of the same lattice (3.9795 deg, -1.5056 deg; its wing halves one
    lattice surface through the dihedral kink, 6e-4 more lift than the case's split one, and an
    all-moving elevator): measured -0.005 deg / +0.006 deg (tolerance 0.02 deg); the wing tip
    deflects below 1 mm (the flexible aircraft's: metres)."""
    trim = stiffened_trim
    assert np.degrees(trim.alpha) == pytest.approx(RIGID_MODEL["alpha_deg"], abs=0.02)
    assert np.degrees(trim.controls["elevator"]) == pytest.approx(RIGID_MODEL["elevator_deg"], abs=0.02)
    assert 0.0 < max(abs(v) for v in trim.tip_deflection.values()) < 1e-3


@pytest.fixture(scope="module")
def rigid_quasi_steady():
    """The project's aircraft with every stiffness x 1e4, linearised quasi-steady (the classical
    model's aerodynamics): hale_project.run_variant('sharpy_mesh_stiff_qs')."""
    return hale_project.run_variant("sharpy_mesh_stiff_qs")


def _relative(ours, theirs):
    """(frequency, damping-ratio) relative differences of two roots."""
    (w, z), (w_t, z_t) = _frequency_and_damping(ours), _frequency_and_damping(theirs)
    return w / w_t - 1.0, z / z_t - 1.0


def _classical(name):
    m = RIGID_MODEL["modes"][name]
    return complex(m["real"], m["imag"])


# The classical model (RIGID_MODEL) has the aerodynamics of this project's steady lattice in free
# flight: the straight 5 m wake along the mean relative wind of each perturbed state (sideslip and
# rates included). With the wake frozen along the trim velocity instead (the classical body-fixed
# wake, results/hale_aircraft_rigid_model.json 'wake_5m_along_trim_velocity') the same lattice's
# spiral is -0.0193 rad/s, 6.6 % faster: the spiral is the small difference L_v N_r - L_r N_v.


@pytest.mark.slow
@pytest.mark.parametrize("mode, measured", [("phugoid", (-0.0016, 0.0006)), ("dutch_roll", (0.0008, 0.0005))])
def test_hale_rigid_limit_matches_the_classical_rigid_model(rigid_quasi_steady, mode, measured):
    """Rigid limit (stiffness x 1e4, quasi-steady): phugoid and Dutch roll against the classical
    model of the same lattice (-0.05706 +- 0.2238i, -1.1589 +- 0.7946i): acceptance 1 % in frequency
    and damping ratio; measured (frequency, damping) in the parameters."""
    for got, expected in zip(_relative(_root(rigid_quasi_steady, mode), _classical(mode)), measured):
        assert abs(got) <= 0.01
        assert got == pytest.approx(expected, abs=0.002)


@pytest.mark.slow
def test_hale_rigid_limit_roll_matches_the_classical_rigid_model(rigid_quasi_steady):
    """Rigid-limit roll subsidence (the project's own labels; beyond the 20 rad/s of SHARPy's
    script) against the classical -39.429 rad/s: acceptance 1 %; measured +0.001 %."""
    roll = complex(*rigid_quasi_steady["project_labels"]["roll"])
    assert abs(roll) / abs(_classical("roll")) - 1 == pytest.approx(0.0, abs=0.002)


@pytest.mark.slow
def test_hale_rigid_limit_short_period_matches_the_classical_rigid_model(rigid_quasi_steady):
    """The rigid limit's short period is overdamped: two real pitch-plunge roots, against the
    classical -14.380 and -24.876 rad/s: acceptance 1 %; measured +0.19 % and +0.01 %."""
    ours = sorted(rigid_quasi_steady["short_period_real_pair"], key=abs)
    theirs = sorted([_classical("short_period_1").real, _classical("short_period_2").real], key=abs)
    for got, expected in zip(ours, theirs):
        assert got / expected - 1 == pytest.approx(0.0, abs=0.002)


@pytest.mark.slow
def test_hale_rigid_limit_spiral_matches_the_classical_rigid_model(rigid_quasi_steady):
    """Rigid-limit spiral against the classical model's -0.01808 rad/s: acceptance 1 %; measured
    +0.11 %. Its position columns on the rigid-body motions come from exact rigid motions of the
    stiff structure (linear.rigid_body_tangent): with the products of Exudyn's tangent the heading
    was not neutral (-1.7 N m/rad of yawing moment per radian) and this spiral -0.0146 rad/s."""
    assert abs(_root(rigid_quasi_steady, "spiral")) / abs(_classical("spiral")) - 1 == pytest.approx(0.0, abs=0.003)


@pytest.mark.slow
def test_hale_rigid_limit_heading_is_neutral(rigid_quasi_steady):
    """A rotation about the vertical with the relative wind turned with it changes no force: the
    heading root is zero analytically. Measured among the project's frozen-shape roots: no root
    between 1e-3 and 1e-2 rad/s (the heading was at -0.0035 rad/s before the exact rigid-body
    columns)."""
    slow = [complex(*z) for z in rigid_quasi_steady["frozen_shape_roots_quasi_steady"] if abs(complex(*z)) < 1e-2]
    assert not slow


# SHARPy 2.4's nonlinear DynamicCoupled from its StaticTrim through a lateral 1-cos gust (0.2 m/s,
# 20 m, along +y_G), 800 steps of 0.025 s (benchmarks/peers/hale_lateral_gust.py --side sharpy)
import hale_lateral_gust  # noqa: E402

LATERAL_GUST_SHARPY = json.loads((PEERS / "results" / "hale_lateral_gust_sharpy.json").read_text())


def test_free_response_fit_recovers_known_roots():
    """hale_lateral_gust.fit_roots on a closed-form free response (a damped oscillation and a real
    exponential with different amplitudes in four signals) returns its roots to 1e-6."""
    t = np.arange(4.5, 20.0, 0.025)
    tt = t - t[0]
    lam_d, lam_s = complex(-0.8, 0.6), -0.5
    signals = [np.real(c * np.exp(lam_d * tt)) + a * np.exp(lam_s * tt)
               for c, a in ((1 + 2j, 0.3), (-0.5 + 0.1j, 1.0), (0.2 - 1j, -0.7), (2.0, 0.05))]
    (sigma, omega, spiral), residual = hale_lateral_gust.fit_roots(t, signals, (-1.0, 0.5, -0.3))
    assert (sigma, omega, spiral) == pytest.approx((-0.8, 0.6, -0.5), abs=1e-6)
    assert residual < 1e-8


def _lateral_gust_fit():
    """Dutch roll and spiral fitted to SHARPy's nonlinear free response after the gust (t >= 4.5 s:
    p, r, v and the bank angle), as hale_lateral_gust.compare does."""
    S = LATERAL_GUST_SHARPY
    h = hale_lateral_gust.with_earth_bank(S["histories"], S["trim"]["alpha_deg"])
    t = np.asarray(S["t"])
    window = t >= hale_lateral_gust.FIT_START_S - 1e-9
    guess = (_sharpy("dutch_roll").real, _sharpy("dutch_roll").imag, _sharpy("spiral").real)
    (sigma, omega, spiral), _ = hale_lateral_gust.fit_roots(t[window], [np.asarray(h[k])[window] for k in
                                                                       ("p", "r", "v", "phi")], guess)
    return complex(sigma, omega), spiral


@pytest.mark.slow
def test_hale_dutch_roll_and_spiral_match_sharpys_nonlinear_gust_response(flexible):
    """The project's linear Dutch roll and spiral against the roots of SHARPy's own nonlinear
    simulation (fitted to its free response after a lateral gust: -1.017 +- 0.636i, -0.388 rad/s;
    the fit recovers the project's roots from the project's own linear response to 1.5 % in
    frequency and 3.3 % in the spiral). Acceptance 5 % in frequency, 10 % in damping ratio, 5 % in
    the spiral's rate; measured -2.6 %, -3.7 %, -2.5 % (SHARPy's linear roots -0.702 +- 0.515i and
    -1.127 are 27 % and 190 % off its own nonlinear response)."""
    dutch, spiral = _lateral_gust_fit()
    (w, z), (w_s, z_s) = _frequency_and_damping(_root(flexible, "dutch_roll")), _frequency_and_damping(dutch)
    assert w == pytest.approx(w_s, rel=0.05)
    assert z == pytest.approx(z_s, rel=0.10)
    assert _root(flexible, "spiral").real == pytest.approx(spiral, rel=0.05)
