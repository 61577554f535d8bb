"""A gust in free flight, where the loads are a nonlinear steady model plus the linear operator's
unsteady increments: the steady model sees the gust velocity at the strips (its full
Kutta-Joukowski forces), the gust operator adds only its unsteady increment. Checked on the small
conventional aircraft of tests/test_free_flight_surfaces.py (wing with dihedral, tail plane, fin):
a uniform steady gust on the rigid aircraft gives the load change of the aero package's steady
lattice built here from the case's numbers at the gusted onset flow (a sideslip / an angle of
attack change), and the nonlinear and linear responses to a small lateral gust agree."""
import copy

import exudyn as exu
import numpy as np
import pytest

from aero.gust import OneMinusCosineGust, SharpEdgedGust
from independent_strip_aircraft import member_axis
from test_free_flight_surfaces import SPEED, _trimmed, conventional_aircraft

CFG = exu.ConfigurationType
GUST = 0.2   # m/s


def _no_profile_drag(raw):
    for strip in [raw["aero"]["strip"]] + [t["strip"] for t in raw["aero"]["surfaces"].values()]:
        strip["cd0"] = 0.0
    return raw


@pytest.fixture(scope="module")
def rigid_vlm():
    """The stiffened aircraft (VLM, all surfaces in one lattice, no profile drag) trimmed, its
    time-domain states enabled."""
    raw = _no_profile_drag(conventional_aircraft(downwash=0.0))
    ff, trim = _trimmed(raw, kind="vlm")
    ff.coupling.enable_unsteady()
    return raw, ff, trim


def _independent_lattice(raw):
    """The surfaces' steady lattice from the case's numbers (as
    test_vlm_rigid_limit_trim_equals_the_aero_steady_lattice builds it)."""
    from aero.lattice import ControlSurface, build_lattice_from_sections
    surfaces = [(raw["aero"]["member"], raw["aero"]["chord"])] + [(t["member"], t["chord"])
                                                                   for t in raw["aero"]["surfaces"].values()]
    stations = [member_axis(raw["members"][m]) for m, _ in surfaces]
    return build_lattice_from_sections(
        [n for n, _ in stations], [-C[:, :, 1] for _, C in stations], [C[:, :, 2] for _, C in stations],
        [np.full(len(n), c) for (n, _), (_, c) in zip(stations, surfaces)], [np.full(len(n), 0.25) for n, _ in stations],
        4, tip_inset=0.25, name=[m for m, _ in surfaces],
        control_surfaces=[ControlSurface("elevator", 0.75, (0, 6), surface=1)])


def _coupling_gust_loads(ff, gust):
    """Total aerodynamic force and moment about the origin (G) of the coupling in its unsteady
    mode at the trim state in `gust` at t = 0, the aerodynamic states at their steady values for
    the kinematics and the gust (x = -A^-1 (B u + B_g w_g)); the gust removed after."""
    cp = ff.coupling
    sd = cp.model.mbs.systemData
    cp.set_gust(gust)
    try:
        frames = cp.frames()
        u = cp.kinematics(frames, 0.0)
        w, _ = cp.gust_inputs(frames, 0.0)
        sd.SetODE1Coordinates(-np.linalg.solve(cp.ss.A, cp.ss.B @ u + cp.gust_ss.B @ w), CFG.Current)
        cp.invalidate_caches()
        with cp.model.static_loading(False):
            F, M = cp.loads_G(0.0)
        r = cp.frames().r_G
        return F.sum(axis=0), (M + np.cross(r, F)).sum(axis=0)
    finally:
        cp.set_gust(None)
        sd.SetODE1Coordinates(-np.linalg.solve(cp.ss.A, cp.ss.B @ cp.kinematics(cp.frames(), 0.0)), CFG.Current)
        cp.invalidate_caches()


