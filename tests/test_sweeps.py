"""Flutter sweeps that cannot miss an instability: the Goland wing against Goland 1945 and an
independent exact-Theodorsen V-g solution (tests/independent_flutter.py), the same VLM flutter speed from different first speeds
(the start assignment never hands a structural branch to a wake eigenvalue), and a sweep that
starts above the flutter speed reported as already unstable, never as "no flutter"."""
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from mbs_wing.analyses import flutter as flutter_analysis
from mbs_wing.physics.aeroelastic import CoupledLinearSystem
from mbs_wing.physics.stability import eigen_with_shares, nearest_structural, sweep
from mbs_wing.physics.static import StaticSettings
from mbs_wing.pipeline import load_case

from independent_flutter import vg_flutter

GOLAND = Path(__file__).resolve().parents[1] / "cases" / "goland_wing.toml"

# Goland 1945 (J. Appl. Mech. 12(4) A197-A208; strip theory, exact Theodorsen aerodynamics)
GOLAND_1945 = (137.0, 70.7)        # m/s, rad/s
STATIC = StaticSettings(n_steps=2)  # the wing is flat: the static aeroelastic state is undeformed


@pytest.fixture(scope="module")
def goland():
    return load_case(GOLAND)


def test_structural_share_is_one_for_the_structure_and_zero_for_aerodynamic_states():
    """Closed form: with no coupling between a 2-DOF oscillator (q, q_t) and two lag states,
    each eigenvalue belongs to one block, so its structural share is exactly 1 (oscillator) or 0
    (lag states); scaling the lag states by 1e6 (they have no energy metric of their own)
    changes nothing. With a weak coupling the shares stay near 1 and 0 (measured within 2.7e-4);
    tolerance 1e-12 for the exact cases (round-off), 1e-3 coupled."""
    K = np.array([[2.0, -1.0], [-1.0, 2.0]]) * 100.0
    M = np.eye(2)
    A = np.zeros((6, 6))
    A[:2, 2:4] = np.eye(2)
    A[2:4, :2] = -K
    A[4:, 4:] = np.diag([-3.0, -7.0])
    E = np.eye(6)
    E[2:4, 2:4] = M
    for scale in (1.0, 1e6):
        S = np.diag([1, 1, 1, 1, scale, scale])
        system = SimpleNamespace(A=np.linalg.solve(S, A @ S), E=np.linalg.solve(S, E @ S), n_q=2)
        lam, _, share = eigen_with_shares(system)
        structural = np.abs(lam.imag) > 1.0
        assert structural.sum() == 4
        np.testing.assert_allclose(share[structural], 1.0, atol=1e-12)
        np.testing.assert_allclose(share[~structural], 0.0, atol=1e-12)
    A[2:4, 4:] = [[0.5, 0.0], [0.0, 0.5]]     # lag states act on the structure ...
    A[4:, 2:4] = [[0.1, 0.0], [0.0, 0.1]]     # ... and are driven by its velocity
    lam, _, share = eigen_with_shares(SimpleNamespace(A=A, E=E, n_q=2))
    structural = np.abs(lam.imag) > 1.0
    np.testing.assert_allclose(share[structural], 1.0, atol=1e-3)
    np.testing.assert_allclose(share[~structural], 0.0, atol=1e-3)


