"""Control surfaces as a list ([controls.<name>]): per-strip deflection maps against an independent
computation, trim by control name equal to the single [flight] flap, an antisymmetric aileron on a
full-span clamped wing (antisymmetric lift, roll moment of independent strip theory), and the bad
inputs refused before anything is computed."""
import copy
import tomllib
from pathlib import Path

import numpy as np
import pytest

from mbs_wing.errors import InputError
from mbs_wing.pipeline import validate_case

ROOT = Path(__file__).resolve().parents[1]


def raw(path):
    with open(path, "rb") as fh:
        return tomllib.load(fh)


SMALL = raw(ROOT / "tests" / "data" / "small_flying_wing.toml")

HALF_SPAN, N_HALF, CHORD, REF, SLOPE, TAU = 8.0, 8, 1.0, 0.4, 2 * np.pi, 0.5


def full_span_wing(controls=None, root_type="clamped"):
    """A straight full-span wing, one member from tip (y_G = -8 m) to tip (+8 m), 16 equal elements,
    clamped at mid-span ([root] s = half span), strip theory with flap_effectiveness TAU."""
    d = {"case": {"name": "full_span_wing"},
         "sections": {"w": {"GJ": 1e5, "EI_flat": 1e5, "EI_chord": 1e7, "mass_per_length": 1.0, "inertia_x": 0.02,
                            "inertia_flat": 0.005, "inertia_chord": 0.015}},
         "members": {"wing": {"start_G": [0.0, -HALF_SPAN, 0.0], "chord_direction_G": [1.0, 0.0, 0.0],
                              "segments": [{"type": "straight", "length": 2 * HALF_SPAN, "direction_G": [0.0, 1.0, 0.0],
                                            "elements": 2 * N_HALF, "section": "w"}]}},
         "root": {"type": root_type, "member": "wing", "s": HALF_SPAN},
         "aero": {"member": "wing", "chord": CHORD, "reference_axis_chord": REF, "density": 1.2,
                  "strip": {"unsteady": "quasi_steady", "lift_slope": SLOPE, "flap_effectiveness": TAU}},
         "analyses": {"modes": {"type": "modes", "n_modes": 4}},
         "controls": controls if controls is not None else {
             "aileron": {"member": "wing", "s_range": [13.0, 16.0], "kind": "aileron", "antisymmetric": True},
             "flap": {"member": "wing", "s_range": [9.0, 12.0], "gearing": 0.5}}}
    return d


def test_strip_deflection_maps_from_the_list_equal_an_independent_computation():
    """Each strip's surface deflection = sum of gearing x deflection of the controls covering it,
    the aileron +delta on the right (y > 0) and -delta at the mirror-image strips on the left: strip
    centres listed here by hand (1 m elements from y = -8 m), no code of the package."""
    from mbs_wing.physics.controls import strip_deflection
    from mbs_wing.physics.model import build_model
    case = validate_case(full_span_wing())
    model = build_model(case.model_spec())
    values = {"aileron": 0.1, "flap": -0.04}
    got = strip_deflection(case.control_gains(model), values)
    s_mid = np.arange(16) + 0.5                    # strip centres along the member
    y_mid = s_mid - HALF_SPAN
    expected = np.zeros(16)
    for i, (s, y) in enumerate(zip(s_mid, y_mid)):
        if 13.0 <= s <= 16.0:                       # right aileron
            expected[i] += 0.1
        if 13.0 <= 2 * HALF_SPAN - s <= 16.0:       # its mirror image: left aileron, opposite
            expected[i] -= 0.1
        if 9.0 <= s <= 12.0:                        # flap, gearing 0.5, right side only
            expected[i] += 0.5 * -0.04
    np.testing.assert_array_equal(got, expected)


