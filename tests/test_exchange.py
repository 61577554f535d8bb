"""Exchange format v1, `mbs-wing export` / `compare` (issue 12). Expected numbers come from
outside the code under test: eigenvalues of the project's own (Exudyn-coordinate) problem, and
the independent beam FE in tests/independent_beam_fe.py (no mbs_wing import)."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.io
import scipy.linalg as sl

from mbs_wing.cli import main
from mbs_wing.exchange.export import build_exchange, coupled_data
from mbs_wing.exchange.files import read, write
from mbs_wing.exchange.format import BY_NAME, VARIABLES, VERSION, markdown_table
from mbs_wing.exchange.nodal import nodal_basis
from mbs_wing.physics.model import build_model
from mbs_wing.physics.modes import compute_modes
from mbs_wing.pipeline import load_case

ROOT = Path(__file__).resolve().parents[1]
PATIL, GOLAND = ROOT / "cases" / "patil_hale_wing.toml", ROOT / "cases" / "goland_wing.toml"
sys.path.insert(0, str(Path(__file__).parent))
import independent_beam_fe as fe  # noqa: E402


def pencil(K, M):
    w2 = sl.eigvals(K, M)
    w2 = np.real(w2[np.isfinite(w2) & (np.abs(w2) < 1e14)])
    return np.sort(w2)


def test_nodal_matrices_reproduce_the_modes():
    """Measured: 0 to ~1e-14 relative (a congruence transformation); tolerance 1e-6 (issue)."""
    case = load_case(PATIL)
    data = build_exchange(case, "modes")
    ours = compute_modes(build_model(case.model_spec()), 8).frequencies_rad_s
    w = np.sqrt(pencil(data["K"], data["M"])[:8])
    assert np.max(np.abs(w / ours - 1)) < 1e-6
    assert np.max(np.abs(data["frequencies_rad_s"] / ours - 1)) < 1e-6


def test_coupled_system_reproduces_the_eigenvalues():
    """Nodal-basis E, A of the strip-theory Patil wing about its static aeroelastic state at 30 m/s
    against the project's own coupled eigenvalues (measured ~1e-12; tolerance 1e-6). The flutter
    point itself is exported the same way (coupled_data) by the slow test below."""
    from dataclasses import replace
    from mbs_wing.physics.aeroelastic import linearise_coupled, static_aeroelastic
    case = load_case(PATIL)
    cp = case.coupling("strip")
    cp.set_flow(replace(cp.flow, speed=30.0))
    system = linearise_coupled(cp, static_aeroelastic(cp).state)
    basis = nodal_basis(cp.model, system.structure.free)
    data = coupled_data(system, basis)
    lam = sl.eigvals(data["A"], data["E"])
    lam = lam[np.isfinite(lam) & (np.abs(lam) < 1e8) & (lam.imag >= -1e-9)]
    ours, _ = system.eigen(vectors=False)
    ours = ours[ours.imag >= -1e-9]
    for value in ours[(np.abs(ours.imag) > 1.0) & (np.abs(ours) < 200.0)]:   # oscillatory, flutter range
        assert np.min(np.abs(lam - value)) / abs(value) < 1e-6


def test_mat_file_loads_with_the_documented_names_and_shapes(tmp_path):
    data = build_exchange(load_case(PATIL), "modes")
    path = write(data, tmp_path / "p.mat")
    mat = scipy.io.loadmat(str(path))
    n_nodes, n_free, n_el = 9, 48, 8
    dims = {"n_nodes": n_nodes, "n_free": n_free, "n_elements": n_el, "n_dof": 6 * n_nodes, "n_modes": 8}
    assert str(mat["format_version"][0]) == VERSION
    for name in ("node_position", "node_arc_length", "element_nodes", "element_stiffness", "M", "K", "T",
                 "free_dof", "mode_shape", "frequencies_rad_s"):
        expected = tuple(dims.get(d, d) for d in BY_NAME[name].shape)
        shape = mat[name].shape if len(expected) > 1 else (mat[name].size,)
        assert shape == expected, name
    assert mat["element_nodes"].min() == 1 and mat["free_dof"].min() == 7      # 1-based, node 1 clamped
    assert read(path)["element_nodes"].min() == 0


def test_compare_against_itself(tmp_path):
    path = tmp_path / "self.npz"
    assert main([ "export", str(PATIL), "--analysis", "modes", "--to", str(path)]) == 0
    assert main(["compare", str(PATIL), "--against", str(path), "--out", str(tmp_path)]) == 0
    import json
    report = json.loads((tmp_path / "patil_hale_wing_compare.json").read_text())
    assert all(p["rel_frequency"] == 0 and p["rel_damping"] == 0 and abs(p["mac"] - 1) < 1e-12
               for p in report["eigen"]["pairs"])
    # the modes analysis' reference state is undeformed on both sides: no static comparison reported
    assert report["static"] is None and report["compared"] == ["eigen"] and "static" in report["absent"]
    assert (tmp_path / "patil_hale_wing_compare_mac.png").exists()


@pytest.mark.parametrize("case_path, wing, n", [(PATIL, "patil", 5), (GOLAND, "goland", 4)])
def test_independent_fe_within_half_a_percent(tmp_path, case_path, wing, n):
    """Independent FE (40 Hermite elements, written as MATLAB would) against our 64 elements.
    Measured: Patil <= 0.17 % (3rd flap), Goland <= 0.034 %, MAC > 0.9999."""
    path = tmp_path / f"{wing}.mat"
    fe.write(fe.exchange(wing, 40), path)
    status = main(["compare", str(case_path), "--against", str(path), "--elements", "64", "--modes", str(n),
                   "--out", str(tmp_path)])
    assert status == 0
    import json
    pairs = json.loads((tmp_path / f"{case_path.stem}_compare.json").read_text())["eigen"]["pairs"]
    assert len(pairs) == n
    assert all(abs(p["rel_frequency"]) < 0.005 and p["mac"] >= 0.99 and p["ours"] == p["theirs"] for p in pairs)


def test_changed_torsional_stiffness_is_flagged(tmp_path):
    """GJ + 4 %: torsion frequency + ~2 % (sqrt(1.04) - 1 = 1.98 %), flagged; bending not."""
    path = tmp_path / "gj.npz"
    fe.write(fe.exchange("patil", 40, gj_factor=1.04), path)
    status = main(["compare", str(PATIL), "--against", str(path), "--elements", "64", "--modes", "5",
                   "--out", str(tmp_path)])
    assert status == 1
    import json
    pairs = json.loads((tmp_path / "patil_hale_wing_compare.json").read_text())["eigen"]["pairs"]
    torsion = [p for p in pairs if p["label"] == "torsion"]
    assert len(torsion) == 1 and torsion[0]["flagged"] and 0.015 < torsion[0]["rel_frequency"] < 0.025
    assert not any(p["flagged"] for p in pairs if p["label"] != "torsion")


def test_compare_solves_matrices_only(tmp_path):
    data = fe.exchange("goland", 40)
    for name in ("frequencies_rad_s", "eigenvalues", "mode_shape"):
        data.pop(name)
    path = tmp_path / "mk.mat"
    fe.write(data, path)
    assert main(["compare", str(GOLAND), "--against", str(path), "--elements", "64", "--modes", "4",
                 "--out", str(tmp_path)]) == 0


def test_wrong_version_is_an_input_error(tmp_path):
    path = tmp_path / "bad.mat"
    scipy.io.savemat(str(path), {"format_version": "other-2", "M": np.eye(2)})
    assert main(["compare", str(PATIL), "--against", str(path), "--out", str(tmp_path)]) == 2


def test_docs_document_the_exchange_format():
    text = (ROOT / "docs" / "cross-checking.md").read_text()
    assert markdown_table() in text
    assert all(v.name.isidentifier() and len(v.name) <= 63 for v in VARIABLES)


@pytest.mark.skipif(shutil.which("octave") is None, reason="octave not on PATH")
def test_octave_script(tmp_path):
    export = tmp_path / "export.mat"
    assert main(["export", str(PATIL), "--analysis", "modes", "--to", str(export)]) == 0
    result = tmp_path / "octave.mat"
    subprocess.run(["octave", "--no-gui", "--quiet", "--eval",
                    f"addpath('{ROOT / 'examples' / 'octave'}'); solve_modes('{export}', '{result}', 8)"],
                   check=True, timeout=120)
    assert main(["compare", str(PATIL), "--against", str(result), "--out", str(tmp_path)]) == 0


def equilibrated(A, E, sweeps=20):
    """Row and column scaling of the pencil (A, E) to unit largest entries of |A| + |E| (the
    exported matrices mix 1e9 N/m axial stiffness with massless rotations: unscaled, QZ loses
    0.2 % in frequency on the Goland wing; scaled it agrees with shift-invert to 1e-9)."""
    rows, cols = np.ones(len(A)), np.ones(len(A))
    for _ in range(sweeps):
        B = np.abs(rows[:, None] * A * cols) + np.abs(rows[:, None] * E * cols)
        rows /= np.sqrt(B.max(axis=1))
        B = np.abs(rows[:, None] * A * cols) + np.abs(rows[:, None] * E * cols)
        cols /= np.sqrt(B.max(axis=0))
    return rows[:, None] * A * cols, rows[:, None] * E * cols


def test_flutter_export_holds_the_flutter_point_and_its_neutral_eigenvalue(tmp_path):
    """`mbs-wing export --analysis flutter` of the Goland wing (strip): the exported coupled
    descriptor system (E, A, at the flutter speed) has a neutrally stable eigenvalue at the
    exported flutter frequency, solved here with scipy's QZ on the equilibrated pencil,
    independently of the project's shift-invert solver (measured |Re| / |lambda| 2.5e-9 and a
    relative frequency difference of 2e-9; tolerances 1e-6), and the sweep is there."""
    path = tmp_path / "goland.mat"
    assert main(["export", str(ROOT / "cases" / "goland_wing.toml"), "--analysis", "flutter", "--to", str(path),
                 "--model", "strip"]) == 0
    data = scipy.io.loadmat(path)
    V_f, w_f = float(data["flutter_speed"].squeeze()), float(data["flutter_frequency_rad_s"].squeeze())
    assert float(data["ref_speed"].squeeze()) == pytest.approx(V_f, rel=1e-12)
    lam = sl.eigvals(*equilibrated(data["A"], data["E"]))
    lam = lam[np.isfinite(lam) & (np.abs(lam) < 1e4)]
    j = np.argmin(np.abs(lam - 1j * w_f))
    assert abs(lam[j].real) <= 1e-6 * abs(lam[j])
    assert abs(lam[j].imag - w_f) <= 1e-6 * w_f
    assert data["sweep_speeds"].size > 10 and data["sweep_eigenvalues"].shape[-1] >= 1


SMALL_FLYING_WING = ROOT / "tests" / "data" / "small_flying_wing.toml"


def _free_free_reference(case_path, condition, kind="strip"):
    """The project's own free-free eigen-solution about trim: trim, linearise with the trim
    supports released (FreeFlight.linearise), eigen_ode2 of the structure's (K, M)."""
    from mbs_wing.physics.modes import eigen_ode2
    case = load_case(case_path)
    flight = case.flight_spec()
    ff = case.free_flight(flight.condition(condition, "--condition"), kind=kind)
    trim = ff.trim(flight.trim)
    lin = ff.linearise(trim.state).structure
    w2, _ = eigen_ode2(lin.M, lin.K)
    return np.sort(np.real(w2)), trim