def test_nearest_structural_skips_a_nearer_wake_eigenvalue_and_matches_the_full_eigen_solve():
    """The flutter bisection's pick (nearest_structural: eigenvalues alone, then inverse
    iteration) against the full eigen-solve with left and right vectors (eigen_with_shares) and
    the candidate rule applied to it, computed here. A 3-DOF oscillator (one coordinate
    massless: an infinite eigenvalue of the pencil) weakly coupled to a lightly damped
    aerodynamic pair at -0.5 + 10.5i, nearer the target 10.6i than the structural mode near
    10i: the structural one must be taken. Measured: eigenvalue and share equal (difference 0),
    MAC 1 - 2e-16; tolerances 1e-10 (round-off of other matrices)."""
    K = np.array([[200.0, -100.0, 0.0], [-100.0, 200.0, -50.0], [0.0, -50.0, 80.0]])
    M = np.diag([1.0, 1.0, 0.0])
    n, na = 3, 2
    A = np.zeros((2 * n + na, 2 * n + na))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -K
    A[n:2 * n, n:2 * n] = -0.05 * np.eye(n)
    A[2 * n:, 2 * n:] = [[-0.5, 10.5], [-10.5, -0.5]]
    A[n:2 * n, 2 * n:] = 0.3 * np.array([[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]])
    A[2 * n:, n:2 * n] = 0.2 * np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    E = np.eye(2 * n + na)
    E[n:2 * n, n:2 * n] = M
    system = CoupledLinearSystem(A=A, E=E, structure=SimpleNamespace(M=M), T_q=None, T_v=None, G=None,
                                 y0=None, speed=1.0)
    target = 10.6j
    lam_all, Z_all, share_all = eigen_with_shares(system)
    osc = lam_all.imag > 1e-6 * np.maximum(np.abs(lam_all), 1.0)
    nearest_any = np.nonzero(osc)[0][np.argmin(np.abs(lam_all[osc] - target))]
    assert share_all[nearest_any] < 0.1                     # the nearest one is the wake pair
    cand = np.nonzero(osc & (share_all >= 0.1))[0]
    j = cand[np.argmin(np.abs(lam_all[cand] - target))]
    lam, z, share = nearest_structural(system, target)
    assert abs(lam - lam_all[j]) <= 1e-10 * abs(lam_all[j])
    assert abs(share - share_all[j]) <= 1e-10
    mac = abs(np.vdot(z, Z_all[:, j])) ** 2 / (np.vdot(z, z).real * np.vdot(Z_all[:, j], Z_all[:, j]).real)
    assert mac >= 1.0 - 1e-10



def _random_coupled_system(rng, n, na):
    """A CoupledLinearSystem of n structural coordinates (SPD M and K, damping D) coupled to na
    stable aerodynamic states, random."""
    from mbs_wing.physics.linear import LinearStructure
    X = rng.standard_normal((n, n))
    M = X @ X.T + n * np.eye(n)
    Y = rng.standard_normal((n, n))
    K = 100.0 * (Y @ Y.T + n * np.eye(n))
    D = 0.02 * K + 0.1 * rng.standard_normal((n, n))
    A = np.zeros((2 * n + na, 2 * n + na))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -K
    A[n:2 * n, n:2 * n] = -D
    A[n:2 * n, 2 * n:] = rng.standard_normal((n, na))
    A[2 * n:, :2 * n] = rng.standard_normal((na, 2 * n))
    A[2 * n:, 2 * n:] = -5.0 * np.eye(na) + rng.standard_normal((na, na))
    E = np.eye(2 * n + na)
    E[n:2 * n, n:2 * n] = M
    structure = LinearStructure(M=M, K=K, D=D, free=np.arange(n), n_ode2=n)
    return CoupledLinearSystem(A=A, E=E, structure=structure, T_q=np.zeros((4, n)), T_v=np.zeros((4, n)),
                               G=np.zeros((n, 4)), y0=np.zeros(4), speed=1.0)