@pytest.mark.parametrize("direction", ["lateral", "vertical"])
def test_uniform_gust_loads_equal_the_independent_lattice_at_the_gusted_onset(rigid_vlm, direction):
    """A uniform steady gust of 0.2 m/s (a sharp-edged gust whose front is far downstream: every
    strip inside it, no rate) on the trimmed rigid aircraft at 20 m/s: the change of the total
    aerodynamic force and moment against the aero package's steady lattice of the same surfaces
    built here (4 chordwise panels, the trim elevator a lattice control surface) at the onset
    velocity V + v_g against V (the gust's sideslip of 0.57 deg / angle of attack change, the
    wake along the mean onset in both). With the gust in the normalwash alone (before) the
    lateral gust's side force was 7.5 % low, its rolling moment 12 % low and its yawing moment 5 %
    high, the vertical gust's forward force (the lift's tilt, 9.7 N against a lift change of 128 N)
    missing and its pitching moment 5 % low. Measured (largest error over the force and the moment
    components, relative to the largest component of each): lateral 8.7e-4 / 3.8e-3 (the yawing
    moment 0.86 % of itself), vertical 4.2e-4 / 7.8e-4 (the stiffened wing's bending, the trim
    shape against the case's stations); tolerance 1e-2, the lateral yawing moment 2 %."""
    from aero.vlm_steady import solve_steady
    raw, ff, trim = rigid_vlm
    gust = SharpEdgedGust(GUST, x_start=200.0, direction=direction)
    F0, M0 = ff.coupling.total_load_G()
    F, M = _coupling_gust_loads(ff, gust)
    V0 = np.asarray(ff.coupling.flow.velocity_G, float)
    v_g = gust.velocity(0.0, np.zeros((1, 3)), V0)[0]
    assert np.linalg.norm(v_g) == pytest.approx(GUST)
    lattice = _independent_lattice(raw)
    deflections = {"elevator": trim.controls["elevator"]}
    ref = [solve_steady(lattice, V, 1.225, deflections=deflections, moment_point_G=np.zeros(3)) for V in (V0 + v_g, V0)]
    dF_ref = ref[0].total_force_G - ref[1].total_force_G
    dM_ref = ref[0].total_moment_G - ref[1].total_moment_G
    print(f"{direction}: dF {F - F0} vs {dF_ref}, dM {M - M0} vs {dM_ref}")
    error_F = np.abs(F - F0 - dF_ref).max() / np.abs(dF_ref).max()
    error_M = np.abs(M - M0 - dM_ref).max() / np.abs(dM_ref).max()
    print(f"{direction}: force error {error_F:.2e}, moment error {error_M:.2e}")
    assert max(error_F, error_M) < 1e-2
    if direction == "lateral":
        assert (M - M0)[2] == pytest.approx(dM_ref[2], rel=0.02)


@pytest.mark.slow
def test_small_lateral_gust_nonlinear_matches_linear():
    """The flexible aircraft (VLM: wing, tail plane and fin in one lattice, its nonlinear steady
    lattice; strip theory takes gusts on one lifting surface only) from trim in a 0.01 m/s
    lateral 1-cos gust (H = 10 m, +y_G), 4 s at 20 ms: the nonlinear free flight (Exudyn) and the linear free-free system about the same trim, whose gust
    input carries the steady model's derivative with respect to the strips' air velocity, agree
    in the peak changes of the body's roll rate, yaw rate and lateral velocity (20 s). Measured:
    roll rate 0.067 %, yaw rate 0.042 %, lateral velocity 0.013 %; tolerance 0.3 %. The linear
    system without the steady model's air-velocity input (the gust operator's full outputs, the
    normalwash alone) has peaks 12.8 % low, 10.7 % high and 18.6 % low instead."""
    import exudyn as exu
    from mbs_wing.physics.response import ResponseInputs, flight_response
    from mbs_wing.pipeline import validate_case
    OVT = exu.OutputVariableType
    case = validate_case(conventional_aircraft(downwash=0.0))
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0], kind="vlm")
    body = ff.model.body_node

    def component(kind, k):
        return lambda model: float(model.mbs.GetNodeOutput(body, kind)[k])
    outputs = {"roll_rate": component(OVT.AngularVelocity, 0), "yaw_rate": component(OVT.AngularVelocity, 2),
               "lateral_velocity": component(OVT.Velocity, 1)}
    gust = OneMinusCosineGust(0.01, 10.0, x_start=-2.0, direction="lateral")
    r = flight_response(ff, flight.trim, ResponseInputs(gust=gust), t_end=4.0, step_size=0.02, outputs=outputs)
    assert r.B_v is not None and np.abs(r.B_v).max() > 0
    for k in outputs:
        nl = np.abs(r.nonlinear[k] - r.static[k]).max()
        li = np.abs(r.linear[k] - r.static[k]).max()
        print(f"{k}: nonlinear {nl:.5g}, linear {li:.5g}, {100 * (nl / li - 1):+.3f} %")
        assert li > 0
        assert abs(nl / li - 1) < 3e-3