def _check_free_free(data, reference, k):
    """Lowest k eigenvalues of the exported nodal (K, M) (scipy QZ) against the reference. The
    three rigid-body eigenvalues (forward, plunge: zero; pitch: the small stiffness of the trim
    loads) have no relative accuracy (round-off of a pencil whose largest eigenvalue is ~1e13):
    absolute, as a fraction of the largest compared eigenvalue. Returns (rigid, flexible) errors."""
    w2 = pencil(data["K"], data["M"])[:k]
    ref = reference[:k]
    rigid = np.abs(w2[:3] - ref[:3]).max() / np.abs(ref).max()
    flexible = np.max(np.abs(w2[3:] / ref[3:] - 1))
    return rigid, flexible


def test_flight_export_reproduces_the_free_free_modes_about_trim(tmp_path):
    """Small flying wing, strip, condition 'heavy' (`--condition`): the exported nodal (K, M)
    about trim, trim supports released, against eigen_ode2 of the project's own linearisation.
    Measured: flexible modes 1.2e-8 relative (tolerance 1e-6, the issue's), rigid-body modes
    3.5e-13 of the largest of the 15 compared eigenvalues (tolerance 1e-9). The trim values are
    the project's own and the file holds the three rigid-body eigenvalues (free-free: 51 of 54
    DOFs free, the symmetry DOFs of the body node held)."""
    path = tmp_path / "fw.mat"
    assert main(["export", str(SMALL_FLYING_WING), "--analysis", "flight", "--condition", "heavy", "--to", str(path),
                 "--quiet"]) == 0
    data = read(path)
    reference, trim = _free_free_reference(SMALL_FLYING_WING, "heavy")
    rigid, flexible = _check_free_free(data, reference, 15)
    assert rigid < 1e-9 and flexible < 1e-6
    assert data["analysis_type"] == "flight_modes" and data["flight_condition"] == "heavy"
    assert data["aero_model"] == "strip"
    assert data["trim_alpha"] == pytest.approx(trim.alpha, rel=1e-12)
    assert data["trim_thrust"] == pytest.approx(trim.thrust, rel=1e-12)
    # every control surface by name: the case's single flap, on every strip (no flap_range)
    assert list(np.atleast_1d(data["control_names"])) == ["flap"]
    assert data["trim_flap"] == pytest.approx(trim.flap, rel=1e-12)
    assert np.ravel(data["trim_control_deflection"]) == pytest.approx([trim.flap], rel=1e-12)
    assert np.all(np.reshape(data["control_strip_gain"], (1, -1)) == 1.0)
    assert len(data["free_dof"]) == 51 and len(data["fixed_dof"]) == 3
    assert np.all(np.isfinite(data["phugoid_eigenvalue"])) and data["phugoid_eigenvalue"].imag > 0
    # the rigid-body motions are (near) null vectors of the exported K: |K r| / (|K| |r|)
    R = data["rigid_body_modes"][data["free_dof"]]
    assert np.linalg.norm(data["K"] @ R[:, :2]) < 1e-9 * np.linalg.norm(data["K"]) * np.linalg.norm(R[:, :2])


