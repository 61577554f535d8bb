"""The project's side of SHARPy's HALE aircraft: trim and flight-dynamic eigenvalues of
cases/hale_aircraft.toml with the vortex lattice, beside SHARPy's (results/hale_aircraft*.json,
written by hale_aircraft.py).

    PYTHONPATH=$PWD python benchmarks/peers/hale_project.py [--variants sharpy_mesh case_mesh ...]
        [--out benchmarks/peers/results]

Each variant trims the flexible aircraft (angle of attack, elevator, thrust: FreeFlight.trim with
the nonlinear steady lattice on the deformed shape), linearises it about the trim with the
unsteady lattice (FreeFlight.linearise) and labels its roots twice:
- as SHARPy's script does (hale_aircraft.identify on hale_aircraft.describe of each root's
  rigid-body states: the body node's velocity, angular velocity and rotation angles in the model
  frame, which is SHARPy's A frame at trim since free flight turns the flow, not the aircraft),
  so that the same roots are compared;
- by the project's own kinetic-energy shares (FreeFlight.flight_modes, JSON `project_labels`).

Variants: 'sharpy_mesh' (the [aero] member at 6 elements: SHARPy's 33 nodes, its lattice, 8 + 8
spanwise panels on the wing, 4 on each tail-plane half and the fin), 'case_mesh' (the case's
24 + 8 elements per wing half, the lattice 4 x finer spanwise: far costlier, not run
for the docs), 'sharpy_mesh_long_wake' (as
'sharpy_mesh' with a 100-chord wake, trim and linearisation), 'sharpy_mesh_M8' (8 chordwise
panels, as SHARPy's --chordwise 8 run), 'sharpy_mesh_stiff' (every stiffness x 1e4: the rigid limit, beside
SHARPy's at x 1e4, results/hale_aircraft_stiffness10000.json, and the classical rigid model of
hale_rigid_model.py, results/hale_aircraft_rigid_model.json; 'sharpy_mesh_stiff1e2' at x 100, any
factor so; a '_qs' tail: linearised quasi-steady, CoupledLinearSystem.quasi_steady, the classical
model's aerodynamics; 'sharpy_mesh_qs' the flexible aircraft so), 'sharpy_mesh_wing_flexible' (fuselage, fin and tail plane rigid members,
`rigid = true`: only the wing and its tips flexible), 'sharpy_mesh_wingx2' (the wing's section
stiffness x 2, any factor so: the other members as the case).
'sharpy_mesh_truncation' (as 'sharpy_mesh', and the coupled system projected on the six rigid-body
motions and the k slowest elastic modes at trim, k = 0 ... all, with and without wake states:
truncation_sweep, JSON `modal_truncation`; beside hale_aircraft.py --modal-projection; and the
structure at trim beside SHARPy's Modal at trim paired by MAC, structure_beside_sharpy).
Each variant also gives the roots of the aircraft frozen in its trimmed shape (frozen_shape_roots:
the rigid body with the deformed shape's quasi-steady aerodynamics).
Writes <out>/hale_project.json (every variant, wall times, SHARPy's numbers beside them).
"""
import argparse
import copy
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path[:0] = [str(HERE), str(ROOT)]

import hale_aircraft as sharpy_side  # noqa: E402  (its identification: pure numpy)
from mbs_wing.physics.modes import tait_bryan_xyz_rate_matrix  # noqa: E402
from mbs_wing.pipeline import load_case  # noqa: E402

