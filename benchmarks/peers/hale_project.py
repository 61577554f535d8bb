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
    elif name not in ("sharpy_mesh", "sharpy_mesh_qs") and not name.startswith("sharpy_mesh_stiff"):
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
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(M, K), -np.linalg.solve(M, D)]])
    lam = np.linalg.eigvals(A)
    lam = sorted(lam[(lam.imag >= -1e-12) & (np.abs(lam) > 1e-3)], key=abs)
    return [[float(z.real), float(z.imag)] for z in lam]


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
            "states": int(system.A.shape[0]),
            "flight_modes": {k: strip(v) for k, v in labels.items()},
            "candidates": {k: [strip(m) for m in v] for k, v in candidates.items()},
            "all_low_frequency_roots": [strip(m) for m in sorted(found, key=lambda m: m["wn_rad_s"])],
            "project_labels": {k: None if m is None else [m.eigenvalue.real, m.eigenvalue.imag] for k, m in own.items()},
            "short_period_coupled": ff.short_period_coupled,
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