@pytest.mark.slow
def test_flight_export_of_the_flying_wing_case():
    """cases/flying_wing.toml (first flight_modes analysis, first condition, strip; 93 free DOFs):
    same check and tolerances as for the small flying wing. Measured: flexible 1.3e-8 relative,
    rigid-body 2.2e-11 of the largest compared eigenvalue (about 7 s)."""
    path = ROOT / "cases" / "flying_wing.toml"
    case = load_case(path)
    name = next(n for n, s in case.analyses.items() if s["type"] == "flight_modes")
    data = build_exchange(case, name)
    reference, _ = _free_free_reference(path, data["flight_condition"])
    rigid, flexible = _check_free_free(data, reference, 15)
    assert rigid < 1e-9 and flexible < 1e-6


def _check_rebuilt(data):
    """Rebuild (E, A) from the structural M, D, K and the aero blocks by the formula documented in
    format.py (written out here, not mbs_wing's rebuild_coupled) and solve it with QZ on the
    equilibrated pencil. Returns (max matrix difference relative to the largest entry, the
    exported eigenvalues below 500 rad/s, their absolute distances to the rebuilt ones)."""
    M, D, K, G = data["M"], data["D"], data["K"], data["strip_G"]
    Tq, Tv = data["strip_T_q"], data["strip_T_v"]
    a_A, a_B, a_C, a_D, a_E = (data[f"aero_{x}"] for x in "ABCDE")
    dD = a_D - data["aero_D_steady_part"]
    n, na = M.shape[0], a_A.shape[0]
    Z = np.zeros
    E = sl.block_diag(np.eye(n), M - (1 - data["aero_mass_in_M"]) * G @ a_E @ Tv, np.eye(na))
    A = np.block([[Z((n, n)), np.eye(n), Z((n, na))],
                  [-(K + data["aero_K_steady"] - G @ dD @ Tq), -(D + data["aero_D_steady"] - G @ (dD @ Tv + a_E @ Tq)),
                   G @ a_C],
                  [a_B @ Tq, a_B @ Tv, a_A]])
    matrix = max(np.abs(E - data["E"]).max() / np.abs(data["E"]).max(), np.abs(A - data["A"]).max() / np.abs(data["A"]).max())
    lam = sl.eigvals(*equilibrated(A, E))
    lam = lam[np.isfinite(lam) & (np.abs(lam) < 1e8)]
    ours = data["eigenvalues"]
    ours = ours[np.abs(ours) < 500.0]
    return matrix, ours, np.array([np.min(np.abs(lam - v)) for v in ours])


