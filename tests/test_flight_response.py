"""Free-flight response runs from trim (issue 11): the Helios-like flying wing
(cases/flying_wing.toml, strip theory) in a vertical 1-cos gust, a flap doublet and a thrust step.

Expected values come from outside the code under test: the input shapes in closed form, and an
independent modal integration of the exported free-free linear matrices (scipy's generalized
eigenproblem with left eigenvectors, solve_ivp on each finite mode) for the linear counterpart.
Nonlinear vs linear: at a small input (0.01 m/s gust on a 12.2 m/s aircraft) the two must agree
(issue 11: within 2 %)."""
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import solve_ivp

from aero.gust import OneMinusCosineGust
from mbs_wing.errors import InputError
from mbs_wing.physics.inputs import InputSchedule
from mbs_wing.physics.response import ResponseInputs, flight_response
from mbs_wing.pipeline import load_case, read_document, run_case, validate_case

ROOT = Path(__file__).resolve().parents[1]
FLYING_WING = ROOT / "cases" / "flying_wing.toml"
COMPARED = ("tip_deflection", "root_bending_moment", "body_velocity_z", "body_plunge", "body_pitch")


@pytest.fixture(scope="module")
def case():
    return load_case(FLYING_WING)


def test_input_schedule_shapes_are_the_closed_forms():
    """step, doublet and 1-cos against their definitions at hand-picked times."""
    t = np.array([0.0, 0.49, 0.5, 1.0, 1.49, 1.5, 2.0, 2.49, 2.5, 3.0])
    step = InputSchedule("step", 2.0, start=0.5)
    assert np.array_equal(step(t), np.where(t >= 0.5, 2.0, 0.0))
    doublet = InputSchedule("doublet", 2.0, start=0.5, duration=2.0)
    assert np.array_equal(doublet(t), [0, 0, 2, 2, 2, -2, -2, -2, 0, 0])
    bump = InputSchedule("one_minus_cosine", 2.0, start=0.5, duration=2.0)
    assert np.allclose(bump(t), np.where((t >= 0.5) & (t <= 2.5), 1.0 - np.cos(np.pi * (t - 0.5)), 0.0))
    assert bump(1.5) == pytest.approx(2.0)
    with pytest.raises(InputError, match="input.shape"):
        InputSchedule("ramp", 1.0)
    with pytest.raises(InputError, match="input.duration"):
        InputSchedule("doublet", 1.0, duration=0.0)


def _trimmed(case, condition):
    flight = case.flight_spec()
    ff = case.free_flight(flight.condition(condition, "test"))
    trim = ff.trim(flight.trim)
    settings = replace(flight.trim, initial={"alpha": trim.alpha, "thrust": trim.thrust, "flap": trim.flap})
    return ff, settings


def test_linear_thrust_response_matches_an_independent_modal_integration(case):
    """The linear counterpart of a 1-cos thrust input (5 N per propeller over 2 s; trapezoidal
    rule, 20 ms) against scipy: the exported free-free descriptor system E z' = A z + b_T u(t)
    decomposed with left/right generalized eigenvectors, the slow modes (|lambda| < 500 1/s,
    the neutral ones included) integrated by solve_ivp (RK45, rtol 1e-10) with the closed-form
    input, the fast ones quasi-statically; compared on the body node's vertical velocity (an
    output of the analysis, through its output Jacobian). Measured: 2.6e-4 of the peak (the
    trapezoidal rule's error at 20 ms); tolerance 5e-4."""
    ff, settings = _trimmed(case, "empty")
    thrust = InputSchedule("one_minus_cosine", 5.0, start=0.2, duration=2.0)
    r = flight_response(ff, settings, ResponseInputs(thrust=thrust), t_end=3.0, step_size=0.02, nonlinear=False)
    s = r.system
    lam, W, Vr = sl.eig(s.A, s.E, left=True, right=True)
    keep = np.isfinite(lam) & (np.abs(lam) < 1e7)
    lam, W, Vr = lam[keep], W[:, keep], Vr[:, keep]
    scale = np.einsum("ik,ij,jk->k", W.conj(), s.E, Vr)
    p = (W.conj().T @ r.B_u["thrust"]) / scale
    slow = np.abs(lam) < 500.0
    t = r.t_linear
    sol = solve_ivp(lambda tk, eta: lam[slow] * eta + p[slow] * thrust(tk), (0.0, t[-1]),
                    np.zeros(slow.sum(), complex), t_eval=t, rtol=1e-10, atol=1e-14, method="RK45", max_step=0.01)
    eta_fast = -np.outer(thrust(t), p[~slow] / lam[~slow])
    z = ((Vr[:, slow] @ sol.y).T + eta_fast @ Vr[:, ~slow].T).real
    free = list(s.structure.free)
    n = s.n_q
    body_z = free.index(ff.model.node_coordinate_indices(ff.model.body_node)[2])
    ours = r.linear["body_velocity_z"] - r.static["body_velocity_z"]
    reference = z[:, n + body_z]
    peak = np.abs(reference).max()
    error = np.abs(ours - reference).max() / peak
    print(f"body vertical velocity peak {peak:.4g} m/s, max history difference {error:.2e} of the peak")
    assert peak > 1e-3
    assert error < 5e-4