def test_modal_projection_on_every_mode_keeps_the_eigenvalues_and_expands_the_vectors():
    """modal_projection with all n in-vacuo modes is a change of coordinates (q = Phi eta, the
    structural rows tested with Phi^T, Phi invertible): the eigenvalues of a random coupled
    system are those of the full pencil (computed here by the QZ algorithm, scipy.linalg.eig(A,
    E), an independent route) and the expanded eigenvectors (ModalStructure.expand) are the
    full ones (MAC 1). Measured: eigenvalues within 3e-13 relative, MAC 1 - 1e-14; tolerances
    1e-10. With fewer modes the projected pencil is the Galerkin one, Phi^T A Phi, computed here
    from the definition."""
    import scipy.linalg as sl
    from mbs_wing.physics.stability import modal_projection, structural_mode_basis
    rng = np.random.default_rng(3)
    n, na = 6, 4
    system = _random_coupled_system(rng, n, na)
    basis = structural_mode_basis(system.structure, n)
    _, Phi = basis
    np.testing.assert_allclose(Phi.T @ system.structure.M @ Phi, np.eye(n), atol=1e-12)
    modal = modal_projection(system, basis)
    assert modal.n_q == n
    lam_full = sl.eig(system.A, system.E, right=False)
    lam_modal, Z_modal, _ = eigen_with_shares(modal)
    assert lam_modal.size == lam_full.size
    for lam in lam_modal:
        assert np.min(np.abs(lam_full - lam)) <= 1e-10 * abs(lam)
    _, Z_full, _ = eigen_with_shares(system)
    lam_ref, _ = system.eigen()
    for j in range(lam_modal.size):
        k = np.argmin(np.abs(lam_ref - lam_modal[j]))
        q = modal.structure.expand(Z_modal[:n, j])
        mac = abs(np.vdot(q, Z_full[:n, k])) ** 2 / (np.vdot(q, q).real * np.vdot(Z_full[:n, k], Z_full[:n, k]).real)
        assert mac >= 1.0 - 1e-10
    # three modes: the Galerkin pencil
    basis3 = structural_mode_basis(system.structure, 3)
    _, P = basis3
    small = modal_projection(system, basis3)
    T = np.zeros((2 * n + na, 6 + na))
    T[:n, :3], T[n:2 * n, 3:6], T[2 * n:, 6:] = P, P, np.eye(na)
    L = T.copy()
    L[:n, :3] = np.linalg.pinv(P).T          # the kinematic rows q_t = v, tested so that eta_t = eta_v
    np.testing.assert_allclose(small.A, L.T @ system.A @ T, atol=1e-10 * np.abs(system.A).max())
    np.testing.assert_allclose(small.E, L.T @ system.E @ T, atol=1e-10)


def test_sweep_structural_modes_must_cover_the_tracked_modes(goland):
    from mbs_wing.errors import InputError
    with pytest.raises(InputError, match="structural_modes"):
        sweep(goland.coupling("strip", elements=4), [100.0, 110.0], n_modes=4, static_settings=STATIC,
              structural_modes=2)


@pytest.mark.slow
@pytest.mark.verification
def test_goland_strip_flutter_against_goland_1945_and_the_exact_theodorsen_vg(goland):
    """Goland wing, strip theory with Theodorsen-fitted lags (the references used exact
    Theodorsen), 32 elements (mesh-converged: 16 / 32 / 64 elements give 137.48 / 137.28 /
    137.22 m/s). Measured 137.275 m/s at 68.239 rad/s.
    Against an independent V-g (k-method) solution with exact Theodorsen strip aerodynamics on an
    independent Euler-Bernoulli FE of the same section, 32 elements (tests/independent_flutter.py:
    137.302 m/s at 68.195 rad/s; 16 / 64 elements 137.368 / 137.286 m/s) - like with like: speed
    measured -0.02 %, tolerance 0.1 %; frequency measured +0.06 %, tolerance 0.2 %.
    Against Goland 1945: speed measured +0.20 %, tolerance 0.5 %; frequency measured -3.5 %,
    tolerance 5 % (both beam models agree on 68.2 rad/s; the difference is likely Goland's own
    series solution, see cases/data/goland_sources.md)."""
    result = sweep(goland.coupling("strip", elements=32), np.arange(100.0, 160.1, 5.0), n_modes=4,
                   static_settings=STATIC)
    assert not result.unstable_at_start
    assert result.flutter is not None
    V, w = result.flutter.speed, result.flutter.frequency_rad_s
    V_vg, w_vg = vg_flutter("goland", g=0.0, n_elements=32)
    assert abs(V - V_vg) <= 1e-3 * V_vg
    assert abs(w - w_vg) <= 2e-3 * w_vg
    assert abs(V - GOLAND_1945[0]) <= 5e-3 * GOLAND_1945[0]
    assert abs(w - GOLAND_1945[1]) <= 5e-2 * GOLAND_1945[1]
    assert "torsion" in result.labels[result.flutter.mode]