def test_rebuilt_free_flight_system_reproduces_the_coupled_eigenvalues(tmp_path):
    """Small flying wing, strip (quasi-steady: no aerodynamic states; nonlinear steady loads, so
    aero_K_steady / aero_D_steady are used). Measured: matrices 5e-17 (tolerance 1e-12);
    eigenvalues (equilibrated QZ here against the project's shift-invert): short period and
    flexible modes <= 7e-8 relative (tolerance 1e-6, the issue's), the phugoid 4.9e-6 relative
    (tolerance 2e-5: the phugoid is that ill-conditioned in this pencil; shift-invert at another
    shift, s = 1, differs from the project's by 1e-6 too), the neutral translations
    (|lambda| ~ 1e-7) 2e-7 absolute (tolerance 1e-5 1/s)."""
    path = tmp_path / "fw.npz"
    assert main(["export", str(SMALL_FLYING_WING), "--analysis", "flight", "--to", str(path), "--quiet"]) == 0
    data = read(path)
    assert data["aero_input_names"][0] == "w_ref[1]" and data["aero_output_names"][-1] == "M_p[8]"
    assert len(data["aero_input_names"]) == data["strip_T_q"].shape[0] == 16
    matrix, lam, err = _check_rebuilt(data)
    assert matrix < 1e-12
    from mbs_wing.exchange.export import rebuild_coupled       # the package's helper: the same formula
    E, A = rebuild_coupled(data)
    assert np.abs(A - data["A"]).max() <= 1e-12 * np.abs(data["A"]).max() and np.abs(E - data["E"]).max() <= 1e-12
    neutral = np.abs(lam) < 1e-3
    phugoid = np.isclose(lam, data["phugoid_eigenvalue"])
    # the neutral translations (forward position, altitude): a double zero, computed as two real roots or as a conjugate pair at
    # round-off, of which the list (Im >= 0) holds one
    assert neutral.sum() in (1, 2) and phugoid.sum() == 1
    assert np.all(err[neutral] < 1e-5)
    assert err[phugoid][0] / abs(data["phugoid_eigenvalue"]) < 2e-5
    rest = ~neutral & ~phugoid
    assert rest.sum() >= 5 and np.all(err[rest] / np.abs(lam[rest]) < 1e-6)