@pytest.mark.slow
@pytest.mark.verification
@pytest.mark.parametrize("condition", ["empty", "heavy"])
def test_small_gust_from_trim_nonlinear_matches_linear(case, condition):
    """A 0.01 m/s vertical 1-cos gust (H = 10 m) from trim, 8 s, 20 ms steps: nonlinear free flight
    (Exudyn) and the linear free-free system agree in the peak changes of tip deflection, root
    bending moment, body vertical velocity, plunge and pitch within 2 % (issue 11's acceptance).
    Measured (largest of the five): empty 0.70 % (root bending moment), heavy 0.55 % (tip
    deflection); with the gust in the normalwash alone (no tilted lift) they were 1.1 % and 0.43 %."""
    ff, settings = _trimmed(case, condition)
    theta = ff.alpha + ff.flight_path
    gust = OneMinusCosineGust(0.01, 10.0, x_start=-3.0, direction=(-np.sin(theta), 0.0, np.cos(theta)))
    r = flight_response(ff, settings, ResponseInputs(gust=gust), t_end=8.0, step_size=0.02)
    for k in COMPARED:
        nl = np.abs(r.nonlinear[k] - r.static[k]).max()
        li = np.abs(r.linear[k] - r.static[k]).max()
        print(f"{condition} {k}: nonlinear {nl:.5g}, linear {li:.5g}, {100 * (nl / li - 1):+.3f} %")
        assert li > 0
        assert abs(nl / li - 1) < 0.02


@pytest.mark.slow
@pytest.mark.parametrize("inputs, tolerance", [
    (ResponseInputs(flap=InputSchedule("doublet", np.deg2rad(0.5), 0.5, 2.0)), 0.05),
    (ResponseInputs(thrust=InputSchedule("step", 5.0, 0.5)), 0.03)])
def test_control_and_thrust_inputs_nonlinear_match_linear(case, inputs, tolerance):
    """Flap doublet (0.5 deg, 2 s) and thrust step (+5 N per propeller) from the empty trim, 6 s:
    nonlinear and linear peak changes of the compared outputs. Measured: doublet 1.9 % (tip
    deflection; body pitch 0.07 %), thrust step 1.0 % (body vertical velocity); tolerances 5 % / 3 %
    (a 0.5 deg doublet moves the aircraft by 0.29 m and the pitch by 1.1 deg: not infinitesimal)."""
    ff, settings = _trimmed(case, "empty")
    r = flight_response(ff, settings, inputs, t_end=6.0, step_size=0.02)
    for k in COMPARED:
        nl = np.abs(r.nonlinear[k] - r.static[k]).max()
        li = np.abs(r.linear[k] - r.static[k]).max()
        print(f"{k}: nonlinear {nl:.5g}, linear {li:.5g}, {100 * (nl / li - 1):+.3f} %")
        assert abs(nl / li - 1) < tolerance


def test_flight_response_analysis_keys_and_figures(case, tmp_path):
    """The bundled gust_empty analysis (shortened to 1 s) through the pipeline: JSON keys per
    model, the .npz of nodal histories, figures (10 histories + the deformation snapshots)."""
    raw = read_document(FLYING_WING)
    raw["analyses"]["gust_empty"]["t_end"] = 1.0
    results, _ = run_case(validate_case(raw, name="flying_wing"), out_dir=tmp_path, only=["gust_empty"])
    res = results["gust_empty"]["strip"]
    for kind in ("nonlinear", "linear"):
        assert {"t", "tip_deflection", "tip_twist", "root_bending_moment", "root_torque", "root_shear",
                "body_velocity_x", "body_velocity_z", "body_plunge", "body_pitch", "body_pitch_rate"} == set(res[kind])
        assert len(res[kind]["t"]) == 51
    assert set(res["trim"]) == {"alpha_deg", "thrust_N", "flap_deg", "controls_deg"}
    assert res["trim"]["controls_deg"] == {"flap": res["trim"]["flap_deg"]}
    assert res["inputs"]["gust"]["amplitude"] == 0.01
    assert set(res["wall_time_per_simulated_second"]) == {"nonlinear", "linear"}
    npz = np.load(tmp_path / "flying_wing_gust_empty.npz")
    assert npz["strip_node_displacement_G"].shape[0] == 51
    assert len(list(tmp_path.glob("flying_wing_gust_empty_strip_*.png"))) == 11
    json.dumps(res)


@pytest.mark.parametrize("edit, field", [
    (lambda a: a.pop("gust"), "analyses.gust_empty"),
    (lambda a: a.update(condition="cruise"), "analyses.gust_empty.condition"),
    (lambda a: a.update(control={"shape": "doublet", "amplitude_deg": 1.0}), "analyses.gust_empty.control.duration"),
    (lambda a: a["gust"].pop("amplitude"), "analyses.gust_empty.gust.amplitude"),
    (lambda a: a.update(control={"shape": "ramp", "amplitude_deg": 1.0}), "analyses.gust_empty.control.shape"),
])
def test_bad_flight_response_settings_name_the_field(tmp_path, edit, field):
    """Bad settings are input errors naming the field, found before anything is computed."""
    raw = read_document(FLYING_WING)
    edit(raw["analyses"]["gust_empty"])
    with pytest.raises(InputError) as error:
        validate_case(raw, name="flying_wing")
    assert field in str(error.value)
