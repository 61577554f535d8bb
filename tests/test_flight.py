"""Free flight: trim equilibrium and the free-free linearisation of a small flexible flying
wing (symmetric half model, strip theory with the nonlinear steady loads)."""
import numpy as np
import pytest

from mbs_wing.physics.sections import Section
from mbs_wing.physics.geometry import StraightSegment
from mbs_wing.physics.model import ModelSpec, MemberSpec, RigidBodySpec, build_model
from mbs_wing.physics.aero_coupling import AeroCoupling, FlowCondition
from mbs_wing.physics.aero_models import make_operator, nonlinear_strip_model
from mbs_wing.physics.flight import FreeFlight, Propulsor, TrimSettings
from mbs_wing.physics.static import StaticSettings
from mbs_wing.errors import InputError, SolverError

G = 9.81


def flying_wing(cg_x=-0.2, body_mass=20.0, speed=15.0, cd0=0.01):
    sec = Section.from_constants(GJ=1e6, EI_flat=1e6, EI_chord=1e8, mass_per_length=2.0, inertia_x=0.05,
                                 inertia_flat=0.01, inertia_chord=0.04)
    spec = ModelSpec(members=[MemberSpec("wing", (0, 0, 0), [StraightSegment(10.0, (0, 1, 0), 8, "w")])],
                     sections={"w": sec},
                     body=RigidBodySpec("wing", 0.0, mass=body_mass, cg_G=(cg_x, 0, 0), inertia_G=np.diag([5.0] * 3),
                                        symmetric_half=True))
    model = build_model(spec)
    op = make_operator(model, "wing", "strip", 1.0, 0.25, unsteady="quasi_steady", cd0=cd0,
                       flap_effectiveness=0.5, flap_cm=-0.1)
    cp = AeroCoupling(model, "wing", FlowCondition(speed, 1.225), op, steady_model=nonlinear_strip_model(op))
    return FreeFlight(cp, [Propulsor("wing", 2.0)])


SETTINGS = TrimSettings(initial={"alpha": 0.05, "thrust": 1.0, "flap": 0.0},
                        static=StaticSettings(n_steps=2, relative_tolerance=1e-6))


def test_trim_balances_weight_thrust_and_aerodynamics():
    """At trim the resultant of the aerodynamic loads, the thrust and the weight vanishes (closed
    form: equilibrium), summed independently of the support reactions the trim drives to zero:
    measured 3.3e-7 (x) and 5.2e-7 (z) of the weight (the static Newton tolerance), tolerance
    2e-6 of the weight."""
    ff = flying_wing()
    trim = ff.trim(SETTINGS)
    assert trim.iterations < SETTINGS.max_iterations
    F_aero, M_aero = ff.coupling.total_load_G(about_G=(0, 0, 0))
    theta = trim.alpha
    W = ff.model.total_mass() * G
    weight = W * np.array([np.sin(theta), 0, -np.cos(theta)])
    C = ff.model.node_rotations("wing")[np.argmin(np.abs(ff.model.members["wing"].axis.s - 2.0))]
    thrust = trim.thrust * (C @ np.array([0.0, 1.0, 0.0]))
    total = F_aero + weight + thrust
    assert abs(total[0]) < 2e-6 * W and abs(total[2]) < 2e-6 * W
    assert trim.thrust > 0 and 0 < trim.alpha < 0.3       # drag needs thrust; lift needs incidence


def test_free_flight_linearisation_has_the_rigid_body_modes_and_flight_modes():
    """About trim with the supports released: the two translations of a uniform stream are
    neutral (position does not matter, no density gradient), and a phugoid and a short period
    are identified from the rigid-body content of the eigenvectors."""
    ff = flying_wing()
    ff.trim(SETTINGS)
    system = ff.linearise()
    lam, _ = system.eigen()
    assert np.sum(np.abs(lam) < 1e-6) == 2
    modes, phugoid, short = ff.flight_modes(system, max_frequency=50.0)
    assert phugoid is not None and short is not None
    assert phugoid.frequency_rad_s < short.frequency_rad_s
    assert phugoid.content[0] > 0.2 and short.content[1] + short.content[2] > 0.5
    # the phugoid is of the order of Lanchester's sqrt(2) g / V (a bound, not a verification)
    assert 0.3 < phugoid.frequency_rad_s / (np.sqrt(2) * G / 15.0) < 1.5