def test_rebuilt_flutter_system_with_aerodynamic_states(tmp_path):
    """Patil wing, strip with its 48 aerodynamic lag states, about the static aeroelastic state at
    30 m/s, written to .mat and read back. Measured: matrices 0 (tolerance 1e-12), eigenvalues
    2e-8 relative (tolerance 1e-6)."""
    from dataclasses import replace
    from mbs_wing.exchange.export import aero_data, structure_data
    from mbs_wing.physics.aeroelastic import linearise_coupled, static_aeroelastic
    case = load_case(PATIL)
    cp = case.coupling("strip")
    cp.set_flow(replace(cp.flow, speed=30.0))
    state = static_aeroelastic(cp).state
    system = linearise_coupled(cp, state)
    basis = nodal_basis(cp.model, system.structure.free)
    data = {**structure_data(cp.model, system.structure, basis, 8), **coupled_data(system, basis),
            **aero_data(cp, system, basis, state), "free_dof": basis.free}   # rows of M, K in mode_shape
    data = read(write(data, tmp_path / "p.mat"))
    assert data["aero_A"].shape == (48, 48) and data["aero_B"].shape == (48, 16)
    matrix, lam, err = _check_rebuilt(data)
    assert matrix < 1e-12 and np.all(err / np.abs(lam) < 1e-6)


SU = ROOT / "cases" / "su_cantilever.toml"


def test_static_difference_along_the_span(tmp_path):
    """A bespoke static shape 2 % larger than ours: the difference along the span is 0.02 |u_ours|
    node by node (closed form; measured 1e-16 relative, tolerance 1e-12), flagged at the default
    tolerance, with its figure. On a twice finer mesh the comparison is on that mesh's 17 nodes
    (ours interpolated along the arc length)."""
    case = load_case(SU)
    theirs = build_exchange(case, "static")
    theirs["ref_displacement"] = 1.02 * theirs["ref_displacement"]
    path = write(theirs, tmp_path / "static.npz")
    assert main(["compare", str(SU), "--against", str(path), "--out", str(tmp_path)]) == 1
    import json
    static = json.loads((tmp_path / "su_cantilever_compare.json").read_text())["static"]
    along = static["difference_along_span"]
    expected = 0.02 * np.array(along["displacement_ours"])
    assert np.max(np.abs(np.array(along["difference"]) - expected)) <= 1e-12 * expected.max()
    assert static["flagged"] and static["rel_max_difference"] == pytest.approx(0.02, rel=1e-12)
    assert (tmp_path / "su_cantilever_compare_static.png").exists()
    from mbs_wing.exchange.compare import compare_data
    fine = build_exchange(case, "static", elements=16)
    along = compare_data(build_exchange(case, "static"), fine)["static"]["difference_along_span"]
    assert len(along["arc_length"]) == 17 and along["arc_length"] == pytest.approx(list(fine["node_arc_length"]))


