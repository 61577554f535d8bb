"""Free flight (trim, flight modes, responses) of an aircraft with several lifting surfaces: a
small conventional aircraft written here (wing with dihedral on the free body, a rigid fuselage
attached to the body, a tail plane attached to the body, a fin on the fuselage, elevator and
rudder), against the independent strip model of tests/independent_strip_aircraft.py (no mbs_wing
code: geometry, mass properties, strip loads with the tail downwash, trim) and the classical
stability-derivative model of tests/independent_rigid_aircraft.py (Etkin & Reid)."""
import copy

import numpy as np
import pytest

from independent_rigid_aircraft import (R_GB, RigidAircraft, VLMRigidAircraft, lateral_matrix, lateral_modes,
                                        longitudinal_matrix, longitudinal_modes, stability_axes_inertia)
from independent_strip_aircraft import StripAircraft
from mbs_wing.errors import InputError
from mbs_wing.pipeline import validate_case

DIHEDRAL = np.radians(5.0)
SPEED, GRAVITY = 20.0, 9.81
STIFFNESS_FACTOR = 1e4


def _section(mass_per_length, GJ, EI_flat, EI_chord, inertia_x):
    # EA and GA well above the bending stiffness (nearly inextensible members), not so far that the
    # rigid limit (the whole section x STIFFNESS_FACTOR) drowns the slow modes in round-off: with
    # 1e10 N the tangent's round-off moved the spiral from -0.0196 to -0.0030 1/s
    return {"GJ": GJ, "EI_flat": EI_flat, "EI_chord": EI_chord, "EA": 1e8, "GA_chord": 1e8, "GA_flat": 1e8,
            "mass_per_length": mass_per_length, "inertia_x": inertia_x, "inertia_flat": 0.3 * inertia_x,
            "inertia_chord": 0.7 * inertia_x}


def _strip(**extra):
    return {"unsteady": "quasi_steady", "added_mass": False, "cd0": 0.01, **extra}