def test_antisymmetric_aileron_on_a_full_span_clamped_wing_rolls_left_by_strip_theory():
    """Aileron +2 deg at zero incidence on the undeformed full-span wing: the nonlinear steady strip
    loads are antisymmetric (lift of strip i = - lift of its mirror strip) and the rolling moment
    about the clamp is the independent strip-theory sum  M_x = sum_i y_i q c w a tau delta_i
    (a positive moment about +x_G = a roll to the left about the forward body axis). Measured
    agreement: round-off (~1e-15 relative); tolerance 1e-10."""
    from mbs_wing.physics.aero_coupling import AeroCoupling, FlowCondition
    from mbs_wing.physics.aero_models import make_operator, nonlinear_strip_model
    from mbs_wing.physics.controls import strip_deflection
    from mbs_wing.physics.model import build_model
    case = validate_case(full_span_wing())
    aero = case.aero_spec()
    model = build_model(case.model_spec())
    chord, ref = aero.distribution(model.members["wing"].axis.s)
    provider = make_operator(model, "wing", "strip", chord, ref, **aero.strip.operator_options())
    V, rho, delta = 20.0, 1.2, np.radians(2.0)
    cp = AeroCoupling(model, "wing", FlowCondition(V, rho, direction_G=(1.0, 0.0, 0.0)), provider,
                      steady_model=nonlinear_strip_model(provider), chord=CHORD)
    cp.flap_deflection = strip_deflection(case.control_gains(model), {"aileron": delta})
    F, M = cp.loads_G()
    lift = F[:, 2]
    np.testing.assert_allclose(lift, -lift[::-1], rtol=0, atol=1e-12 * np.abs(lift).max())
    assert np.abs(lift).max() > 0
    # independent strip theory: 1 m strips at y = -7.5 ... 7.5 m, the aileron on |y| in [5, 8] m
    y = np.arange(16) + 0.5 - HALF_SPAN
    d = np.where(y >= 5.0, delta, 0.0) - np.where(y <= -5.0, delta, 0.0)
    q = 0.5 * rho * V ** 2
    roll_expected = np.sum(y * q * CHORD * 1.0 * SLOPE * TAU * d)
    r = 0.5 * (model.node_positions("wing")[:-1] + model.node_positions("wing")[1:])
    roll = np.sum(np.cross(r - np.array([0.0, 0.0, 0.0]), F)[:, 0] + M[:, 0])
    assert roll_expected > 0          # right aileron down: right lift up, a roll to the left
    assert roll == pytest.approx(roll_expected, rel=1e-10)


def _with_controls(base, controls, variables=None, drop_flap=True):
    d = copy.deepcopy(base)
    if drop_flap:
        d["flight"].pop("flap_range", None)
    d["controls"] = controls
    if variables is not None:
        d["flight"]["trim"]["variables"] = variables
    return d


def test_trim_with_a_named_control_equals_the_single_flap():
    """The small flying wing's whole-span flap given as [controls.elevon] (trim variable 'elevon')
    trims to the same alpha, thrust and deflection as the single [flight] flap: the same strips,
    the same loads (measured: identical to the last digit; tolerance 1e-12)."""
    case = validate_case(SMALL)
    flight = case.flight_spec()
    legacy = case.free_flight(flight.conditions[0]).trim(flight.trim)
    named = validate_case(_with_controls(SMALL, {"elevon": {"member": "wing", "s_range": [0.0, 10.0],
                                                            "kind": "elevon"}}, ["alpha", "thrust", "elevon"]))
    nflight = named.flight_spec()
    trim = named.free_flight(nflight.conditions[0]).trim(nflight.trim)
    assert set(trim.controls) == {"elevon"} and set(legacy.controls) == {"flap"}
    assert trim.alpha == pytest.approx(legacy.alpha, rel=1e-12)
    assert trim.thrust == pytest.approx(legacy.thrust, rel=1e-12)
    assert trim.controls["elevon"] == pytest.approx(legacy.flap, rel=1e-12)


@pytest.mark.parametrize("bundled", ["bwb", "flying_wing"])
def test_bundled_trim_unchanged_when_the_flap_becomes_a_named_control(bundled):
    """BWB (elevon on the inner 3/4 of the wing: flap_range) and Helios flying wing (whole-span
    flap): the [flight] flap rewritten as [controls.elevon] with its range, hinge and trim values
    gives the strip trim of the first condition to round-off (tolerance 1e-10 relative)."""
    base = raw(ROOT / "cases" / f"{bundled}.toml")
    case = validate_case(base)
    flight = case.flight_spec()
    legacy = case.free_flight(flight.conditions[0]).trim(flight.trim)
    f, t = base["flight"], base["flight"]["trim"]
    length = case.member_length(base["aero"]["member"])
    control = {"member": base["aero"]["member"], "s_range": f.get("flap_range", [0.0, length]), "kind": "elevon",
               "hinge_chord": f.get("flap_hinge_chord", 0.75)}
    if "flap_deg" in t:
        control["deflection_deg"] = t["flap_deg"]
    if "flap_bounds_deg" in t:
        control["bounds_deg"] = t["flap_bounds_deg"]
    d = _with_controls(base, {"elevon": control}, [("elevon" if v == "flap" else v) for v in t["variables"]])
    d["flight"]["trim"].pop("flap_deg", None)
    d["flight"]["trim"].pop("flap_bounds_deg", None)
    d["flight"].pop("flap_hinge_chord", None)
    for analysis in d["analyses"].values():
        if "control" in analysis:
            analysis["controls"] = {"elevon": analysis.pop("control")}
    named = validate_case(d)
    nflight = named.flight_spec()
    trim = named.free_flight(nflight.conditions[0]).trim(nflight.trim)
    assert trim.alpha == pytest.approx(legacy.alpha, rel=1e-10)
    assert trim.thrust == pytest.approx(legacy.thrust, rel=1e-10)
    assert trim.controls["elevon"] == pytest.approx(legacy.flap, rel=1e-10)