def test_min_mac_follows_the_tolerance():
    """Without --min-mac the MAC threshold is 1 - 2 tolerance (0.99 at the default 0.005)."""
    from mbs_wing.exchange.compare import compare_data
    path = Path(__import__("tempfile").mkdtemp()) / "g.npz"
    fe.write(fe.exchange("goland", 8), path)     # file layout already (1-based indices)
    data = read(path)
    assert compare_data(data, data)["min_mac"] == pytest.approx(0.99)
    assert compare_data(data, data, tolerance=0.05)["min_mac"] == pytest.approx(0.9)
    assert compare_data(data, data, tolerance=0.05, min_mac=0.999)["min_mac"] == 0.999


def _coupled(lam, share=None, speeds=None, sweep=None, labels=None):
    n_dof = 12
    X = np.zeros((n_dof, len(lam)), dtype=complex)
    for j in range(len(lam)):
        X[6 + j % 6, j] = 1.0
    data = dict(format_version=VERSION, node_arc_length=np.array([0.0, 1.0]), node_member=np.array([0, 0]),
                eigenvalues=np.asarray(lam, dtype=complex), mode_shape=X)
    if share is not None:
        data["eigen_structural_share"] = np.asarray(share, float)
    if speeds is not None:
        data.update(sweep_speeds=np.asarray(speeds, float), sweep_eigenvalues=np.asarray(sweep), sweep_labels=labels)
    return data


def test_coupled_matching_uses_structural_eigenvalues_only():
    """Ours: two structural eigenvalues and an aerodynamic-state one (share 0.02) in between;
    theirs: the structural two. The lag eigenvalue is left out, ours keep their file indices, and
    rel_damping is the damping-ratio difference: zeta = -Re/|lambda|, closed form here."""
    from mbs_wing.exchange.compare import compare_data
    ours = _coupled([-0.1 + 10j, -5 + 10.5j, -0.2 + 30j], share=[1.0, 0.02, 0.98])
    ours["mode_shape"][:, 1] = ours["mode_shape"][:, 0]      # the lag state looks like mode 1
    theirs = _coupled([-0.1 + 10j, -0.26 + 30j])
    theirs["mode_shape"][:, 1] = ours["mode_shape"][:, 2]
    eigen = compare_data(ours, theirs)["eigen"]
    assert [(p["ours"], p["theirs"]) for p in eigen["pairs"]] == [(1, 1), (3, 2)]
    assert eigen["structural_only"]
    zeta = lambda l: -l.real / abs(l)
    assert eigen["pairs"][1]["rel_damping"] == pytest.approx(zeta(-0.26 + 30j) - zeta(-0.2 + 30j), rel=1e-12)
    assert eigen["pairs"][1]["flagged"] is False            # 2e-3 of critical damping < 0.005


def test_sweeps_compared_speed_by_speed():
    """Theirs at every other of our speeds, branches in the other order (matched by label),
    eigenvalues 0.3 % larger: sweep.max_rel_difference = 0.003 (closed form, to 1e-12), flagged at
    tolerance 0.002, not at 0.005; speeds only one side has are ignored."""
    from mbs_wing.exchange.compare import compare_data
    speeds = np.array([10.0, 20.0, 30.0, 40.0])
    L = np.array([[-1 + 10j, -2 + 30j], [-1.5 + 11j, -2.5 + 29j], [-2 + 12j, -3 + 28j], [-2.5 + 13j, -3.5 + 27j]])
    ours = _coupled([-1 + 10j], speeds=speeds, sweep=L, labels=["flap", "torsion"])
    theirs = _coupled([-1 + 10j], speeds=[20.0, 40.0, 45.0], sweep=1.003 * np.vstack([L[[1, 3], ::-1], L[[3], ::-1]]),
                      labels=["torsion", "flap"])
    sweep = compare_data(ours, theirs, tolerance=0.002)["sweep"]
    assert sweep["common_speeds"] == [20.0, 40.0]
    assert sweep["max_rel_difference"] == pytest.approx(0.003, rel=1e-9) and sweep["flagged"]
    assert [b["theirs"] for b in sweep["branches"]] == [2, 1]
    assert not compare_data(ours, theirs, tolerance=0.005)["sweep"]["flagged"]


# ---------------------------------------------------------------------- time histories
SU = ROOT / "cases" / "su_cantilever.toml"