def conventional_aircraft(downwash=0.3, fin=True, dihedral=DIHEDRAL, rigid_tail=True):
    """Raw case tables of the aircraft (numbers of a small UAV, chosen here): wing 10 m span, 1 m
    chord, 5 deg dihedral, 20 kg, its mid-span node the free body (20 kg, centre of mass 0.6 m ahead
    of the wing's quarter chord); a rigid fuselage (10 kg) from 1 m ahead to 4 m aft, attached to
    the body; a rigid tail plane (3 m x 0.5 m, 4 m aft) attached to the body at its left tip, with
    d(epsilon)/d(alpha) = `downwash` and an elevator over its span; a rigid fin (1 m x 0.6 m) on
    the fuselage's tail node with a rudder. Every reference axis at the quarter chord; a propeller
    at the nose. Level flight at 20 m/s, sea level."""
    c, s = np.cos(dihedral), np.sin(dihedral)
    d = {"case": {"name": "conventional_aircraft"},
         "sections": {"wing": _section(2.0, 2e4, 4e4, 2e6, 0.05), "fuselage": _section(2.0, 1e5, 1e5, 1e5, 0.01),
                      "tail": _section(0.5, 1e4, 1e4, 1e5, 0.005)},
         "members": {
             "wing": {"start_G": [0.0, -5.0 * c, 5.0 * s], "chord_direction_G": [1.0, 0.0, 0.0],
                      "segments": [{"type": "straight", "length": 5.0, "elements": 5, "section": "wing",
                                    "direction_G": [0.0, c, -s]},
                                   {"type": "straight", "length": 5.0, "elements": 5, "section": "wing",
                                    "direction_G": [0.0, c, s]}]},
             "fuselage": {"start_G": [-1.0, 0.0, 0.0], "chord_direction_G": [0.0, 0.0, -1.0],
                          "segments": [{"type": "straight", "length": 5.0, "direction_G": [1.0, 0.0, 0.0],
                                        "elements": 5, "section": "fuselage"}],
                          "attach": {"to": "body"}, "rigid": True},
             "tail": {"start_G": [4.0, -1.5, 0.0], "chord_direction_G": [1.0, 0.0, 0.0],
                      "segments": [{"type": "straight", "length": 3.0, "direction_G": [0.0, 1.0, 0.0],
                                    "elements": 6, "section": "tail"}],
                      "attach": {"to": "body"}, "rigid": rigid_tail},
             "fin": {"start_G": [4.0, 0.0, 0.0], "chord_direction_G": [1.0, 0.0, 0.0],
                     "segments": [{"type": "straight", "length": 1.0, "direction_G": [0.0, 0.0, 1.0],
                                   "elements": 3, "section": "tail"}],
                     "attach": {"to": "fuselage", "s": 5.0}, "rigid": rigid_tail}},
         "root": {"type": "free_body", "member": "wing", "s": 5.0, "mass": 20.0, "cg_G": [-0.6, 0.0, 0.0],
                  "inertia_G": [[4.0, 0.0, 0.0], [0.0, 6.0, 0.0], [0.0, 0.0, 8.0]]},
         "aero": {"member": "wing", "chord": 1.0, "reference_axis_chord": 0.25, "density": 1.225, "strip": _strip(),
                  "surfaces": {
                      "tail_plane": {"member": "tail", "chord": 0.5, "reference_axis_chord": 0.25,
                                     "downwash_gradient": downwash,
                                     "strip": _strip(flap_effectiveness=0.5, flap_cm=-0.1)},
                      "fin": {"member": "fin", "chord": 0.6, "reference_axis_chord": 0.25,
                              "strip": _strip(flap_effectiveness=0.5, flap_cm=-0.1)}}},
         "controls": {"elevator": {"member": "tail", "s_range": [0.0, 3.0], "kind": "elevator"},
                      # the fin's z_S is -y_G (span up, chord aft): gearing -1 gives the rudder sign of
                      # docs/conventions.md (positive trailing edge left)
                      "rudder": {"member": "fin", "s_range": [0.0, 1.0], "kind": "rudder", "gearing": -1.0}},
         "flight": {"conditions": [{"name": "cruise", "speed": SPEED, "density": 1.225}],
                    "gravity": GRAVITY,
                    "propulsors": [{"member": "fuselage", "s": 0.0, "direction_S": [-1.0, 0.0, 0.0]}],
                    "trim": {"variables": ["alpha", "thrust", "elevator"], "thrust": 20.0, "alpha_deg": 2.0}},
         "analyses": {"modes": {"type": "flight_modes", "models": ["strip"], "max_frequency": 50.0}}}
    if not fin:
        del d["members"]["fin"], d["aero"]["surfaces"]["fin"], d["controls"]["rudder"]
    return d


def half_aircraft():
    """The right half of conventional_aircraft(fin=False, dihedral=0) as a symmetric half model
    (its body node frame must be a pure yaw of G: no dihedral kink there): the right wing from the
    plane, half the fuselage's mass and section inertia per length, half the body, the right half of the tail plane
    attached to the body on the plane, the propeller on the plane (share 0.5)."""
    d = conventional_aircraft(fin=False, dihedral=0.0)
    d["members"]["wing"].update(start_G=[0.0, 0.0, 0.0], segments=[d["members"]["wing"]["segments"][1]])
    for key in ("mass_per_length", "inertia_x", "inertia_flat", "inertia_chord"):   # the fuselage on the plane
        d["sections"]["fuselage"][key] /= 2
    d["members"]["tail"].update(start_G=[4.0, 0.0, 0.0], segments=[dict(d["members"]["tail"]["segments"][0],
                                                                        length=1.5, elements=3)])
    d["root"].update(s=0.0, mass=10.0, inertia_G=[[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0]],
                     symmetric_half=True)
    d["controls"]["elevator"]["s_range"] = [0.0, 1.5]
    # at the fuselage's node on the wing (the same line of action as at the nose)
    d["flight"]["propulsors"] = [{"member": "fuselage", "s": 1.0, "direction_S": [-1.0, 0.0, 0.0], "share": 0.5}]
    return d