@pytest.mark.slow
def test_goland_vlm_flutter_speed_does_not_depend_on_the_first_sweep_speed(goland):
    """The VLM sweep [V0, 200, 5] of the bundled Goland case (8 elements) from V0 = 20, 60 and
    100 m/s, and from 22 m/s (off the common grid, so the refinement starts from another
    bracket), gives one flutter speed. Before the structural-share assignment the sweep from
    100 m/s handed the torsion branch to a wake eigenvalue (MAC 0.99 with the in-vacuo torsion,
    share -0.003) and found no flutter. Measured: 161.377220 m/s at 67.238 rad/s from every start
    (the case's 8 x 2 panels per element, lattice with the effective trailing edge and the
    third-order wake transport, 77 of 736 wake states after the balanced reduction; 161.257787 m/s
    with the former trailing-edge correction, 168.163196 m/s with the former 4 x 1 uncorrected lattice),
    largest relative spread 6e-13; tolerance 1e-9 (the secant
    refinement converges far below its 1e-4 bracket tolerance). The reference is the sweep
    itself from the lowest start: a consistency check (no published VLM value exists)."""
    cp = goland.coupling("vlm")
    results = {V0: sweep(cp, np.arange(V0, 200.01, 5.0), n_modes=4, static_settings=STATIC)
               for V0 in (20.0, 60.0, 100.0, 22.0)}
    for r in results.values():
        assert not r.unstable_at_start
        assert r.flutter is not None
        assert "torsion" in r.labels[r.flutter.mode]
    speeds = np.array([r.flutter.speed for r in results.values()])
    assert np.ptp(speeds) <= 1e-9 * speeds.min()
    # the VLM (finite-span lift loss) flutters above strip theory (Goland 1945: 137 m/s)
    assert speeds.min() > GOLAND_1945[0]


def test_goland_strip_flutter_speed_does_not_depend_on_the_first_sweep_speed(goland):
    """The same with strip theory (fitted lags, 8 elements): V0 = 20, 60, 100 m/s and 22 m/s.
    Measured 138.289340 m/s from every start, largest relative spread 6e-11; tolerance 1e-9."""
    cp = goland.coupling("strip")
    speeds = []
    for V0 in (20.0, 60.0, 100.0, 22.0):
        r = sweep(cp, np.arange(V0, 200.01, 5.0), n_modes=4, static_settings=STATIC)
        assert not r.unstable_at_start and r.flutter is not None
        speeds.append(r.flutter.speed)
    assert np.ptp(speeds) <= 1e-9 * min(speeds)


