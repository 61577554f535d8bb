"""SHARPy's static deformation of its flexible HALE aircraft at trim, beside the project's.

    SHARPY_VENV=... PYTHONPATH=$PWD python benchmarks/peers/hale_sharpy_deformation.py [--out benchmarks/peers/results]

Runs SHARPy 2.4 (its own venv, as hale_aircraft.py) on its HALE model (n_elem_multiplier 1, 4
chordwise and 20 wake panels) with the flow BeamLoader, AerogridLoader, StaticTrim, Modal only (the
same settings as hale_aircraft.py; Modal: the natural frequencies of the structure about the trimmed
shape) and writes the deformed beam node positions in its A frame (x aft,
y right, z up) at the trim: the vertical deflection of the wing's kink (y = 12 m) and tip nodes,
and the effective dihedral of the deformed wing half. Beside them the project's tip deflections
(z_G, from hale_project.py's results, variant 'sharpy_mesh').
Writes <out>/hale_sharpy_deformation.json.
"""
import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import hale_aircraft as peer  # noqa: E402


def run_inside(job):
    import sharpy.sharpy_main
    route = Path(job["route"])
    route.mkdir(parents=True, exist_ok=True)
    gen = peer.generate_model(route, 1, 4, 1.0)
    name = gen["case_name"]
    c = peer.settings(gen, route, name, 20, 5e-3)
    c["SHARPy"]["flow"] = ["BeamLoader", "AerogridLoader", "StaticTrim", "Modal"]
    peer.write_config(c, route / f"{name}.sharpy")
    t0 = time.perf_counter()
    data = sharpy.sharpy_main.main(["", str(route / f"{name}.sharpy")])
    wall = time.perf_counter() - t0
    alpha, gamma, thrust = np.loadtxt(route / "output" / name / "statictrim" / "trim_values.txt")
    tstep = data.structure.timestep_info[-1]
    modal = getattr(tstep, "modal", None) or {}
    natural = np.asarray(modal.get("freq_natural", modal.get("eigenvalues", [])), dtype=complex).ravel()
    return {"modal_about_trim_rad_s": sorted(float(abs(w)) for w in natural)[:20],
            "modal_keys": sorted(str(k) for k in modal),"trim": {"alpha_deg": float(np.degrees(alpha)), "elevator_deg": float(np.degrees(gamma - alpha)),
                     "thrust_N": float(thrust)},
            "undeformed_pos_A_m": np.asarray(data.structure.ini_info.pos).tolist(),
            "deformed_pos_A_m": np.asarray(tstep.pos).tolist(), "wall_time_s": wall}


def summary(result):
    """Vertical deflections of the right wing's kink and tip nodes (the undeformed nodes nearest
    y = 12 m on the wing and the largest y) and the wing half's effective dihedral atan(dz / dy)
    from the root node to each."""
    p0, p = np.asarray(result["undeformed_pos_A_m"]), np.asarray(result["deformed_pos_A_m"])
    kink = int(np.argmin(np.abs(p0[:, 1] - 12.0) + np.abs(p0[:, 0]) + np.abs(p0[:, 2])))
    tip = int(np.argmax(p0[:, 1]))
    root = int(np.argmin(np.linalg.norm(p0, axis=1)))
    out = {}
    for label, k in (("kink_y12", kink), ("tip", tip)):
        dz = float(p[k, 2] - p[root, 2] - (p0[k, 2] - p0[root, 2]))
        out[label] = {"node": k, "undeformed_A_m": p0[k].tolist(), "deformed_A_m": p[k].tolist(),
                      "deflection_z_m": dz,
                      "dihedral_deg": float(np.degrees(np.arctan2(p[k, 2] - p[root, 2], p[k, 1] - p[root, 1])))}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(HERE / "results"))
    ap.add_argument("--inside", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.inside:
        job = json.loads(Path(args.inside).read_text())
        Path(job["result_path"]).write_text(json.dumps(run_inside(job), indent=1))
        return
    work = Path(tempfile.mkdtemp(prefix="hale_deformation_"))
    out = Path(args.out) / "hale_sharpy_deformation.json"
    job = {"route": str(work / "hale"), "result_path": str(work / "result.json")}
    (work / "job.json").write_text(json.dumps(job))
    proc = subprocess.run([str(peer.SHARPY_VENV / "bin" / "python"), str(Path(__file__).resolve()), "--inside",
                           str(work / "job.json")], capture_output=True, text=True, cwd=str(work))
    if proc.returncode:
        raise SystemExit(proc.stderr[-3000:])
    result = json.loads((work / "result.json").read_text())
    result = {"model": "SHARPy 2.4 HALE aircraft (n_elem_multiplier 1, M 4, 20 wake panels), StaticTrim",
              "sharpy": {**result, **summary(result)}}
    project = json.loads((HERE / "results" / "hale_project.json").read_text())["variants"].get("sharpy_mesh", {})
    result["project_tip_deflections_z_m"] = project.get("tip_deflections_m")
    out.write_text(json.dumps(result, indent=1))
    s = result["sharpy"]
    print(f"SHARPy trim {s['trim']}; kink dz {s['kink_y12']['deflection_z_m']:.4f} m "
          f"({s['kink_y12']['dihedral_deg']:.2f} deg), tip dz {s['tip']['deflection_z_m']:.4f} m")
    print(f"project: {result['project_tip_deflections_z_m']}")


if __name__ == "__main__":
    main()