def test_trim_out_of_bounds_is_reported():
    ff = flying_wing()
    bad = TrimSettings(initial={"alpha": 0.05, "thrust": 1.0, "flap": 0.0}, bounds={"alpha": (0.0, 0.01),
                       "thrust": (0.0, 100.0), "flap": (-0.5, 0.5)}, static=SETTINGS.static)
    with pytest.raises(SolverError, match="trim"):
        ff.trim(bad)


def test_free_flight_needs_a_free_body():
    sec = Section.from_constants(GJ=1e4, EI_flat=2e4, EI_chord=4e6, mass_per_length=0.75, inertia_x=0.1)
    model = build_model(ModelSpec(members=[MemberSpec("wing", (0, 0, 0), [StraightSegment(16.0, (0, 1, 0), 4, "w")])],
                                  sections={"w": sec}, clamped=[("wing", 0.0)]))
    op = make_operator(model, "wing", "strip", 1.0, 0.5)
    with pytest.raises(InputError, match="root.type"):
        FreeFlight(AeroCoupling(model, "wing", FlowCondition(10.0, 1.0), op))


@pytest.mark.slow
def test_flight_case_runs_every_condition_and_keeps_failures(tmp_path):
    """The flight_modes analysis of a case file trims and linearises every condition (flexible and
    stiffened aircraft) and writes <model>.flight_conditions; a condition that cannot be trimmed
    is reported in place and does not lose the others.

    Each trim residual component [Fx, Fz, My] (support reactions, N, N, N m) is below the trim's
    convergence criterion, 1e-6 of the weight (TrimSettings.tolerance; My per 1 m), checked
    component by component (measured at most 2.7e-10 W with strip theory, 2.2e-8 W with the
    VLM). The aircraft with the stiffness multiplied by 1000 deflects 1/1000 as much (linear
    elasticity under nearly the same loads; measured ratio 0.99877e-3, i.e. 0.12 %, tolerance
    0.5 %)."""
    import json
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from mbs_wing.pipeline import run_case
    text = (Path(__file__).parent / "data" / "small_flying_wing.toml").read_text()
    text += '\n[[flight.conditions]]\nname = "overloaded"\nspeed = 15.0\npoint_masses = { payload = 500.0 }\n'
    path = tmp_path / "small_flying_wing.toml"
    path.write_text(text)
    case = load_case(path)
    run_case(case, tmp_path, studies=True)   # with the stiffened-aircraft comparison
    out = json.loads((tmp_path / "small_flying_wing.json").read_text())["flight"]
    points = out["strip"]["flight_conditions"]
    assert [p["name"] for p in points] == ["empty", "heavy", "overloaded"]
    for key in ("trim", "phugoid", "short_period"):    # the same results by condition name
        assert out["strip"][key] == {p["name"]: p[key] for p in points}
    assert out["strip"]["trim"]["overloaded"] is None
    assert "error" in points[2] and "trim" in points[2]["error"]
    vlm = out["vlm"]["flight_conditions"]
    for p in points[:2] + vlm[:2]:
        assert p["phugoid"] is not None and p["short_period"] is not None
        residual = np.asarray(p["trim"]["residual"])
        assert residual.shape == (3,)
        assert np.all(np.abs(residual) < 1e-6 * p["trim"]["weight"]), (p["name"], residual)
    assert vlm[0]["trim"]["thrust"] > points[0]["trim"]["thrust"]   # the VLM adds induced drag
    rigid = out["strip"]["rigid_aircraft"]
    ratio = rigid[0]["trim"]["tip_deflection_fraction"] / points[0]["trim"]["tip_deflection_fraction"]
    assert ratio == pytest.approx(1.0 / 1000.0, rel=5e-3)     # rigid_stiffness_factor = 1000