# ---------------------------------------------------------------------------------- bad input
def _error(d):
    with pytest.raises(InputError) as info:
        validate_case(d)
    return info.value


@pytest.mark.parametrize("controls, field, words", [
    ({"aileron": {"member": "wing", "s_range": [13.0, 17.0], "antisymmetric": True}}, "controls.aileron.s_range",
     "beyond the end"),
    ({"aileron": {"member": "wing", "s_range": [13.1, 13.2]}}, "controls.aileron.s_range", "no strip centre"),
    ({"a": {"member": "wing", "s_range": [10.0, 14.0]}, "b": {"member": "wing", "s_range": [13.0, 16.0]}},
     "controls.b.s_range", "overlaps control 'a'"),
    ({"a": {"member": "wing", "s_range": [14.0, 16.0], "antisymmetric": True},
      "b": {"member": "wing", "s_range": [0.0, 1.0]}}, "controls.b.s_range", "overlaps control 'a'"),
    ({"a": {"member": "nowhere", "s_range": [1.0, 2.0]}}, "controls.a.member", "unknown member"),
    ({"a": {"member": "wing", "s_range": [1.0, 2.0], "gearing": 0.0}}, "controls.a.gearing", "non-zero"),
    ({"a": {"member": "wing", "s_range": [1.0, 2.0], "kind": "spoon"}}, "controls.a.kind", "spoon"),
])
def test_bad_control_surfaces_are_refused_naming_the_field(controls, field, words):
    error = _error(full_span_wing(controls))
    assert error.field == field and words in str(error), str(error)
    assert "\n" not in str(error)


def test_antisymmetric_control_on_a_half_model_is_refused():
    aileron = {"aileron": {"member": "wing", "s_range": [8.0, 10.0], "antisymmetric": True}}
    error = _error(_with_controls(SMALL, aileron, ["alpha", "thrust"]))        # root.symmetric_half
    assert error.field == "controls.aileron.antisymmetric" and "root.symmetric_half" in str(error)
    d = _with_controls(SMALL, aileron, ["alpha", "thrust"])
    d["root"]["symmetric_half"] = False
    d["aero"]["mirror_plane"] = "xz"
    error = _error(d)
    assert error.field == "controls.aileron.antisymmetric" and "mirror_plane" in str(error)


def test_antisymmetric_control_of_a_half_case_flies_in_its_full_span_analyses_only():
    """A half case may hold an aileron for its full_span = true analyses (flown on the mirrored
    full-span aircraft, whose strips have mirror images); an analysis flying the half model itself
    refuses it, naming the control's field, when the case is read."""
    aileron = {"aileron": {"member": "wing", "s_range": [8.0, 10.0], "antisymmetric": True}}
    d = _with_controls(SMALL, aileron, ["alpha", "thrust"])
    d["aero"]["mirror_plane"] = "xz"
    d["analyses"]["flight"]["full_span"] = True
    case = validate_case(d)
    full = case.for_analysis(case.analyses["flight"])
    from mbs_wing.physics.model import build_model
    model = build_model(full.model_spec())
    # over the coupling's strips (the right member's, then the mirrored left member's)
    gains = full.coupling_gains(full.control_gains(model), full.control_surfaces(), model,
                                full.lifting_members())["aileron"]
    assert gains.max() == 1.0 and gains.min() == -1.0 and gains.sum() == 0.0     # right up, left down
    d["analyses"]["half"] = dict(d["analyses"]["flight"], full_span=False)
    error = _error(d)
    assert error.field == "controls.aileron.antisymmetric" and "root.symmetric_half" in str(error)
    # nothing flies the controls of a half case without free-flight analyses
    d["analyses"] = {"modes": {"type": "modes", "n_modes": 4}}
    assert validate_case(d).control_surfaces()[0].antisymmetric