def test_sweep_starting_above_the_flutter_speed_reports_already_unstable(goland):
    """A strip sweep of the Goland wing that starts at 145 m/s, above the published flutter
    speed (Goland 1945: 137 m/s at 70.7 rad/s), must report the instability at its first speed,
    not "no flutter": unstable_at_start holds the torsion branch with Re > 0 and a frequency
    near the flutter frequency (measured 66.9 rad/s at 145 m/s, 5.4 % below Goland's 70.7;
    tolerance 10 %), and the flutter analysis reports it per model with a warning."""
    result = sweep(goland.coupling("strip"), np.arange(145.0, 160.1, 5.0), n_modes=4, static_settings=STATIC)
    assert result.flutter is None
    assert result.unstable_at_start
    lam = result.unstable_at_start[0].eigenvalue
    assert lam.real > 0
    assert abs(lam.imag - GOLAND_1945[1]) <= 0.1 * GOLAND_1945[1]
    assert result.unstable_at_start[0].structural_share > 0.5

    settings = dict(goland.analyses["flutter"], models=["strip"], speed_range=[145.0, 160.0, 5.0], elements=None,
                    convergence_elements=None, convergence_chordwise=None, convergence_wake_chords=None,
                    strip_unsteady_variants=None, static_steps=2)
    output = flutter_analysis.run(goland, "flutter", settings)
    strip = output.result["strip"]
    assert strip["speed"] is None
    assert strip["unstable_at_first_speed"]
    re, im = strip["unstable_at_first_speed"][0]
    assert re > 0 and abs(im - lam.imag) <= 1e-9 * abs(lam.imag)
    assert any("already unstable at the first speed 145" in w for w in output.warnings)

    # the same analysis started below the flutter speed finds it below 145 m/s (Goland 1945:
    # 137 m/s; measured 138.29 at the case's 8 elements, +0.94 %, tolerance 2 %) and warns of nothing
    settings["speed_range"] = [120.0, 160.0, 5.0]
    output = flutter_analysis.run(goland, "flutter", settings)
    strip = output.result["strip"]
    assert strip["unstable_at_first_speed"] is None
    assert strip["speed"] is not None and 120.0 < strip["speed"] < 145.0
    assert abs(strip["speed"] - GOLAND_1945[0]) <= 2e-2 * GOLAND_1945[0]
    assert not output.warnings


def test_sweep_reports_progress_after_each_speed(goland):
    """progress(done, total, note) is called once per speed, done = 1..total, with the speed in
    the note (a plain callable, as mbs_wing.progress.Task.update)."""
    calls = []
    speeds = np.arange(100.0, 120.1, 5.0)
    sweep(goland.coupling("strip"), speeds, n_modes=2, static_settings=STATIC, refine=False,
          progress=lambda done, total, note: calls.append((done, total, note)))
    assert [c[0] for c in calls] == list(range(1, len(speeds) + 1))
    assert all(c[1] == len(speeds) for c in calls)
    assert calls[0][2] == "V = 100 m/s" and calls[-1][2] == "V = 120 m/s"


@pytest.mark.parametrize("model", ["strip", "vlm"])
def test_sweep_about_the_unloaded_reference_state_reuses_it_with_the_same_result(goland, monkeypatch, model):
    """The Goland wing at zero incidence without gravity: its static aeroelastic state is the
    undeformed wing at every speed, so the sweep solves the static problem once and reuses the
    state, its structural linearisation and its generalised load map (the VLM's Kutta-Joukowski
    loads with their chordwise part and induced drag; stability.unloaded_reference). Against the
    same sweep with a static solution, a structural linearisation and a load map at every speed
    (an independent run of the general path): flutter speed and frequency, divergence margins
    and the tracked eigenvalues agree (measured: bitwise equal); tolerance 1e-12 relative
    (round-off)."""
    import mbs_wing.physics.stability as stability
    speeds = np.arange(120.0, 150.1, 10.0) if model == "strip" else np.arange(150.0, 170.1, 10.0)
    overrides = None if model == "strip" else {"n_chordwise": 4, "spanwise_subdivisions": 1, "wake_length_chords": 10.0}
    reused = sweep(goland.coupling(model, elements=8, vlm_overrides=overrides), speeds, n_modes=4,
                   static_settings=STATIC)
    assert reused.reused_reference >= len(speeds) - 1
    assert reused.flutter is not None
    monkeypatch.setattr(stability, "unloaded_reference", lambda coupling, state, system: False)
    general = sweep(goland.coupling(model, elements=8, vlm_overrides=overrides), speeds, n_modes=4,
                    static_settings=STATIC)
    assert general.reused_reference == 0
    assert reused.flutter.speed == pytest.approx(general.flutter.speed, rel=1e-12)
    assert reused.flutter.frequency_rad_s == pytest.approx(general.flutter.frequency_rad_s, rel=1e-12)
    np.testing.assert_allclose(reused.eigenvalues, general.eigenvalues, rtol=1e-12)
    np.testing.assert_allclose(reused.min_static_stiffness, general.min_static_stiffness, rtol=1e-12)