CASE = ROOT / "cases" / "hale_aircraft.toml"
SHARPY = HERE / "results" / "hale_aircraft.json"
SHARPY_X2 = HERE / "results" / "hale_aircraft_x2_M4_w20.json"
SHARPY_M8 = HERE / "results" / "hale_aircraft_x1_M8_w40.json"
#: SHARPy's Modal M, K at trim (and K without the applied loads' follower stiffness), nodes and DOF
#: map: hale_aircraft.py --modal-projection ... [--no-load-stiffness] work folder's modal_at_trim.npz
#: and modal_without_loads.npz
SHARPY_MODAL_AT_TRIM = HERE / "data" / "hale_sharpy_modal_at_trim.npz"
MODE_NAMES = ("phugoid", "short_period", "roll", "spiral", "dutch_roll")
#: element count of the [aero] member (right_wing) giving SHARPy's 33 nodes (6 node intervals of 2 m)
SHARPY_ELEMENTS = 6
#: stiffness factor of the stiffened variant (SHARPy's rigid limit is x 1e4; see the module docstring)
STIFF_FACTOR = 1e4
#: members made rigid (`rigid = true`) in the 'sharpy_mesh_wing_flexible' variant: only the wing flexible
RIGID_IN_WING_FLEXIBLE = ("fuselage", "fin", "right_tail", "left_tail")
#: the neutral roots (positions, heading) are zero analytically; the finite-difference Jacobians of
#: the rebuilt lattice leave them below this: the heading root at -0.0043 rad/s (4 chordwise panels)
#: or -0.0021 +- 0.0010i (8), a pure heading change (no sideslip, rates below 1e-2 of it): SHARPy's
#: exact zero, which its script leaves out
NEUTRAL_RAD_S = 0.01
C_REF, B_HALF = 1.0, 15.758770483143634   # SHARPy's script: chord_main, the right wing tip's y


def stiffness_factor(name):
    """Stiffness factor of a variant: 'sharpy_mesh_stiff' STIFF_FACTOR, 'sharpy_mesh_stiff1e2' 1e2
    (a '_qs' tail: the same, quasi-steady), otherwise None (the flexible aircraft)."""
    if "_stiff" not in name:
        return None
    tail = name.split("_stiff", 1)[1].removesuffix("_qs")
    return float(tail) if tail else STIFF_FACTOR


def variant_case(name):
    """(case, elements of the [aero] member or None) of a variant."""
    case = load_case(CASE)
    if name == "case_mesh":
        return case, None
    if name == "sharpy_mesh_long_wake":
        case = copy.copy(case)
        case.data = copy.deepcopy(case.data)
        case.data["aero"]["vlm"]["wake_length_chords"] = 100.0
    elif name == "sharpy_mesh_M8":
        case = copy.copy(case)
        case.data = copy.deepcopy(case.data)
        case.data["aero"]["vlm"]["n_chordwise"] = 8
    elif name == "sharpy_mesh_wing_flexible":
        case = copy.copy(case)
        case.data = copy.deepcopy(case.data)
        for member in RIGID_IN_WING_FLEXIBLE:
            case.data["members"][member]["rigid"] = True
    elif name.startswith("sharpy_mesh_wingx"):
        case = copy.copy(case)
        case.data = copy.deepcopy(case.data)
        wing = case.data["sections"]["wing"]
        for key in ("EA", "GA_chord", "GA_flat", "GJ", "EI_flat", "EI_chord"):
            wing[key] *= float(name.removeprefix("sharpy_mesh_wingx"))
    elif name not in ("sharpy_mesh", "sharpy_mesh_qs", "sharpy_mesh_truncation") and not name.startswith("sharpy_mesh_stiff"):
        raise SystemExit(f"unknown variant {name!r}")
    return case, SHARPY_ELEMENTS


def rigid_vector(ff, system, vector):
    """(u, v, w, p, q, r, phi, theta, psi) (9,) complex of an eigenvector of the free-flight
    system in the body frame A (SHARPy's; the model frame G at trim): the body node's velocity
    relative to the air, angular velocity and rotation angles, small perturbations about trim. The
    model flies at rest in a moving air (flow velocity V_air in G), so the body's velocity through
    the air is V0 = -V_air, and in the rotated body frame dV_A = dv_G - dtheta x V0."""
    model = ff.model
    n = system.n_q
    q = system.structure.expand(vector[:n])
    q_t = system.structure.expand(vector[n:2 * n])
    idx = model.node_coordinate_indices(model.body_node)
    import exudyn as exu
    angles = np.asarray(model.mbs.GetNodeParameter(model.body_node, "referenceCoordinates"))[3:] \
        + np.asarray(model.mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))[idx[3:]]
    rate = tait_bryan_xyz_rate_matrix(angles)
    rotation = rate @ q[idx[3:]]           # small rotation vector of the body, G
    V0 = -np.asarray(ff.coupling.flow.velocity_G, float)
    return np.concatenate([q_t[idx[:3]] - np.cross(rotation, V0), rate @ q_t[idx[3:]], rotation]), np.linalg.norm(q_t)