@pytest.mark.verification
def test_nonlinear_free_flight_reproduces_the_linear_phugoid():
    """Nonlinear free flight (Exudyn: free body + flexible wing + nonlinear strip loads + added
    mass) from trim, perturbed along the phugoid: decay rate and frequency against the linear
    eigenvalue, fitted independently of the linear model (a damped sinusoid through the body's
    forward speed): measured 0.054 % (decay rate) and 0.0098 % (frequency) at this step size,
    tolerance 0.2 % and 0.04 %."""
    import exudyn as exu
    from mbs_wing.physics.flight import free_flight_response
    ff = flying_wing(cd0=0.05)
    ff.trim(SETTINGS)
    ff.coupling.enable_unsteady()
    state = ff.model.state()
    system = ff.linearise(state)
    _, phugoid, _ = ff.flight_modes(system, max_frequency=50.0)
    speed = lambda model: float(model.mbs.GetNodeOutput(model.body_node, exu.OutputVariableType.Velocity)[0])
    history, lam, fit = free_flight_response(ff, system, phugoid.eigenvalue, state, amplitude=0.05, t_end=18.0,
                                             step_size=0.01, output=speed)
    assert lam.real < 0 and fit.sigma < 0
    assert abs(fit.sigma - lam.real) <= 2e-3 * abs(lam.real)
    assert abs(fit.omega - lam.imag) <= 4e-4 * lam.imag


def published(case, quantity, label):
    """The value (times its `scale`) of the case file's [[references]] entry for `quantity` from
    the source labelled `label`: the expected values of the case tests come from the case file,
    where each carries its citation."""
    matches = [r for r in case.references if r["quantity"] == quantity and r["label"] == label]
    assert len(matches) == 1, f"{case.name}: one reference {label!r} for {quantity!r}, found {len(matches)}"
    r = matches[0]
    assert r["source"] and r["value"] is not None
    return np.asarray(r["value"], float) * (1.0 if r["scale"] is None else np.asarray(r["scale"], float))


@pytest.mark.verification
def test_helios_flying_wing_trim_and_phugoid_strip():
    """Helios-like flying wing (cases/flying_wing.toml, strip theory with the references'
    airfoil data and their unsteady model, Peters' finite-state inflow with 6 states), against
    the published values carried in the case file's [[references]] (labels as there):

    - Patil & Hodges 2006 (trim curves digitised in AeroBeams, read to about +-0.05 deg): trim
      angle of attack, empty 3.06 deg (measured 3.083: 0.75 %) and heavy 4.93 deg (measured
      5.014: 1.7 %), tolerance 2 %; empty flap 5.97 deg (measured 5.694: 4.5 %), tolerance 5 %
      (the pods' profile drag is in the case, [[flight.drag_points]]; their side-force surfaces,
      not modelled, carry no load in symmetric flight);
    - Patil & Hodges 2005 (Natella 2015 tables 7.13-7.14): phugoid stable when empty and
      unstable at heavy payload; empty phugoid -0.108 + 0.142i (measured -0.1093 + 0.1350i:
      1.2 % / 5.0 %), tolerance 4 % / 10 %; empty short period -2.74 + 1.76i (measured
      -2.782 + 1.769i: 1.5 % / 0.5 %), tolerance 5 % / 2 % (the short period is very sensitive
      to the lift-deficiency approximation: with exact-Theodorsen lags it is -2.27 + 1.47i);
    - Natella 2015 fig. 7.14 ('approx. 30 %' of the modelled half span, i.e. a tip deflection
      of 0.15 of the span): measured 0.1449 (3.4 %), tolerance 10 % (a figure reading);
    - no classical short period at heavy payload (Patil & Hodges; thesis sec. 7.5.4)."""
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from mbs_wing.analyses.flight_modes import flight_point
    case = load_case(Path(__file__).parent.parent / "cases" / "flying_wing.toml")
    analysis = case.analyses["flight"]
    conditions = case.flight_spec().conditions[:2]
    assert [c.name for c in conditions] == ["empty", "heavy"]      # flight_conditions.0 / .1 of the references
    empty, heavy = (flight_point(case, c, analysis) for c in conditions)
    trim = "flight.strip.flight_conditions.{}.trim.{}"
    alpha_empty = published(case, trim.format(0, "alpha_deg"), "Patil & Hodges 2006")
    alpha_heavy = published(case, trim.format(1, "alpha_deg"), "Patil & Hodges 2006")
    flap_empty = published(case, trim.format(0, "flap_deg"), "Patil & Hodges 2006")
    assert abs(empty["trim"]["alpha_deg"] - alpha_empty) <= 0.02 * alpha_empty
    assert abs(heavy["trim"]["alpha_deg"] - alpha_heavy) <= 0.02 * alpha_heavy
    assert abs(empty["trim"]["flap_deg"] - flap_empty) <= 0.05 * flap_empty
    assert empty["trim"]["alpha_deg"] == pytest.approx(np.degrees(empty["trim"]["alpha"]), rel=1e-15)
    assert empty["phugoid"][0] < 0 < heavy["phugoid"][0]
    phugoid = published(case, "flight.strip.flight_conditions.0.phugoid", "Patil & Hodges 2005")
    short = published(case, "flight.strip.flight_conditions.0.short_period", "Patil & Hodges 2005")
    assert abs(empty["phugoid"][0] - phugoid[0]) <= 0.04 * abs(phugoid[0])
    assert abs(empty["phugoid"][1] - phugoid[1]) <= 0.1 * phugoid[1]
    assert abs(empty["short_period"][0] - short[0]) <= 0.05 * abs(short[0])
    assert abs(empty["short_period"][1] - short[1]) <= 0.02 * short[1]
    tip = published(case, trim.format(1, "tip_deflection_fraction"), "Natella 2015 (of the half span)")
    assert abs(heavy["trim"]["tip_deflection_fraction"] - tip) <= 0.1 * tip
    # heavy: no classical short period (Patil & Hodges; thesis sec. 7.5.4): the pitch/plunge mode
    # keeps much of its energy in wing bending and is reported as a coupled mode
    assert heavy["short_period"] is None and heavy["short_period_coupled"] is not None