def _trimmed(raw, kind="strip", stiffness_factor=STIFFNESS_FACTOR):
    case = validate_case(copy.deepcopy(raw))
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0], stiffness_factor=stiffness_factor, kind=kind)
    return ff, ff.trim(flight.trim)


@pytest.fixture(scope="module")
def independent():
    raw = conventional_aircraft()
    ac = StripAircraft(raw)
    alpha, elevator, thrust = ac.trim(SPEED, GRAVITY, "elevator")
    ac.at_trim(SPEED, alpha, {"elevator": elevator})
    lon, lat, _, _ = VLMRigidAircraft.derivatives(ac, rel_step=1e-5, length=10.0)
    Ix, Iy, Iz, Izx = stability_axes_inertia(R_GB.T @ ac.J_G @ R_GB, alpha)
    # theta0: the pitch attitude of the stability x axis (along the trim velocity), the flight-path
    # angle: zero in level flight (not alpha, the body's attitude)
    rigid = RigidAircraft(mass=ac.mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=SPEED, theta0=0.0, g=GRAVITY)
    modes = longitudinal_modes(longitudinal_matrix(rigid, lon))
    modes.update(lateral_modes(lateral_matrix(rigid, lat)))
    return {"alpha": alpha, "elevator": elevator, "thrust": thrust,
            "modes": {k: m.eigenvalue for k, m in modes.items()}}


@pytest.fixture(scope="module")
def stiffened():
    ff, trim = _trimmed(conventional_aircraft())
    system = ff.linearise(trim.state)
    _, phugoid, short = ff.flight_modes(system, max_frequency=50.0)
    modes = {"phugoid": phugoid, "short_period": short, **ff.lateral_modes}
    return {"trim": trim, "modes": {k: None if m is None else m.eigenvalue for k, m in modes.items()}}


def test_rigid_limit_trim_equals_the_independent_strip_model(independent, stiffened):
    """Angle of attack, elevator and thrust (= drag) of the stiffened aircraft (sections x 1e4;
    fuselage, tail plane and fin `rigid`) against the independent model's level-flight trim
    (moment balance of wing and tail with the downwash, force balance with the thrust). Measured:
    alpha 2e-4, elevator 4e-4, thrust 2e-4 relative (the stiffened wing's 1e-5 m tip deflection);
    tolerance 2e-3."""
    trim = stiffened["trim"]
    assert trim.alpha == pytest.approx(independent["alpha"], rel=2e-3)
    assert trim.controls["elevator"] == pytest.approx(independent["elevator"], rel=2e-3)
    assert trim.thrust == pytest.approx(independent["thrust"], rel=2e-3)
    assert set(trim.tip_deflection) == {"wing", "fuselage", "tail", "fin"}


@pytest.mark.parametrize("mode", ["phugoid", "short_period", "roll", "spiral", "dutch_roll"])
def test_rigid_limit_flight_modes_within_1_percent(independent, stiffened, mode):
    """Acceptance: the linear flight modes of the stiffened aircraft (strip theory, quasi-steady,
    no added mass; wing sections x 1e4, the other members `rigid`) within 1 % of the classical
    rigid-aircraft model (Etkin & Reid's small-perturbation equations, derivatives of the
    independent strip model by central differences). Measured |lambda - lambda_ref| / |lambda_ref|:
    phugoid 0.02 %, short period 0.005 %, roll 6e-4 %, spiral 0.14 %, Dutch roll 3e-4 % (the
    stiffened wing still bends a little)."""
    got, expected = stiffened["modes"][mode], independent["modes"][mode]
    assert got is not None, mode
    assert abs(got - expected) / abs(expected) < 0.01