def roots(ff, system, cutoff_rad_s=20.0):
    """Roots below cutoff_rad_s (Im >= 0) with hale_aircraft.describe's rigid-body content, solved
    in exact rigid-body / elastic coordinates (FreeFlight._eigen: at stiffness x 1e4 the nodal
    coordinates leave the neutral heading and translations at spurious roots of 0.01 - 0.05 1/s)."""
    lam, Z = ff._eigen(system, ff.rigid_body_modes(system))
    out = []
    for k in np.flatnonzero((np.abs(lam.imag) < cutoff_rad_s) & (np.abs(lam.real) < cutoff_rad_s)
                            & (lam.imag >= -1e-9)):
        rig, velocity_norm = rigid_vector(ff, system, Z[:, k])
        d = sharpy_side.describe(lam[k], rig, 10.0, C_REF, B_HALF, Z[:, k], {})
        # rigid share of the structural velocity (SHARPy's: of its whole state vector)
        d["rigid_participation"] = float(np.linalg.norm(rig[:6]) / max(velocity_norm, 1e-300))
        out.append(d)
    return out


def frozen_shape_roots(ff, system):
    """Roots (Im >= 0, |lambda| > 1e-3, slowest first) of the aircraft frozen in its trimmed shape:
    the quasi-steady linearisation (structure, steady loads) projected on the six rigid-body
    motions of that shape (FreeFlight.rigid_body_modes), no elastic freedom; beside the full
    system it separates what the static deformation does to the flight modes from what the elastic
    motion does."""
    R = ff.rigid_body_modes(system)
    s = system.structure
    M, K, D = (R.T @ X @ R for X in (s.M, s.K + system.K_steady, s.D + system.D_steady))
    n = system.n_q
    columns = ff.rigid_position_columns(system.quasi_steady())
    if columns is not None:        # the exact rigid-body columns (FreeFlight._eigen)
        K = -R.T @ columns[n:2 * n]
    K[:, [0, 1, 3]] = 0.0          # the translations: no force depends on the position
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    lam = sorted(lam[(lam.imag >= -1e-12) & (np.abs(lam) > 1e-3)], key=abs)
    return [[float(z.real), float(z.imag)] for z in lam]


def structural_modes_at_trim(ff, system, R=None):
    """(omega (m,), Phi (n_free, m)) the elastic modes of the structure about the trimmed shape,
    no aerodynamics: the structural tangent system.structure.K (internal forces' geometric
    stiffness, the weight's and the steady loads' follower stiffness as linearise_structure holds
    them) and mass M on the mass-orthogonal complement of the rigid-body motions R, slowest first
    (omega = sqrt of the eigenvalue's real part, signed: negative for a divergent one)."""
    import scipy.linalg as sl
    s = system.structure
    R = ff.rigid_body_modes(system) if R is None else R
    N = sl.null_space(R.T @ s.M)
    mu, V = sl.eig(N.T @ s.K @ N, N.T @ s.M @ N)
    order = np.argsort(mu.real)
    mu, V = mu[order].real, V[:, order].real
    return np.sign(mu) * np.sqrt(np.abs(mu)), N @ V