@pytest.mark.verification
def test_bend_root_driven_through_the_free_flight_body_agrees_with_the_boundary_method():
    """The 45-degree bend whose root is driven through prescribed rigid-body DOFs while the
    free-flight rigid body (the fuselage object of free flight, sharing the root node) is attached,
    against the time-dependent root boundary condition without it: tip displacement histories
    agree (a prescribed root makes the body's inertia a reaction only, so both describe the same
    motion): measured 3.3e-10 of the 36 m response amplitude (the implicit integrator's Newton
    tolerance), tolerance 1e-9."""
    from dataclasses import replace
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from mbs_wing.physics.dynamic import simulate, DynamicSettings
    from mbs_wing.physics.linear_response import rigid_motion_initial_state
    case = load_case(Path(__file__).parent.parent / "cases" / "bend45.toml")
    analysis = case.analyses["prescribed_root_motion_scaled"]
    from mbs_wing.analyses.prescribed_root_motion import root_motion_functions
    functions = root_motion_functions(analysis)
    member = case.root_member
    settings = DynamicSettings(t_end=0.5, step_size=1e-3)
    tips = []
    for method, body in (("boundary", False), ("rigid_body", True)):
        spec = case.model_spec(prescribed_root=(functions, method))
        if body:
            r0 = np.zeros(3)
            spec = replace(spec, body=RigidBodySpec(member, 0.0, mass=50.0, cg_G=tuple(r0 + [0.5, 0.0, 0.2]),
                                                    inertia_G=np.diag([10.0, 20.0, 30.0])))
        model = build_model(spec)
        model.set_state(rigid_motion_initial_state(model, member, functions))
        tips.append(simulate(model, settings, outputs={"tip": lambda m: m.tip_displacement(member)}).data["tip"])
    a, b = tips
    amplitude = np.linalg.norm(a, axis=1).max()
    assert amplitude > 1.0
    assert np.linalg.norm(a - b, axis=1).max() <= 1e-9 * amplitude