@pytest.mark.parametrize("direction", ["lateral", "vertical"])
def test_uniform_gust_on_the_strip_theory_wing_equals_the_independent_strip_loads(direction):
    """Strip theory free flight (the nonlinear steady strip model; one lifting surface: the
    aircraft's wing with dihedral alone, stiffened, at rest at 3 deg incidence): a uniform steady
    0.2 m/s gust changes the total aerodynamic force and moment as the independent strip model of
    tests/independent_strip_aircraft.py (no mbs_wing code: lift perpendicular to each strip's
    in-plane relative air velocity, profile drag along it) at the air velocity V + v_g against V.
    Measured (largest component error relative to the largest component, force / moment):
    lateral 5.6e-5 / 2.0e-6, vertical 1.9e-4 / 2.5e-4 (the strips' points and frames: the beam
    elements' interpolated midpoints at the dihedral kink against the chord midpoints); tolerance
    1e-3. With the gust in the normalwash alone the vertical gust's forward force (17.5 N against
    a lift change of 153 N) and pitching moment and the lateral gust's yawing moment (-3.4 N m
    against a rolling moment of -32.9 N m) were missing."""
    from dataclasses import replace
    from independent_strip_aircraft import StripAircraft
    from mbs_wing.pipeline import validate_case
    raw = conventional_aircraft(fin=False)
    del raw["aero"]["surfaces"], raw["controls"]
    raw["flight"]["trim"]["variables"] = ["alpha", "thrust"]
    case = validate_case(copy.deepcopy(raw))
    ff = case.free_flight(case.flight_spec().conditions[0], stiffness_factor=1e4, kind="strip")
    cp = ff.coupling
    alpha = np.radians(3.0)
    cp.set_flow(replace(cp.flow, direction_G=(np.cos(alpha), 0.0, np.sin(alpha))))
    cp.enable_unsteady()
    V0 = np.asarray(cp.flow.velocity_G, float)
    F0, M0 = cp.total_load_G()
    gust = SharpEdgedGust(GUST, x_start=200.0, direction=direction)
    F, M = _coupling_gust_loads(ff, gust)
    v_g = gust.velocity(0.0, np.zeros((1, 3)), V0)[0]
    ac = StripAircraft(raw)
    # the independent model's moments are about the centre of mass: about the origin here
    (Fa, Ma), (Fb, Mb) = (ac.loads_G(np.zeros(3), np.zeros(3), V) for V in (V0 + v_g, V0))
    dF_ref = Fa - Fb
    dM_ref = (Ma + np.cross(ac.r_cm, Fa)) - (Mb + np.cross(ac.r_cm, Fb))
    print(f"{direction}: dF {F - F0} vs {dF_ref}, dM {M - M0} vs {dM_ref}")
    error_F = np.abs(F - F0 - dF_ref).max() / np.abs(dF_ref).max()
    # the moment relative to its largest component or the force's times the chord (1 m), whichever
    # is larger: the vertical gust's lift acts near the origin
    error_M = np.abs(M - M0 - dM_ref).max() / max(np.abs(dM_ref).max(), np.abs(dF_ref).max() * 1.0)
    print(f"{direction}: force error {error_F:.2e}, moment error {error_M:.2e}")
    assert max(error_F, error_M) < 1e-3