def truncated_roots(ff, system, n_elastic, wake=True, cutoff_rad_s=20.0):
    """Roots (as `roots`) of the coupled system projected (Galerkin) on the six rigid-body motions
    of the trimmed shape and its n_elastic slowest elastic modes at trim (structural_modes_at_trim),
    None: the whole structure. wake=False: the quasi-steady system (CoupledLinearSystem.quasi_steady:
    no aerodynamic states); with n_elastic = 0 that is frozen_shape_roots. SHARPy's counterpart:
    hale_aircraft.py --modal-projection (its 9 rigid-body DOFs and n_elastic modes of Modal)."""
    import scipy.linalg as sl
    sys_ = system if wake else system.quasi_steady()
    R = ff.rigid_body_modes(sys_)
    n = sys_.n_q
    if n_elastic is None:
        T = np.hstack([R, sl.null_space(R.T @ sys_.structure.M)])
    else:
        T = np.hstack([R, structural_modes_at_trim(ff, sys_, R)[1][:, :n_elastic]])
    na = sys_.A.shape[0] - 2 * n
    W = sl.block_diag(T, T, np.eye(na))
    A, E = sys_.in_coordinates(T, ff.rigid_motion_ids)
    A[:, [0, 1, 3]] = 0.0           # the translations: no force depends on the position (FreeFlight._eigen)
    lam, Z = sl.eig(A, E)
    finite = np.isfinite(lam)
    lam, Z = lam[finite], W @ Z[:, finite]
    out = []
    for k in np.flatnonzero((np.abs(lam.imag) < cutoff_rad_s) & (np.abs(lam.real) < cutoff_rad_s)
                            & (lam.imag >= -1e-9) & (np.abs(lam) > NEUTRAL_RAD_S)):
        rig, velocity_norm = rigid_vector(ff, sys_, Z[:, k])
        d = sharpy_side.describe(lam[k], rig, 10.0, C_REF, B_HALF, Z[:, k], {})
        d["rigid_participation"] = float(np.linalg.norm(rig[:6]) / max(velocity_norm, 1e-300))
        out.append(d)
    return out


def truncation_sweep(ff, system, counts=(0, 2, 4, 6, 8, 12, 16, 24, None)):
    """truncated_roots for each elastic mode count, with and without wake states: the labelled
    roots (identify) of each, and the elastic frequencies at trim of the basis."""
    omega, _ = structural_modes_at_trim(ff, system)
    strip = lambda m: {k: v for k, v in m.items() if not k.startswith("_")}  # noqa: E731
    out = {"elastic_modes_at_trim_rad_s": [float(w) for w in omega[:30]], "sweep": {}}
    for k in counts:
        entry = {}
        for tag, wake in (("wake", True), ("quasi_steady", False)):
            labels, _ = identify(truncated_roots(ff, system, k, wake))
            entry[tag] = {m: [strip(v)["real"], strip(v)["imag"]] for m, v in labels.items()}
        out["sweep"]["all" if k is None else str(k)] = entry
    return out


def _deformation_translations(u, r):
    """u (N, 3, m) nodal translations of m modes at positions r (N, 3) with their least-squares
    rigid-body part (a + b x (r - r_mean)) removed, flattened to (3 N, m): the shape of the
    elastic deformation alone, independent of how a code moves its reference frame."""
    d = r - r.mean(axis=0)
    basis = np.zeros((r.shape[0], 3, 6))
    basis[:, :, :3] = np.eye(3)
    for j in range(3):
        basis[:, :, 3 + j] = np.cross(np.eye(3)[j], d)
    B = basis.reshape(-1, 6)
    U = u.reshape(-1, u.shape[-1])
    return U - B @ np.linalg.lstsq(B, U, rcond=None)[0]


def sharpy_elastic_modes(M, K, vdof, pos, n_modes=12):
    """SHARPy's free-free modes from Modal's M, K (its num_dof + 10 rigid-body DOFs: the
    eigenvectors of M^-1 K as Modal solves them): (omega (m,), rigid-free nodal translations
    (3 N, m)) of its n_modes slowest elastic ones (omega > 0.3 rad/s); node 0 (the A frame's
    origin, no DOFs) moves with the frame only."""
    mu, V = np.linalg.eig(np.linalg.solve(M, K))
    omega = np.sqrt(np.abs(mu.real)) * np.sign(mu.real)
    order = [k for k in np.argsort(np.abs(omega)) if abs(omega[k]) > 0.3][:n_modes]
    u = np.zeros((pos.shape[0], 3, len(order)))
    for node in range(pos.shape[0]):
        if vdof[node] >= 0:
            u[node] = V[6 * vdof[node]:6 * vdof[node] + 3][:, order].real
    return omega[order].real, _deformation_translations(u, pos)