def test_prandtl_glauert_strip_data_per_flight_condition(tmp_path):
    """[aero.strip] compressibility = 'prandtl_glauert' scales the lift slope, cm0 and flap cm of
    each condition by 1/sqrt(1 - M^2) (closed form), with M given or TAS / ISA speed of sound;
    the flap lift follows the lift slope; cd0 is unchanged. A supersonic condition is refused
    with the condition named."""
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from dataclasses import replace
    from mbs_wing.build import strip_options
    from mbs_wing.errors import InputError
    text = (Path(__file__).parent / "data" / "small_flying_wing.toml").read_text()
    text = text.replace('[aero.strip]\n', '[aero.strip]\ncompressibility = "prandtl_glauert"\ncm0 = 0.02\n')
    text = text.replace('name = "heavy"\n', 'name = "heavy"\nmach = 0.6\n')
    path = tmp_path / "pg.toml"
    path.write_text(text)
    case = load_case(path)
    flight, strip = case.flight_spec(), case.aero_spec().strip
    empty, heavy = flight.conditions
    f_empty = 1.0 / np.sqrt(1.0 - (15.0 / 340.294) ** 2)      # ISA sea-level speed of sound 340.294 m/s
    f_heavy = 1.0 / np.sqrt(1.0 - 0.36)
    for cond, f in ((empty, f_empty), (heavy, f_heavy)):
        o = strip_options(strip, flight, cond)
        # 1e-8: the tabulated speed of sound carries 6 digits (a 1e-6 change of a moves f by 2e-9);
        # measured 4.3e-10 (empty), 0 (heavy, given Mach number)
        assert abs(o.lift_slope - 2 * np.pi * f) < 1e-8 * f
        assert abs(o.cm0 - 0.02 * f) < 1e-8 * 0.02 and abs(o.flap_cm + 0.1 * f) < 1e-8 * 0.1
        assert o.flap_effectiveness == 0.5 and o.cd0 == 0.01
        assert strip_options(strip, flight, cond, compressible=False).lift_slope == 2 * np.pi
    with pytest.raises(InputError, match="heavy"):
        strip_options(strip, flight, replace(heavy, mach=None, speed=400.0))


def test_enable_unsteady_keeps_the_trimmed_state_and_its_linearisation():
    """Turning on the time-domain aerodynamic states after trim (Exudyn re-assembly) keeps the
    trimmed, deformed state: same coordinates, and the linearisation about it has the same
    flight-mode eigenvalues as the one without Exudyn aerodynamic states (an invariance: both
    describe the same linear system): measured 2.5e-10 (phugoid) and 1.2e-10 (short period)
    relative, round-off (the two assemblies' Jacobians differ in their last digits, and the
    refined eigen-solve resolves that); tolerance 1e-9 (a floor)."""
    import exudyn as exu
    ff = flying_wing()
    ff.trim(SETTINGS)
    sd = ff.model.mbs.systemData
    q_trim = np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial))
    assert np.abs(q_trim).max() > 1e-3                      # a deformed, non-trivial state
    _, phugoid, short = ff.flight_modes(ff.linearise(), max_frequency=50.0)
    ff.coupling.enable_unsteady()
    np.testing.assert_array_equal(np.array(sd.GetODE2Coordinates(exu.ConfigurationType.Initial)), q_trim)
    _, phugoid_u, short_u = ff.flight_modes(ff.linearise(), max_frequency=50.0)
    assert abs(phugoid_u.eigenvalue - phugoid.eigenvalue) <= 1e-9 * abs(phugoid.eigenvalue)
    assert abs(short_u.eigenvalue - short.eigenvalue) <= 1e-9 * abs(short.eigenvalue)


@pytest.mark.slow
@pytest.mark.verification
@pytest.mark.parametrize("condition, t_end, tol_sigma, tol_omega", [("empty", 40.0, 2e-3, 3e-4),
                                                                    ("heavy", 20.0, 4e-3, 1.5e-3)])