def test_antisymmetric_control_needs_mirror_image_strips():
    """On a half-span member (nothing across the symmetry plane) an antisymmetric control has no
    left surface."""
    d = copy.deepcopy(full_span_wing({"aileron": {"member": "wing", "s_range": [13.0, 16.0], "antisymmetric": True}}))
    d["root"]["s"] = 0.0           # the symmetry plane through the member's start: no strips beyond it
    error = _error(d)
    assert error.field == "controls.aileron.antisymmetric" and "mirror-image" in str(error)


@pytest.mark.parametrize("variables, field, words", [
    (["alpha", "thrust", "flap"], "flight.trim.variables", "'flap' names no control surface"),
    (["alpha", "rudder"], "flight.trim.variables", "'rudder' names no control surface"),
])
def test_trim_variable_naming_no_control_is_refused(variables, field, words):
    d = _with_controls(SMALL, {"elevator": {"member": "wing", "s_range": [0.0, 10.0], "kind": "elevator"}}, variables)
    error = _error(d)
    assert error.field == field and words in str(error)


def test_the_single_flap_fields_and_a_control_list_are_not_mixed():
    d = _with_controls(SMALL, {"elevator": {"member": "wing", "s_range": [0.0, 10.0]}}, ["alpha", "thrust", "elevator"],
                       drop_flap=False)
    d["flight"]["flap_range"] = [0.0, 5.0]
    assert _error(d).field == "flight.flap_range"
    d["flight"].pop("flap_range")
    d["flight"]["trim"]["flap_deg"] = 3.0
    assert _error(d).field == "flight.trim.flap_deg"


def test_control_history_naming_no_control_is_refused():
    d = copy.deepcopy(SMALL)
    d["analyses"] = {"step": {"type": "flight_response", "condition": "empty",
                              "controls": {"aileron": {"shape": "step", "amplitude_deg": 1.0}}}}
    error = _error(d)
    assert error.field == "analyses.step.controls.aileron" and "names no control surface" in str(error)


# ---------------------------------------------------------------------------------- aileron step
def _free_full_span_wing():
    """The full-span wing as a free-flying stiff aircraft at 40 m/s: body node at mid-span (the
    reference axis at the aerodynamic centre), a symmetric elevator on the middle 4 m trimming
    cm0, the aileron on |y| in [5, 8] m."""
    d = full_span_wing({"aileron": {"member": "wing", "s_range": [13.0, 16.0], "kind": "aileron", "antisymmetric": True},
                        "elevator": {"member": "wing", "s_range": [6.0, 10.0], "kind": "elevator", "cm_per_rad": -1.0}})
    d["sections"]["w"].update(GJ=1e8, EI_flat=1e8, EI_chord=1e10, mass_per_length=10.0, inertia_x=0.2,
                              inertia_flat=0.05, inertia_chord=0.15)
    d["root"] = {"type": "free_body", "member": "wing", "s": HALF_SPAN, "mass": 20.0, "cg_G": [0.0, 0.0, 0.0],
                 "inertia_G": [[5.0, 0, 0], [0, 5.0, 0], [0, 0, 5.0]]}
    d["aero"].update(reference_axis_chord=0.25)
    d["aero"]["strip"]["cm0"] = 0.01
    d["flight"] = {"conditions": [{"name": "cruise", "speed": 40.0, "density": 1.2}],
                   "propulsors": [{"member": "wing", "s": HALF_SPAN}],
                   "trim": {"variables": ["alpha", "thrust", "elevator"], "thrust": 10.0}}
    return validate_case(d)


