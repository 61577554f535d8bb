"""SHARPy's own free-free structural modes of its HALE aircraft (the model of hale_aircraft.py):
the peer values of cases/hale_aircraft.toml.

    python benchmarks/peers/hale_structure_modes.py [--multiplier 1] [--out benchmarks/peers/results]

Runs, in SHARPy's venv (SHARPY_VENV, default ~/.venvs/sharpy), SHARPy's HALE generator
(hale_aircraft.generate_model, unchanged apart from its mesh number) and the flow BeamLoader ->
Modal with rigid_body_modes on (the free-flying structure: SHARPy adds its 10 rigid-body
coordinates, velocities and the orientation quaternion) and no gravity. Writes
<out>/hale_structure_modes[_x<multiplier>].json: the lowest natural frequencies (rad/s, sqrt of
the eigenvalues of M^-1 K; the rigid-body ones near zero) and the mesh.
"""
import argparse
import json
import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHARPY_VENV = Path(os.environ.get("SHARPY_VENV", Path.home() / ".venvs" / "sharpy")).expanduser()


def run_inside(job):
    import sharpy.sharpy_main
    import sharpy.utils.algebra as algebra
    from hale_aircraft import generate_model, write_config
    route = Path(job["route"])
    route.mkdir(parents=True, exist_ok=True)
    gen = generate_model(route, job["multiplier"], 4)
    name = gen["case_name"]
    c = {"SHARPy": {"case": name, "route": str(route) + "/", "flow": ["BeamLoader", "Modal"], "write_screen": "off",
                    "write_log": "off", "log_folder": str(route) + "/output/"},
         "BeamLoader": {"unsteady": "on", "orientation": algebra.euler2quat(np.zeros(3))},
         "Modal": {"print_info": "off", "use_undamped_modes": True, "NumLambda": 40, "rigid_body_modes": True,
                   "write_modes_vtk": "off", "print_matrices": "off", "continuous_eigenvalues": "off",
                   "plot_eigenvalues": False, "rigid_modes_cg": False, "save_data": "off"}}
    write_config(c, route / f"{name}.sharpy")
    t0 = time.perf_counter()
    data = sharpy.sharpy_main.main(["", str(route / f"{name}.sharpy")])
    modal = data.structure.timestep_info[-1].modal
    w = np.sort(np.real(np.asarray(modal["freq_natural"])))
    return {"model": "SHARPy HALE aircraft (sharpy/cases/coupled/simple_HALE/generate_hale.py), structure only",
            "solver": "Modal, rigid_body_modes on, use_undamped_modes, no gravity",
            "mesh": {"n_elem_multiplier": job["multiplier"], "beam_elements": int(data.structure.num_elem),
                     "beam_nodes": int(data.structure.num_node), "element": "3-noded"},
            "frequencies_rad_s": w.tolist(), "wall_time_s": time.perf_counter() - t0}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--multiplier", type=int, default=1, help="SHARPy's n_elem_multiplier (its test: 1)")
    ap.add_argument("--out", default=str(HERE / "results"))
    ap.add_argument("--inside", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.inside:
        job = json.loads(Path(args.inside).read_text())
        Path(job["result_path"]).write_text(json.dumps(run_inside(job), indent=1))
        print("RESULT written")
        return
    work = Path(tempfile.mkdtemp(prefix="hale_structure_"))
    suffix = "" if args.multiplier == 1 else f"_x{args.multiplier}"
    out = Path(args.out) / f"hale_structure_modes{suffix}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    job = {"route": str(work / "hale"), "multiplier": args.multiplier, "result_path": str(out)}
    (work / "job.json").write_text(json.dumps(job))
    python = SHARPY_VENV / "bin" / "python"
    if not python.exists():
        raise SystemExit(f"no SHARPy venv at {SHARPY_VENV}: run benchmarks/peers/install_sharpy.sh")
    proc = subprocess.run([str(python), str(Path(__file__).resolve()), "--inside", str(work / "job.json")],
                          capture_output=True, text=True, cwd=str(work), env={**os.environ, "PYTHONPATH": str(HERE)})
    if proc.returncode != 0 or "RESULT written" not in proc.stdout:
        raise SystemExit(f"SHARPy failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-4000:]}")
    result = json.loads(out.read_text())
    print("SHARPy free-free frequencies (rad/s):", np.round(result["frequencies_rad_s"][:20], 4).tolist())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