def test_half_model_with_a_tail_plane_equals_the_full_span_aircraft():
    """The half model of the aircraft without fin and dihedral (wing and tail-plane halves, root.symmetric_half)
    against the same aircraft modelled full span: trim (alpha, elevator, thrust per propeller) and
    the longitudinal modes (phugoid, short period) of the stiffened aircraft. Measured: trim 1e-14
    (tolerance 1e-9); phugoid 2e-7, short period 1e-10 relative (the linearisation's finite
    differences; tolerance 1e-6)."""
    results = []
    for raw in (conventional_aircraft(fin=False, dihedral=0.0), half_aircraft()):
        ff, trim = _trimmed(raw)
        _, phugoid, short = ff.flight_modes(ff.linearise(trim.state), max_frequency=50.0)
        results.append((trim, phugoid.eigenvalue, short.eigenvalue))
    (full, *full_modes), (half, *half_modes) = results
    for key in ("alpha", "thrust"):
        assert getattr(half, key) == pytest.approx(getattr(full, key), rel=1e-9)
    assert half.controls["elevator"] == pytest.approx(full.controls["elevator"], rel=1e-9)
    for a, b in zip(half_modes, full_modes):
        assert abs(a - b) < 1e-6 * abs(b)


def test_vlm_trim_and_flight_modes_of_all_surfaces_in_one_lattice():
    """The VLM variant (wing, tail plane and fin in one lattice: the wing's downwash reaches the
    tail) trims with the elevator and identifies its modes."""
    ff, trim = _trimmed(conventional_aircraft(downwash=0.0), kind="vlm", stiffness_factor=None)
    assert np.max(np.abs(trim.residual)) < 1e-4 * trim.weight
    assert 0.0 < trim.alpha < 0.1 and trim.controls["elevator"] < 0.0 < trim.thrust
    _, phugoid, short = ff.flight_modes(ff.linearise(trim.state), max_frequency=50.0)
    assert phugoid is not None and short is not None and ff.lateral_modes["roll"] is not None


def _rudder_doublet(nonlinear):
    """The flexible aircraft (strip theory) from trim, a 2 deg rudder doublet (`controls.rudder`
    by name, each half a quarter of the Dutch-roll period): (times, yaw rate of the body, the
    linear dutch_roll eigenvalue of the free-free system about the same trim)."""
    import exudyn as exu
    from mbs_wing.physics.inputs import InputSchedule
    from mbs_wing.physics.response import ResponseInputs, flight_response
    case = validate_case(conventional_aircraft())
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    body = ff.model.body_node
    yaw_rate = {"yaw_rate": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.AngularVelocity)[2])}
    duration = np.pi / 3.23          # half the period of the Dutch roll (3.23 rad/s, measured below)
    doublet = InputSchedule("doublet", np.radians(2.0), 0.0, duration)
    r = flight_response(ff, flight.trim, ResponseInputs(controls={"rudder": doublet}), t_end=8.0, step_size=0.01,
                        outputs=yaw_rate, nonlinear=nonlinear)
    ff.flight_modes(r.system, max_frequency=50.0)
    t, y = (r.t_nonlinear, r.nonlinear["yaw_rate"]) if nonlinear else (r.t_linear, r.linear["yaw_rate"])
    after = t >= duration + 0.5
    return t[after], y[after], ff.lateral_modes["dutch_roll"].eigenvalue


def _check_dutch_roll(t, y, lam):
    from mbs_wing.physics.response import fit_damped_sinusoid
    fit = fit_damped_sinusoid(t, y)
    assert fit.amplitude > 0.1 * np.abs(y).max()        # the doublet excites it
    assert fit.omega == pytest.approx(lam.imag, rel=0.02)
    assert fit.sigma == pytest.approx(lam.real, rel=0.02)