def test_aileron_step_roll_rate_matches_the_strip_theory_roll_damping():
    """Aileron step +1 deg of the free full-span wing (linear free-free system about trim): the roll
    rate about +x_G settles (roll subsidence, tau = I_xx / -L_p = 0.07 s) at the closed form of the
    same strip model, p = -L_delta delta / L_p = V tau delta sum(y_i s_i) / sum(y_i^2) with s_i = +-1
    on the right / left aileron strips (quasi-steady strips: the roll rate p changes the incidence
    of strip i by p y_i / V). Positive: right aileron down rolls left (about the forward axis).
    Measured at 0.6 s: 0.02 % (the adverse-yaw coupling of the lift, ~ CL^2); tolerance 0.5 %
    (the acceptance: 2 %)."""
    import exudyn as exu
    from dataclasses import replace
    from mbs_wing.physics.inputs import InputSchedule
    from mbs_wing.physics.response import ResponseInputs, flight_response
    case = _free_full_span_wing()
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    trim = ff.trim(flight.trim)
    assert set(trim.controls) == {"aileron", "elevator"} and trim.controls["aileron"] == 0.0
    body = ff.model.body_node
    roll_rate = {"roll_rate": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.AngularVelocity)[0])}
    delta, V = np.radians(1.0), 40.0
    settings = replace(flight.trim, initial={**flight.trim.initial, **trim.values()})
    r = flight_response(ff, settings, ResponseInputs(controls={"aileron": InputSchedule("step", delta, 0.0, 1.0)}),
                        t_end=0.6, step_size=0.004, outputs=roll_rate, nonlinear=False)
    y = np.arange(16) + 0.5 - HALF_SPAN
    sides = np.where(y >= 5.0, 1.0, 0.0) - np.where(y <= -5.0, 1.0, 0.0)
    p_closed = V * TAU * delta * np.sum(sides * y) / np.sum(y ** 2)
    assert p_closed > 0
    assert r.linear["roll_rate"][-1] == pytest.approx(p_closed, rel=5e-3)
    assert set(r.B_u) == {"aileron"}


def test_nonlinear_aileron_step_roll_rate_matches_the_strip_theory_roll_damping():
    """The same aileron step (+1 deg) of the free full-span wing integrated nonlinearly (Exudyn,
    supports released) beside the linear run: the steady roll rate (mean over t >= 0.45 s, 6.4
    roll time constants) of both equals the strip-theory closed form p = -L_delta delta / L_p of
    the previous test. The wing is stiff (GJ, EI 1e8 N m^2: tip twist under the aileron moment
    ~1e-6 rad), so the closed form is that of the rigid wing. Measured: nonlinear -0.20 %, linear
    -0.19 % (the adverse-yaw coupling); tolerance 1 % (the acceptance: 2 %). The first step used to
    stall: Newton's absolute tolerance (1e-6 of the aerodynamic scale, 2.4e-3 N) lay below the
    beam residual's round-off floor (EA 1e13 N, nodes 8 m from the origin: 1.8e-2 N)."""
    import exudyn as exu
    from dataclasses import replace
    from mbs_wing.physics.inputs import InputSchedule
    from mbs_wing.physics.response import ResponseInputs, flight_response
    case = _free_full_span_wing()
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    trim = ff.trim(flight.trim)
    body = ff.model.body_node
    roll_rate = {"roll_rate": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.AngularVelocity)[0])}
    delta, V = np.radians(1.0), 40.0
    settings = replace(flight.trim, initial={**flight.trim.initial, **trim.values()})
    r = flight_response(ff, settings, ResponseInputs(controls={"aileron": InputSchedule("step", delta, 0.0, 1.0)}),
                        t_end=0.6, step_size=0.004, outputs=roll_rate)
    y = np.arange(16) + 0.5 - HALF_SPAN
    sides = np.where(y >= 5.0, 1.0, 0.0) - np.where(y <= -5.0, 1.0, 0.0)
    p_closed = V * TAU * delta * np.sum(sides * y) / np.sum(y ** 2)
    assert r.t_nonlinear[-1] == pytest.approx(0.6)
    for t, p in ((r.t_nonlinear, r.nonlinear["roll_rate"]), (r.t_linear, r.linear["roll_rate"])):
        assert np.mean(p[t >= 0.45]) == pytest.approx(p_closed, rel=1e-2)


DIHEDRAL = np.radians(10.0)