def structure_beside_sharpy(ff, system, sharpy_matrices, n_modes=12, include_loads=True):
    """The project's elastic modes at trim (structural_modes_at_trim; include_loads=False: the
    structure linearised about the trimmed state without the applied loads' Jacobian) beside
    SHARPy's Modal at trim, paired by MAC on the rigid-free nodal translations at the same 33
    nodes (matched by undeformed position in SHARPy's A frame, which is the project's model
    frame). sharpy_matrices: {name: (M, K)} with vdof, positions from modal_at_trim.npz."""
    from mbs_wing.physics.linear import linearise_structure
    model = ff.model
    sys_ = system
    if not include_loads:
        from dataclasses import replace as _replace
        ff.supports_active(False)
        try:
            sys_ = _replace(system, structure=linearise_structure(model, include_loads=False))
        finally:
            ff.supports_active(True)
    omega, Phi = structural_modes_at_trim(ff, sys_)
    omega, Phi = omega[:n_modes + 3], sys_.structure.expand(Phi[:, :n_modes + 3])
    data = sharpy_matrices["_geometry"]
    pos0, pos, vdof = data["pos_ini"], data["pos"], data["vdof"]
    nodes = list({int(n): n for h in model.members.values() for n in h.nodes}.values())
    ref = np.array([np.asarray(model.mbs.GetNodeParameter(n, "referenceCoordinates"))[:3] for n in nodes])
    match = [nodes[int(np.argmin(np.linalg.norm(ref - p, axis=1)))] for p in pos0]
    miss = max(float(np.min(np.linalg.norm(ref - p, axis=1))) for p in pos0)
    u = np.stack([Phi[model.node_coordinate_indices(n)[:3]] for n in match])
    project = _deformation_translations(u, pos)
    out = {"node_match_max_distance_m": miss, "project_rad_s": [float(w) for w in omega],
           "project_include_loads": include_loads, "sharpy": {}}
    for name, matrices in sharpy_matrices.items():
        if name.startswith("_"):
            continue
        M, K = matrices
        w_s, shapes = sharpy_elastic_modes(M, K, vdof, pos, n_modes)
        mac = (np.abs(shapes.T @ project) ** 2
               / np.outer(np.einsum("ij,ij->j", shapes, shapes), np.einsum("ij,ij->j", project, project)))
        pairs = []
        for i in range(len(w_s)):
            j = int(np.argmax(mac[i]))
            pairs.append({"sharpy_rad_s": float(w_s[i]), "project_rad_s": float(omega[j]), "project_index": j,
                          "mac": float(mac[i, j]), "project_over_sharpy_minus_1": float(omega[j] / w_s[i] - 1)})
        out["sharpy"][name] = {"rad_s": [float(w) for w in w_s], "pairs": pairs, "mac": mac.tolist()}
    return out


def identify(found):
    """hale_aircraft.identify's labels and candidates, the roll being the slowest real lateral
    root led by p: SHARPy's script picks the p-led root of the largest rigid share of its whole
    state vector, which in SHARPy's results is that same root (-3.04 rad/s, the next ones -7.2 and
    -9.2); this system's state vector (balanced wake states) gives no comparable share."""
    labels, candidates = sharpy_side.identify(found)
    c = lambda m, *keys: max(m["content_scaled"][k] for k in keys)   # noqa: E731
    rolling = sorted([m for m in found if m["lateral_share"] >= m["longitudinal_share"] and abs(m["imag"]) <= 1e-6
                      and c(m, "p b/2U") >= c(m, "r b/2U", "v/U")], key=lambda m: m["wn_rad_s"])[:4]
    if rolling:
        labels["roll"] = rolling[0]
        candidates["roll"] = rolling
    return labels, candidates