def test_rudder_doublet_excites_the_dutch_roll_at_its_linear_frequency():
    """A rudder doublet on the fin (linear free-free system about trim, trapezoidal rule): the yaw
    rate after it (from 0.5 s after the doublet) is a damped sinusoid whose fitted frequency and
    decay rate (response.fit_damped_sinusoid) are those of the eigenvalue labelled dutch_roll
    (-1.89 + 3.23i 1/s). Measured: frequency 0.5 %, decay rate 0.2 % (the slow spiral, -0.027 1/s,
    drifts under the fit); tolerance 2 %."""
    _check_dutch_roll(*_rudder_doublet(nonlinear=False))


@pytest.mark.slow
def test_nonlinear_rudder_doublet_excites_the_dutch_roll_at_its_linear_frequency():
    """The same doublet integrated nonlinearly (Exudyn, 8 s at 0.01 s: about 4 min under load).
    Measured: frequency 0.4 %, decay rate 0.2 %; tolerance 2 %."""
    _check_dutch_roll(*_rudder_doublet(nonlinear=True))


@pytest.fixture(scope="module")
def flexible_tail():
    """The stiffened aircraft with the tail plane and fin as flexible members (attached; their
    sections x 1e4 like the wing's) instead of `rigid`: its eigenvalues and labelled modes."""
    ff, trim = _trimmed(conventional_aircraft(rigid_tail=False))
    system = ff.linearise(trim.state)
    _, phugoid, short = ff.flight_modes(system, max_frequency=50.0)
    eigenvalues = ff._eigen(system, ff.rigid_body_modes(system))[0]   # as flight_modes solves: exact rigid-body split
    return eigenvalues, {"phugoid": phugoid, "short_period": short, **ff.lateral_modes}


@pytest.mark.parametrize("mode", ["phugoid", "short_period", "roll", "spiral", "dutch_roll"])
def test_rigid_limit_with_flexible_tail_plane_and_fin_stiffened(independent, flexible_tail, mode):
    """The five classical modes are eigenvalues of the aircraft with flexible (stiffened) tail
    plane and fin within 1 % (the joints' turning under the loads acts on their attached root
    nodes only). Measured: at most 0.2 % (the spiral). The nearest eigenvalue: see the label test."""
    eigenvalues, _ = flexible_tail
    expected = independent["modes"][mode]
    assert np.min(np.abs(eigenvalues - expected)) / abs(expected) < 0.01


def test_flexible_tail_labels_every_mode(independent, flexible_tail):
    """With a flexible tail plane and fin the five modes are labelled as the independent model's
    (within 1 %): the neutral lateral motions (side translation, heading) stay neutral in the exact
    rigid-body / elastic split of the flight eigen-solve (in nodal coordinates they left a
    spurious oscillation at |lambda| = 1.02e-3 1/s, labelled dutch_roll)."""
    _, modes = flexible_tail
    for name in ("phugoid", "short_period", "roll", "spiral", "dutch_roll"):
        expected = independent["modes"][name]
        assert abs(modes[name].eigenvalue - expected) / abs(expected) < 0.01, name


def test_drag_point_on_the_tail_plane_adds_its_drag_to_the_trim_thrust(stiffened):
    """A drag point (0.1 m^2, cd 1) at the tail plane's middle node: the rigid-limit trim thrust
    grows by about 1/2 rho V^2 S cd = 24.5 N (the closed form; the re-trimmed elevator and alpha
    change the strips' drag a little). Measured 0.02 %; tolerance 0.2 %."""
    raw = conventional_aircraft()
    raw["flight"]["drag_points"] = [{"member": "tail", "s": 1.5, "area": 0.1, "cd": 1.0}]
    _, trim = _trimmed(raw)
    assert trim.thrust - stiffened["trim"].thrust == pytest.approx(0.5 * 1.225 * SPEED ** 2 * 0.1, rel=2e-3)