def test_response_export_reproduces_the_analysis_tip_history(tmp_path):
    """The exported tip history of the Su cantilever's dynamic_undeformed run, in the root section
    frame, against the analysis' own tip_flatwise.nonlinear (pipeline.run_case): the same
    simulation, so round-off (measured 0)."""
    from mbs_wing.pipeline import run_case
    case = load_case(SU)
    results, _ = run_case(case, tmp_path, only=["dynamic_undeformed"])
    own = results["dynamic_undeformed"]
    path = tmp_path / "su.mat"
    assert main(["export", str(SU), "--analysis", "dynamic_undeformed", "--to", str(path), "--quiet"]) == 0
    data = read(path)
    C0 = data["node_frame"][int(data["time_root_node"])]
    tip = data["time_node_displacement"][:, int(data["time_tip_node"])] @ C0     # (C0^T u)^T
    assert np.allclose(data["time"], own["t"], rtol=0, atol=1e-12)
    flat = np.asarray(own["tip_flatwise"]["nonlinear"])
    assert np.max(np.abs(tip[:, 2] - flat)) <= 1e-12 * np.abs(flat).max()
    assert np.max(np.abs(tip - np.asarray(own["tip_displacement"]))) <= 1e-12 * np.abs(flat).max()
    # the names and shapes of the .mat as scipy loads it
    mat = scipy.io.loadmat(str(path))
    k, n = len(own["t"]), 9
    for name, shape in (("time", (k, 1)), ("time_node_displacement", (k, n, 3)), ("time_node_rotation", (k, n, 3)),
                        ("time_root_force", (k, 3)), ("time_root_moment", (k, 3)), ("time_tip_node", (1, 1))):
        assert mat[name].shape == shape, name
    assert mat["time_tip_node"][0, 0] == 9 and mat["time_root_node"][0, 0] == 1      # 1-based
    assert str(mat["analysis_type"][0]) == "dynamic"


def test_root_reaction_balances_a_quasi_static_tip_load(tmp_path):
    """A tip load ramped smoothly to P = 10 N z_G over 1 s (first flap period 0.08 s): at the end
    the clamp's force on the wing is -P and its moment about the root -(r_tip - r_root) x P with
    the deformed tip position (measured 3e-6 and 3e-6 relative: the remaining inertia)."""
    text = SU.read_text().split("[[references]]")[0] + (
        '\n[analyses.slow]\ntype = "dynamic"\nloads = { tip = "10*0.5*(1-cos(3.141592653589793*t))" }\n'
        't_end = 1.0\nstep_size = 2.0e-3\n')
    path = tmp_path / "slow.toml"
    path.write_text(text)
    data = build_exchange(load_case(path), "slow")
    P = np.array([0.0, 0.0, 10.0])
    assert np.linalg.norm(data["time_root_force"][-1] + P) < 1e-4 * 10.0
    r = data["node_position"] + data["time_node_displacement"][-1]
    tip, root = int(data["time_tip_node"]), int(data["time_root_node"])
    M = -np.cross(r[tip] - r[root], P)
    assert np.linalg.norm(data["time_root_moment"][-1] - M) < 1e-4 * np.linalg.norm(M)
    assert np.allclose(data["time_root_force"][0], 0.0, atol=1e-12)
    # rotation vectors: the tip section pitches (about -y_G for a +z_G tip deflection) by the slope angle
    assert data["time_node_rotation"][-1, tip, 1] < -0.05