def _roll_only_dihedral_wing():
    """The stiff full-span wing bent into a V (10 deg dihedral both sides, apex at the origin,
    the body node there) whose only free rigid-body motion is roll: body mass and pitch / yaw
    inertia 1e5 (kg, kg m^2), gravity 1e-3 m/s^2 (the trim a small lift), roll inertia the
    wing's own plus 5 kg m^2."""
    d = full_span_wing({"elevator": {"member": "wing", "s_range": [6.0, 10.0], "kind": "elevator", "cm_per_rad": -1.0}})
    d["sections"]["w"].update(GJ=1e8, EI_flat=1e8, EI_chord=1e10, mass_per_length=10.0, inertia_x=0.2,
                              inertia_flat=0.05, inertia_chord=0.15)
    c, s = np.cos(DIHEDRAL), np.sin(DIHEDRAL)
    d["members"]["wing"]["start_G"] = [0.0, -HALF_SPAN * c, HALF_SPAN * s]
    d["members"]["wing"]["segments"] = [
        {"type": "straight", "length": HALF_SPAN, "direction_G": [0.0, c, -s], "elements": N_HALF, "section": "w"},
        {"type": "straight", "length": HALF_SPAN, "direction_G": [0.0, c, s], "elements": N_HALF, "section": "w"}]
    big = 1e5
    d["root"] = {"type": "free_body", "member": "wing", "s": HALF_SPAN, "mass": big, "cg_G": [0.0, 0.0, 0.0],
                 "inertia_G": [[5.0, 0, 0], [0, big, 0], [0, 0, big]]}
    d["aero"].update(reference_axis_chord=0.25)
    d["aero"]["strip"]["cm0"] = 0.01
    d["flight"] = {"gravity": 1e-3, "conditions": [{"name": "cruise", "speed": 40.0, "density": 1.2}],
                   "propulsors": [{"member": "wing", "s": HALF_SPAN}],
                   "trim": {"variables": ["alpha", "thrust", "elevator"], "thrust": 1.0}}
    return validate_case(d)


def test_lateral_gust_rolls_a_dihedral_wing_at_the_strip_theory_roll_rate():
    """A lateral 1-cos gust (+y_G, U 0.5 m/s, H 100 m: 5 s long against a roll time constant of
    0.07 s) on the roll-only V wing: the side velocity v gives strip i the incidence -/+ v sin(G)
    / V on the right / left panel (its normal (0, -/+ sin G, cos G)), the roll rate p the
    incidence p d_i / V (d_i its distance from the apex along the panel), so the quasi-steady roll
    rate is p = -v sin(G) sum(d_i) / sum(d_i^2) (about +x_G), its peak at v = U. The closed form
    neglects the roll lag (at most (omega tau)^2 / 4 = 0.2 % at the peak). Measured: nonlinear
    +0.016 %, linear +0.010 %; tolerance 0.5 %."""
    import exudyn as exu
    from dataclasses import replace
    from aero.gust import OneMinusCosineGust
    from mbs_wing.physics.response import ResponseInputs, flight_response
    case = _roll_only_dihedral_wing()
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    trim = ff.trim(flight.trim)
    body = ff.model.body_node
    roll_rate = {"roll_rate": lambda model: float(model.mbs.GetNodeOutput(body, exu.OutputVariableType.AngularVelocity)[0])}
    U, H = 0.5, 100.0
    gust = OneMinusCosineGust(U, H, x_start=-0.25, direction=np.array([0.0, 1.0, 0.0]))
    settings = replace(flight.trim, initial={**flight.trim.initial, **trim.values()})
    r = flight_response(ff, settings, ResponseInputs(gust=gust), t_end=3.0, step_size=0.01, outputs=roll_rate)
    distance = np.concatenate([np.arange(N_HALF)[::-1] + 0.5, np.arange(N_HALF) + 0.5])
    p_peak = -U * np.sin(DIHEDRAL) * distance.sum() / (distance ** 2).sum()
    assert p_peak < 0
    assert r.t_nonlinear[-1] == pytest.approx(3.0)
    for p in (r.nonlinear["roll_rate"], r.linear["roll_rate"]):
        assert p[np.argmax(np.abs(p))] == pytest.approx(p_peak, rel=5e-3)


def test_lateral_gust_on_a_half_model_is_refused():
    d = raw(ROOT / "cases" / "flying_wing.toml")
    gust = {"direction": "lateral", "gradient_length": 10.0, "amplitude": 1.0}
    d["analyses"]["side"] = {"type": "flight_response", "condition": d["flight"]["conditions"][0]["name"], "gust": gust}
    error = _error(d)
    assert error.field == "analyses.side.gust.direction" and "root.symmetric_half" in str(error)
    d["analyses"]["side"]["full_span"] = True      # the full-span aircraft mirrored from the half model
    validate_case(d)