@pytest.mark.slow
def test_flight_modes_and_flight_response_analyses_of_the_aircraft(tmp_path):
    """Through the pipeline: flight_modes (strip) labels the phugoid and the lateral modes (the
    flexible wing's short period couples with its bending: overdamped) and reports every member's
    tip deflection; flight_response with a rudder doublet by name (0.3 s) has the lateral body
    outputs of a full-span model and nodal histories of every member."""
    from mbs_wing.pipeline import run_case
    raw = conventional_aircraft()
    raw["analyses"]["doublet"] = {"type": "flight_response", "condition": "cruise", "t_end": 0.3, "step_size": 0.01,
                                  "controls": {"rudder": {"shape": "doublet", "amplitude_deg": 2.0, "duration": 0.2}}}
    results, _ = run_case(validate_case(raw), out_dir=tmp_path, figures=False)
    modes = results["modes"]["strip"]["modes"]["cruise"]
    assert all(modes[k] is not None for k in ("phugoid", "roll", "spiral", "dutch_roll"))
    point = results["modes"]["strip"]["flight_conditions"][0]
    assert set(point["trim"]["tip_deflections"]) == {"wing", "fuselage", "tail", "fin"}
    assert point["trim"]["tip_deflection"] == point["trim"]["tip_deflections"]["wing"]
    response = results["doublet"]["strip"]
    assert {"body_velocity_y", "body_roll_rate", "body_yaw_rate"} <= set(response["nonlinear"])
    assert np.abs(response["nonlinear"]["body_yaw_rate"]).max() > 0
    assert response["trim"]["controls_deg"]["rudder"] == 0.0
    npz = np.load(tmp_path / "conventional_aircraft_doublet.npz")
    assert set(npz["strip_node_member"]) == {"wing", "fuselage", "tail", "fin"}
    assert npz["strip_node_displacement_G"].shape[1] == 11 + 6 + 7 + 4


def test_trim_speed_sweep_of_the_aircraft(tmp_path):
    """trim_speed_sweep runs on the aircraft: the elevator (its trim variable) is the pitch control
    of its table; level flight needs less incidence as speed grows."""
    from mbs_wing.pipeline import run_case
    raw = conventional_aircraft()
    raw["analyses"] = {"sweep": {"type": "trim_speed_sweep", "speed_range": [20.0, 24.0, 2.0], "condition": "cruise",
                                 "n_modes": 4}}
    results, _ = run_case(validate_case(raw), out_dir=tmp_path, figures=False)
    entry = results["sweep"]["strip"]
    assert entry["trim_elevon_deg"] == entry["trim_controls_deg"]["elevator"] and not entry["failed"]
    assert np.all(np.diff(entry["trim_alpha_deg"]) < 0)


def test_trim_again_after_enable_unsteady():
    """A FreeFlight trimmed, with its time-domain aerodynamic states enabled (Theodorsen-fitted
    lags, 76 ODE1 states) and trimmed again (a flight response re-trims from the solution): the
    same trim (Exudyn's static solver diverged on the ODE1 equations before), and the states at
    their steady values afterwards (their rates zero). Measured: alpha 1e-13 relative, rates
    1e-18 of |x| |A|; tolerances 1e-9 and 1e-12."""
    raw = conventional_aircraft()
    for strip in [raw["aero"]["strip"]] + [t["strip"] for t in raw["aero"]["surfaces"].values()]:
        strip.update(unsteady="fit", n_lags=4)
    case = validate_case(raw)
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    first = ff.trim(flight.trim)
    ff.coupling.enable_unsteady()
    assert ff.coupling.ss.n_states == 76
    again = ff.trim(flight.trim)
    assert again.alpha == pytest.approx(first.alpha, rel=1e-9)
    assert again.controls["elevator"] == pytest.approx(first.controls["elevator"], rel=1e-9)
    x = ff.coupling.aero_states()
    assert np.abs(x).max() > 0
    assert np.abs(ff.coupling.aero_state_rates()).max() < 1e-12 * np.abs(x).max() * np.abs(ff.coupling.ss.A).max()