def test_helios_nonlinear_free_flight_reproduces_the_linear_phugoid(condition, t_end, tol_sigma, tol_omega):
    """Helios-like flying wing (cases/flying_wing.toml, strip theory with the case's lag
    states as Exudyn ODE1 coordinates and the added mass): nonlinear free flight from trim,
    perturbed along the linear phugoid (0.01 m/s), decays (empty) or grows (heavy) at the linear
    rate and frequency; the damped sinusoid is fitted to the body's forward speed, independently
    of the linear model. Measured (rate, frequency): empty 0.054 %, 0.0066 % (tolerance 0.2 %,
    0.03 %); heavy 0.13 %, 0.045 % (tolerance 0.4 %, 0.15 %)."""
    import exudyn as exu
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from mbs_wing.physics.flight import free_flight_response
    case = load_case(Path(__file__).parent.parent / "cases" / "flying_wing.toml")
    flight = case.flight_spec()
    ff = case.free_flight(flight.condition(condition, "test"))
    ff.trim(flight.trim)
    ff.coupling.enable_unsteady()
    state = ff.model.state()     # trimmed, with the aerodynamic states at their steady values
    system = ff.linearise(state)
    _, phugoid, _ = ff.flight_modes(system, max_frequency=50.0)
    speed = lambda model: float(model.mbs.GetNodeOutput(model.body_node, exu.OutputVariableType.Velocity)[0])
    _, lam, fit = free_flight_response(ff, system, phugoid.eigenvalue, state, amplitude=0.01, t_end=t_end,
                                       step_size=0.02, output=speed)
    assert (lam.real < 0) == (condition == "empty") and (fit.sigma < 0) == (condition == "empty")
    assert abs(fit.sigma - lam.real) <= tol_sigma * abs(lam.real)
    assert abs(fit.omega - lam.imag) <= tol_omega * lam.imag


def test_point_drag_adds_its_parasite_drag_to_the_trim_thrust():
    """A drag point (area x cd = 0.3 m^2 on the reference axis at a node, the flow's dynamic
    pressure q) raises the trimmed thrust by q area cd / cos(alpha) (thrust along the body axis,
    drag along the relative wind; closed form; measured 5.2e-5 of q area cd, the second-order
    change of the trim angle, tolerance 2e-4);
    on a pod 0.5 m below the axis it also needs a different flap (its moment about the axis).
    A drag point off the nodes is refused with the field named."""
    from mbs_wing.physics.flight import PointDrag
    from mbs_wing.errors import InputError
    base = flying_wing()
    t0 = base.trim(SETTINGS)
    ff = flying_wing()
    ff._attach_drag(PointDrag("wing", 2.5, area=0.3, cd=1.0), "flight.drag_points[0]")
    t1 = ff.trim(SETTINGS)
    q = 0.5 * 1.225 * 15.0 ** 2
    assert abs((t1.thrust - t0.thrust) - q * 0.3 / np.cos(t1.alpha)) <= 2e-4 * q * 0.3
    pod = flying_wing()
    pod._attach_drag(PointDrag("wing", 2.5, area=0.3, cd=1.0, offset_S=(0.0, 0.0, -0.5)), "flight.drag_points[0]")
    t2 = pod.trim(SETTINGS)
    assert abs(t2.flap - t1.flap) > 1e-3
    with pytest.raises(InputError, match=r"drag_points\[0\]\.s"):
        flying_wing()._attach_drag(PointDrag("wing", 2.7, area=0.3, cd=1.0), "flight.drag_points[0]")


def test_unsteady_variants_are_checked_before_any_computation(tmp_path):
    """A bad strip_unsteady_variants entry is refused with its index named, before the flight
    analysis computes anything; good ones set the strip model (peters:n -> n inflow states)."""
    from pathlib import Path
    from mbs_wing.pipeline import load_case
    from mbs_wing.errors import InputError
    from mbs_wing.analyses.aero_fields import unsteady_variants
    text = (Path(__file__).parent / "data" / "small_flying_wing.toml").read_text()
    path = tmp_path / "v.toml"
    path.write_text(text + 'strip_unsteady_variants = ["peters:4", "peters"]\n')
    with pytest.raises(InputError, match=r"strip_unsteady_variants\[1\]"):
        load_case(path)          # refused when the case is loaded: nothing is computed
    path.write_text(text)
    case = load_case(path)
    analysis = case.analyses["flight"]
    good = unsteady_variants(case, "flight", dict(analysis, strip_unsteady_variants=["peters:4", "jones"]))
    assert good["peters:4"].aero_spec().strip.unsteady == "peters"
    assert good["peters:4"].aero_spec().strip.n_lags == 4
    assert good["jones"].aero_spec().strip.unsteady == "jones"
    assert case.aero_spec().strip.unsteady == "quasi_steady"    # the case itself is untouched