def test_vlm_antisymmetric_aileron_is_two_lattice_control_surfaces_with_opposite_deflections():
    """The nonlinear steady VLM of the full-span wing with the aileron +2 deg at zero incidence: its
    lift is antisymmetric about mid-span (the lattice is symmetric, the two surfaces deflect
    opposite: measured 1e-15 of the largest strip lift; tolerance 1e-9), the roll moment about +x_G is
    positive (right aileron down) and below the strip-theory value (3-D relief: finite-span lattice),
    and zero deflection gives no lift."""
    from mbs_wing.physics.aero_coupling import AeroCoupling, FlowCondition
    from mbs_wing.physics.aero_models import make_operator, nonlinear_vlm_model
    from mbs_wing.physics.controls import strip_deflection
    from mbs_wing.physics.model import build_model
    case = validate_case(full_span_wing({"aileron": {"member": "wing", "s_range": [13.0, 16.0], "antisymmetric": True,
                                                     "hinge_chord": 0.75}}))
    aero = case.aero_spec()
    model = build_model(case.model_spec())
    chord, ref = aero.distribution(model.members["wing"].axis.s)
    gains = case.control_gains(model)
    provider = make_operator(model, "wing", "strip", chord, ref, **aero.strip.operator_options())
    steady = nonlinear_vlm_model(model, "wing", chord, ref, controls=[(0.75, gains["aileron"])])
    V, rho, delta = 20.0, 1.2, np.radians(2.0)
    cp = AeroCoupling(model, "wing", FlowCondition(V, rho, direction_G=(1.0, 0.0, 0.0)), provider, steady_model=steady,
                      chord=CHORD)
    F0, _ = cp.loads_G()
    assert np.abs(F0[:, 2]).max() < 1e-9
    cp.flap_deflection = strip_deflection(gains, {"aileron": delta})
    cp.invalidate_caches()
    F, M = cp.loads_G()
    lift = F[:, 2]
    np.testing.assert_allclose(lift, -lift[::-1], rtol=0, atol=1e-9 * np.abs(lift).max())
    r = 0.5 * (model.node_positions("wing")[:-1] + model.node_positions("wing")[1:])
    roll = np.sum(np.cross(r, F)[:, 0] + M[:, 0])
    y = np.arange(16) + 0.5 - HALF_SPAN
    d = np.where(y >= 5.0, delta, 0.0) - np.where(y <= -5.0, delta, 0.0)
    strip_roll = np.sum(y * 0.5 * rho * V ** 2 * CHORD * SLOPE * TAU * d)
    assert 0 < roll < strip_roll


def test_control_history_by_name_equals_the_single_flap_history():
    """A 0.5 deg elevon doublet of the small flying wing given by control name ([controls.elevon] on
    the whole span) drives the linear free-free response exactly as the same doublet of the single
    [flight] flap (same input vector, same histories: measured identical; tolerance 1e-12)."""
    from dataclasses import replace
    from mbs_wing.physics.inputs import InputSchedule
    from mbs_wing.physics.response import ResponseInputs, flight_response
    doublet = InputSchedule("doublet", np.radians(0.5), 0.2, 1.0)
    runs = {}
    for name, d in (("flap", SMALL), ("elevon", _with_controls(SMALL, {"elevon": {"member": "wing", "s_range": [0.0, 10.0]}},
                                                                     ["alpha", "thrust", "elevon"]))):
        case = validate_case(d)
        flight = case.flight_spec()
        ff = case.free_flight(flight.conditions[0])
        trim = ff.trim(flight.trim)
        settings = replace(flight.trim, initial={**flight.trim.initial, **trim.values()})
        runs[name] = flight_response(ff, settings, ResponseInputs(controls={name: doublet}), t_end=2.0, step_size=0.02,
                                     nonlinear=False)
    np.testing.assert_allclose(runs["elevon"].B_u["elevon"], runs["flap"].B_u["flap"], rtol=0,
                               atol=1e-12 * np.abs(runs["flap"].B_u["flap"]).max())
    for k, history in runs["flap"].linear.items():
        np.testing.assert_allclose(runs["elevon"].linear[k], history, rtol=1e-12, atol=1e-14)
    assert np.abs(runs["flap"].linear["body_pitch_rate"]).max() > 0