def test_vlm_rigid_limit_trim_equals_the_aero_steady_lattice():
    """The VLM variant in the rigid limit (no profile drag, the thrust line through the centre of
    mass) against the aero package's steady lattice of the same surfaces built here from the case's
    numbers (independent_strip_aircraft.member_axis stations, 4 chordwise panels, the elevator a
    lattice control surface aft of 75 % chord) trimmed by independent_rigid_aircraft.
    trim_level_flight (lift = weight, zero pitching moment about the centre of mass). Measured:
    alpha 2.5e-4, elevator 3.8e-4 relative (the thrust's component normal to the flight path, left out
    by the independent trim, and the stiffened wing's bending); tolerance 2e-3."""
    from aero.lattice import ControlSurface, build_lattice_from_sections
    from independent_rigid_aircraft import trim_level_flight
    from independent_strip_aircraft import member_axis
    raw = conventional_aircraft(downwash=0.0)
    for strip in [raw["aero"]["strip"]] + [t["strip"] for t in raw["aero"]["surfaces"].values()]:
        strip["cd0"] = 0.0
    ac = StripAircraft(raw)
    # the fuselage's y_S is +z_G: the propeller's offset puts the thrust line at the centre of mass
    raw["flight"]["propulsors"][0]["offset_S"] = [0.0, float(ac.r_cm[2]), 0.0]
    ff, trim = _trimmed(raw, kind="vlm")
    surfaces = [(raw["aero"]["member"], raw["aero"]["chord"])] + [(t["member"], t["chord"])
                                                                   for t in raw["aero"]["surfaces"].values()]
    stations = [member_axis(raw["members"][m]) for m, _ in surfaces]
    lattice = build_lattice_from_sections(
        [n for n, _ in stations], [-C[:, :, 1] for _, C in stations], [C[:, :, 2] for _, C in stations],
        [np.full(len(n), c) for (n, _), (_, c) in zip(stations, surfaces)], [np.full(len(n), 0.25) for n, _ in stations],
        4, tip_inset=0.25, name=[m for m, _ in surfaces],
        control_surfaces=[ControlSurface("elevator", 0.75, (0, 6), surface=1)])
    alpha, elevator, _ = trim_level_flight(lattice, ac.r_cm, ac.mass, SPEED, 1.225, "elevator", g=GRAVITY)
    assert trim.alpha == pytest.approx(alpha, rel=2e-3)
    assert trim.controls["elevator"] == pytest.approx(elevator, rel=2e-3)


def _error(raw):
    with pytest.raises(InputError) as info:
        validate_case(raw)
    assert "\n" not in str(info.value)
    return info.value


def test_a_trim_variable_naming_no_control_surface_is_refused():
    raw = conventional_aircraft()
    raw["flight"]["trim"]["variables"] = ["alpha", "thrust", "aileron"]
    error = _error(raw)
    assert error.field == "flight.trim.variables" and "'aileron' names no control surface" in str(error)


def test_a_control_surface_on_a_member_without_aerodynamics_is_refused():
    raw = conventional_aircraft()
    raw["controls"]["rudder"]["member"] = "fuselage"
    error = _error(raw)
    assert error.field == "controls.rudder.member" and "not a lifting member" in str(error)


def test_a_drag_point_on_a_member_without_aerodynamics_is_refused():
    raw = conventional_aircraft()
    raw["flight"]["drag_points"] = [{"member": "fuselage", "s": 0.0, "area": 0.1, "cd": 1.0}]
    error = _error(raw)
    assert error.field == "flight.drag_points[0].member" and "lifting member" in str(error)


def test_a_fin_on_the_symmetry_plane_of_a_half_model_is_refused():
    raw, full = half_aircraft(), conventional_aircraft()
    raw["members"]["fin"] = full["members"]["fin"]
    raw["sections"].update({k: v for k, v in full["sections"].items() if k not in raw["sections"]})
    raw["aero"]["surfaces"]["fin"] = full["aero"]["surfaces"]["fin"]
    error = _error(raw)
    assert error.field.startswith("aero.surfaces.fin") and "symmetry plane" in str(error)