def run_variant(name):
    case, elements = variant_case(name)
    flight = case.flight_spec()
    t0 = time.perf_counter()
    ff = case.free_flight(flight.conditions[0], stiffness_factor(name), "vlm", elements=elements)
    trim = ff.trim(flight.trim)
    t_trim = time.perf_counter() - t0
    system = ff.linearise(trim.state)
    frozen = frozen_shape_roots(ff, system)
    sweep = truncation_sweep(ff, system) if name == "sharpy_mesh_truncation" else None
    if sweep and SHARPY_MODAL_AT_TRIM.exists():
        d = np.load(SHARPY_MODAL_AT_TRIM)
        sweep["structure_beside_sharpy"] = structure_beside_sharpy(ff, system, {
            "_geometry": {k: d[k] for k in ("pos_ini", "pos", "vdof")}, "modal_at_trim": (d["M"], d["K"]),
            "modal_at_trim_without_applied_loads": (d["M"], d["K_without_applied_loads"])})
    if name.endswith("_qs"):
        system = system.quasi_steady()
    t_lin = time.perf_counter() - t0
    found = [m for m in roots(ff, system) if m["wn_rad_s"] > NEUTRAL_RAD_S]
    labels, candidates = identify(found)
    _, phugoid, short = ff.flight_modes(system, reference_length=ff.coupling.reference_length, max_frequency=50.0)
    own = {"phugoid": phugoid, "short_period": short, **ff.lateral_modes}
    strip = lambda m: {k: v for k, v in m.items() if not k.startswith("_")}  # noqa: E731
    return {"elements_aero_member": elements or case.member_elements(case.data["aero"]["member"]),
            "wake_length_chords": case.data["aero"]["vlm"]["wake_length_chords"],
            "trim": {"alpha_deg": float(np.degrees(trim.alpha)), "thrust_N": float(trim.thrust),
                     **{f"{k}_deg": float(np.degrees(v)) for k, v in trim.controls.items()},
                     "iterations": trim.iterations},
            "tip_deflections_m": {k: float(v) for k, v in trim.tip_deflection.items()},
            "frozen_shape_roots_quasi_steady": frozen,
            **({"modal_truncation": sweep} if sweep else {}),
            "states": int(system.A.shape[0]),
            "flight_modes": {k: strip(v) for k, v in labels.items()},
            "candidates": {k: [strip(m) for m in v] for k, v in candidates.items()},
            "all_low_frequency_roots": [strip(m) for m in sorted(found, key=lambda m: m["wn_rad_s"])],
            "project_labels": {k: None if m is None else [m.eigenvalue.real, m.eigenvalue.imag] for k, m in own.items()},
            "short_period_coupled": ff.short_period_coupled,
            "short_period_real_pair": ff.short_period_real_pair,
            "wall_time_s": {"trim": t_trim, "trim_and_linearisation": t_lin, "total": time.perf_counter() - t0}}


def sharpy_numbers(path):
    if not path.exists():
        return None
    d = json.loads(path.read_text())
    return {"trim": {k: d["trim"][k] for k in ("alpha_deg", "elevator_deg", "thrust_N")},
            "flight_modes": {k: {"real": v["real"], "imag": v["imag"]} for k, v in d["flight_modes"].items()}}


def relabel(path):
    """Label the saved roots of every variant in a results file again (identify), without solving."""
    result = json.loads(Path(path).read_text())
    for r in result["variants"].values():
        found = [m for m in r["all_low_frequency_roots"] if m["wn_rad_s"] > NEUTRAL_RAD_S]
        labels, candidates = identify(found)
        r["flight_modes"], r["candidates"] = labels, candidates
    Path(path).write_text(json.dumps(result, indent=1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--variants", nargs="+", default=["sharpy_mesh", "case_mesh"])
    ap.add_argument("--out", default=str(HERE / "results"))
    args = ap.parse_args()
    out = Path(args.out) / "hale_project.json"
    result = json.loads(out.read_text()) if out.exists() else {}
    result.update({"model": "cases/hale_aircraft.toml (SHARPy's HALE aircraft), VLM",
                   "sharpy": sharpy_numbers(SHARPY), "sharpy_x2_elements": sharpy_numbers(SHARPY_X2),
                   "sharpy_M8_dt_half": sharpy_numbers(SHARPY_M8)})
    result.setdefault("variants", {})
    for name in args.variants:
        result["variants"][name] = r = run_variant(name)
        out.write_text(json.dumps(result, indent=1))
        t = r["trim"]
        print(f"{name}: alpha {t['alpha_deg']:.4f} deg, elevator {t['elevator_deg']:.4f} deg, thrust "
              f"{t['thrust_N']:.4f} N ({r['wall_time_s']['total']:.0f} s)", flush=True)
        for k in MODE_NAMES:
            m = r["flight_modes"].get(k)
            s = (result["sharpy"] or {}).get("flight_modes", {}).get(k)
            if m:
                print(f"  {k:>13}: {m['real']:+.4f} {m['imag']:+.4f}i" +
                      (f"   SHARPy {s['real']:+.4f} {s['imag']:+.4f}i" if s else ""))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
