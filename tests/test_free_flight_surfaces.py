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
    # EA and GA far above the bending stiffness, so that the rigid limit's factor is not capped
    return {"GJ": GJ, "EI_flat": EI_flat, "EI_chord": EI_chord, "EA": 1e10, "GA_chord": 1e10, "GA_flat": 1e10,
            "mass_per_length": mass_per_length, "inertia_x": inertia_x, "inertia_flat": 0.3 * inertia_x,
            "inertia_chord": 0.7 * inertia_x}


def _strip(**extra):
    return {"unsteady": "quasi_steady", "added_mass": False, "cd0": 0.01, **extra}


def conventional_aircraft(downwash=0.3, fin=True):
    """Raw case tables of the aircraft (numbers of a small UAV, chosen here): wing 10 m span, 1 m
    chord, 5 deg dihedral, 20 kg, its mid-span node the free body (20 kg, centre of mass 0.6 m ahead
    of the wing's quarter chord); a rigid fuselage (10 kg) from 1 m ahead to 4 m aft, attached to
    the body; a rigid tail plane (3 m x 0.5 m, 4 m aft) attached to the body at its left tip, with
    d(epsilon)/d(alpha) = `downwash` and an elevator over its span; a rigid fin (1 m x 0.6 m) on
    the fuselage's tail node with a rudder. Every reference axis at the quarter chord; a propeller
    at the nose. Level flight at 20 m/s, sea level."""
    c, s = np.cos(DIHEDRAL), np.sin(DIHEDRAL)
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
                      "attach": {"to": "body"}, "rigid": True},
             "fin": {"start_G": [4.0, 0.0, 0.0], "chord_direction_G": [1.0, 0.0, 0.0],
                     "segments": [{"type": "straight", "length": 1.0, "direction_G": [0.0, 0.0, 1.0],
                                   "elements": 3, "section": "tail"}],
                     "attach": {"to": "fuselage", "s": 5.0}, "rigid": True}},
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
                      "rudder": {"member": "fin", "s_range": [0.0, 1.0], "kind": "rudder"}},
         "flight": {"conditions": [{"name": "cruise", "speed": SPEED, "density": 1.225}],
                    "gravity": GRAVITY,
                    "propulsors": [{"member": "fuselage", "s": 0.0, "direction_S": [-1.0, 0.0, 0.0]}],
                    "trim": {"variables": ["alpha", "thrust", "elevator"], "thrust": 20.0, "alpha_deg": 2.0}},
         "analyses": {"modes": {"type": "flight_modes", "models": ["strip"], "max_frequency": 50.0}}}
    if not fin:
        del d["members"]["fin"], d["aero"]["surfaces"]["fin"], d["controls"]["rudder"]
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
    rigid = RigidAircraft(mass=ac.mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=SPEED, theta0=alpha, g=GRAVITY)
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


def test_vlm_trim_and_flight_modes_of_all_surfaces_in_one_lattice():
    """The VLM variant (wing, tail plane and fin in one lattice: the wing's downwash reaches the
    tail) trims with the elevator and identifies its modes."""
    ff, trim = _trimmed(conventional_aircraft(downwash=0.0), kind="vlm", stiffness_factor=None)
    assert np.max(np.abs(trim.residual)) < 1e-4 * trim.weight
    assert 0.0 < trim.alpha < 0.1 and trim.controls["elevator"] < 0.0 < trim.thrust
    _, phugoid, short = ff.flight_modes(ff.linearise(trim.state), max_frequency=50.0)
    assert phugoid is not None and short is not None and ff.lateral_modes["roll"] is not None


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


def test_a_fin_on_the_symmetry_plane_of_a_half_model_is_refused():
    raw = conventional_aircraft()
    raw["aero"]["mirror_plane"] = "xz"
    del raw["controls"]["rudder"]
    error = _error(raw)
    assert error.field == "aero.surfaces.fin.member" and "symmetry plane" in str(error)