def test_time_histories_compared(tmp_path):
    """Export against itself: nrmse 0, within tolerance. Their history scaled by 1.05 and on a
    coarser mesh in time and space (every other node, every other step): nrmse of |u| 5 %
    (to the interpolation error), flagged, exit status 1."""
    import json
    path = tmp_path / "su.npz"
    assert main(["export", str(SU), "--analysis", "dynamic_undeformed", "--to", str(path), "--quiet"]) == 0
    assert main(["compare", str(SU), "--against", str(path), "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "su_cantilever_compare.json").read_text())
    assert report["time"]["nrmse"] == [0.0, 0.0, 0.0] and report["time"]["max_difference"] == 0
    assert (tmp_path / "su_cantilever_compare_time.png").exists()
    data = read(path)
    keep = np.arange(0, len(data["node_arc_length"]), 2)
    theirs = {"time": data["time"][::2], "time_node_displacement": 1.05 * data["time_node_displacement"][::2][:, keep],
              "node_arc_length": data["node_arc_length"][keep], "analysis": "dynamic_undeformed"}
    scaled = tmp_path / "scaled.mat"
    write(theirs, scaled)
    assert main(["compare", str(SU), "--against", str(scaled), "--out", str(tmp_path), "--tolerance", "0.01"]) == 1
    t = json.loads((tmp_path / "su_cantilever_compare.json").read_text())["time"]
    assert t["flagged"] and abs(t["nrmse_norm"] - 0.05) < 2e-3 and abs(t["nrmse"][2] - 0.05) < 2e-3
    assert t["max_difference"] > 0
    # the same nodes without node_arc_length (a bespoke file on our mesh): exactly 5 %
    write({"time": data["time"], "time_node_displacement": 1.05 * data["time_node_displacement"]}, scaled)
    assert main(["compare", str(SU), "--against", str(scaled), "--analysis", "dynamic_undeformed",
                 "--out", str(tmp_path), "--tolerance", "0.01"]) == 1
    t = json.loads((tmp_path / "su_cantilever_compare.json").read_text())["time"]
    assert abs(t["nrmse_norm"] - 0.05) < 1e-12


@pytest.mark.slow
def test_gust_response_export_reproduces_the_analysis_tip_history(tmp_path):
    """`mbs-wing export --analysis gust_response` (Patil wing, 1-cos gust): the exported tip
    displacement history along z_G (the undeformed tip normal of this flat wing) is the
    analysis' own nonlinear `tip_deflection` (same run: measured difference 0; tolerance 1e-9 of
    its range), the nodal displacements are zero at the clamp, and the coupled system is there."""
    from mbs_wing.pipeline import run_case
    case = load_case(ROOT / "cases" / "patil_hale_wing.toml")
    results, _ = run_case(case, tmp_path / "run", only=["gust_response"])
    ours = np.asarray(results["gust_response"]["strip"]["nonlinear"]["tip_deflection"])
    path = tmp_path / "gust.mat"
    assert main(["export", str(ROOT / "cases" / "patil_hale_wing.toml"), "--analysis", "gust_response",
                 "--to", str(path)]) == 0
    data = scipy.io.loadmat(path)
    tip = int(np.ravel(data["time_tip_node"])[0]) - 1            # 1-based in the .mat
    root = int(np.ravel(data["time_root_node"])[0]) - 1
    history = data["time_node_displacement"][:, tip, 2]
    assert history.shape == ours.shape
    assert np.abs(history - ours).max() <= 1e-9 * np.ptp(ours)
    assert np.abs(data["time_node_displacement"][:, root]).max() < 1e-12
    assert data["A"].shape == data["E"].shape and data["A"].shape[0] > 2 * data["M"].shape[0]


def test_vlm_flutter_export_holds_the_panel_geometry(tmp_path):
    """A VLM flutter export carries the lattice: the Patil wing's panels (8 chordwise x 2 spanwise
    per element, the flutter analysis' 16 elements) cover its planform, 16 m x 1 m = 16 m^2 (closed form; measured to round-off,
    tolerance 1e-9), every collocation point lies inside its panel's quadrilateral (at 3/4 of
    its chord, mid-span of its ring: checked against the corners), and the strips are 1-based in the file."""
    path = tmp_path / "patil_vlm.mat"
    assert main(["export", str(ROOT / "cases" / "patil_hale_wing.toml"), "--analysis", "flutter", "--to", str(path),
                 "--model", "vlm"]) == 0
    data = scipy.io.loadmat(path)
    corners, colloc = data["panel_corners"], data["panel_collocation"]
    assert corners.shape == (256, 4, 3) and colloc.shape == (256, 3)
    assert data["panel_area"].sum() == pytest.approx(16.0, rel=1e-9)
    # mid-span of each panel, at the free tip (y = 16 m) mid-span of its vortex ring, which the
    # quarter-panel tip inset narrows to 3/4 of the panel (aero.lattice, tip_inset = 0.25)
    s = np.where(np.isclose(corners[:, :, 1].max(axis=1), 16.0), 0.375, 0.5)[:, None]
    leading = corners[:, 0] + s * (corners[:, 1] - corners[:, 0])
    trailing = corners[:, 3] + s * (corners[:, 2] - corners[:, 3])
    np.testing.assert_allclose(colloc, leading + 0.75 * (trailing - leading), atol=1e-9)
    strips = np.ravel(data["panel_strip"])
    assert strips.min() == 1 and strips.max() == 16