def _patil_flutter_case(**flutter):
    import tomllib
    from mbs_wing.pipeline import validate_case
    with open(Path(__file__).resolve().parents[1] / "cases" / "patil_hale_wing.toml", "rb") as fh:
        d = tomllib.load(fh)
    d["analyses"] = {"flutter": {"type": "flutter", "models": ["strip"], "n_modes": 4, "static_steps": 2,
                                 "elements": 8, "speed_range": [28.0, 44.0, 2.0], **flutter}}
    d["references"] = []
    return validate_case(d, name="patil_modal")


@pytest.mark.parametrize("modes", [3, 49])
def test_structural_modes_below_the_tracked_modes_or_above_the_coordinates_is_named_in_the_case(modes):
    """n_modes = 4 tracked modes; 8 elements: 48 free coordinates."""
    from mbs_wing.errors import InputError
    with pytest.raises(InputError) as info:
        _patil_flutter_case(structural_modes=modes)
    assert info.value.field == "analyses.flutter.structural_modes"


def test_flutter_analysis_with_structural_modes_follows_the_full_beam(tmp_path):
    """The opt-in modal projection ([analyses.flutter] structural_modes) against the same
    analysis on the full beam (the default, an independent run): Patil wing, strip theory, 8
    elements (48 coordinates, 32 with mass). Measured with 20 modes: flutter speed 6e-11 and
    frequency 7e-11 relative, divergence 3e-15 (the modes left out lie far above the flutter
    frequency); tolerance 1e-6, the sweeps' own refinement being 1e-4."""
    from mbs_wing.pipeline import run_case
    full, _ = run_case(_patil_flutter_case(), tmp_path / "full")
    modal, _ = run_case(_patil_flutter_case(structural_modes=20), tmp_path / "modal")
    f, m = full["flutter"], modal["flutter"]
    assert f["strip"]["speed"] is not None
    assert m["strip"]["speed"] == pytest.approx(f["strip"]["speed"], rel=1e-6)
    assert m["strip"]["frequency_rad_s"] == pytest.approx(f["strip"]["frequency_rad_s"], rel=1e-6)
    assert m["divergence"]["strip"]["speed"] == pytest.approx(f["divergence"]["strip"]["speed"], rel=1e-6)


def test_vlm_sweep_on_structural_modes_follows_the_full_beam(goland):
    """sweep(structural_modes=...) with the unsteady VLM (Goland wing, 8 elements, 4 chordwise
    panels, 10-chord wake) against the full beam (an independent run of the default path).
    Measured: flutter speed 1.7e-6 / 1.2e-9 and frequency 1.8e-6 / 0.9e-9 relative with 12 / 24
    of the 32 finite in-vacuo modes; tolerances 5e-6 (12 modes) and 1e-6 (24)."""
    overrides = {"n_chordwise": 4, "spanwise_subdivisions": 1, "wake_length_chords": 10.0}
    speeds = np.arange(150.0, 170.1, 10.0)
    full = sweep(goland.coupling("vlm", elements=8, vlm_overrides=overrides), speeds, n_modes=4, static_settings=STATIC)
    for modes, tolerance in ((12, 5e-6), (24, 1e-6)):
        modal = sweep(goland.coupling("vlm", elements=8, vlm_overrides=overrides), speeds, n_modes=4,
                      static_settings=STATIC, structural_modes=modes)
        assert modal.flutter.speed == pytest.approx(full.flutter.speed, rel=tolerance)
        assert modal.flutter.frequency_rad_s == pytest.approx(full.flutter.frequency_rad_s, rel=tolerance)
        assert modal.flutter.mode_shape is not None
