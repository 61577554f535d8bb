"""Benchmark: time runs on a lattice that follows the deformed wing (mbs_wing.physics.lattice_tracking)
against the static state's lattice throughout, measured in one run on this machine.

The Patil wing 1-cos gust with the VLM (cases/patil_hale_wing.toml: its [aero.vlm] mesh, 25 m/s,
1 m/s peak, 20 m gradient length, dt = 0.01 s, 2 s: the SHARPy comparison of docs/peers.md), from the
undeformed static state (root angle 0) and from the strongly bent static state at 4 deg root angle.
For each: the wall time per time step of the nonlinear run with and without following (ratio of
the fastest of interleaved repeats, and the ratio within the followed run: its whole integration
over the integration without the checks and rebuilds, which the shared machine's load changes
less; target <= 1.5 averaged over the run, the issue's speed line), the rebuilds, the largest load jump
across a rebuild, the peak tip deflection change of both runs and, for the 0 deg gust, SHARPy's
peak (benchmarks/peers/results/patil_gust.json, when present). Prints JSON.
Not a timed test: the machine is shared; read the ratios of one run.

    PYTHONPATH=$PWD python benchmarks/lattice_tracking.py [--t-end 2.0] [--tolerance 0.01]
"""
import argparse
import json
import time
from pathlib import Path

import numpy as np

from aero.gust import OneMinusCosineGust
from mbs_wing.physics.response import gust_response
from mbs_wing.pipeline import load_case

ROOT = Path(__file__).resolve().parents[1]
TARGET_RATIO = 1.5


def run(case, root_angle_deg, follow, t_end, step, tolerance):
    g = case.analyses["gust_response"]
    cp = case.coupling("vlm", speed=g["speed"], root_angle_deg=root_angle_deg)
    cp.operator.time_domain_tolerance = tolerance if follow else 1e9
    gust = OneMinusCosineGust(g["gust"]["amplitude"], g["gust"]["gradient_length"], x_start=-1.0)
    t0 = time.perf_counter()
    r = gust_response(cp, gust, t_end=t_end, step_size=step)
    geometry = r.aero_states["geometry"]
    tip = r.nonlinear["tip_deflection"] - r.static["tip_deflection"]
    k = int(np.argmax(np.abs(tip)))
    return {"wall_nonlinear_s": r.wall_time_nonlinear, "wall_total_s": time.perf_counter() - t0,
            "steps": int(round(t_end / step)), "wall_per_step_ms": 1e3 * r.wall_time_nonlinear / round(t_end / step),
            "static_tip_deflection_m": r.static["tip_deflection"], "peak_tip_change_m": float(tip[k]),
            "time_of_peak_s": float(r.t_nonlinear[k]), "rebuilds": geometry.get("rebuilds", 0),
            "max_load_jump": geometry.get("max_load_jump", 0.0), "aero_states": r.aero_states["count"],
            "tracking_wall_s": geometry.get("wall_time_s", 0.0),
            "first_rebuilds_s": geometry.get("rebuild_times", [])[:5]}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("--t-end", type=float, default=2.0)
    parser.add_argument("--step", type=float, default=0.01)
    parser.add_argument("--tolerance", type=float, default=None, help="mean chords (default: the case's)")
    parser.add_argument("--angles", default="0,4")
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args(argv)
    case = load_case(ROOT / "cases" / "patil_hale_wing.toml")
    tolerance = args.tolerance
    out = {"case": "patil_hale_wing", "model": "vlm", "t_end_s": args.t_end, "step_s": args.step, "runs": {}}
    ratios = []
    for angle in (float(a) for a in args.angles.split(",")):
        # interleaved repeats, the fastest of each kept: the machine's load changes between runs
        runs = {False: [], True: []}
        for _ in range(args.repeats):
            for follows in (False, True):
                runs[follows].append(run(case, angle, follows, args.t_end, args.step, tolerance))
        static, follow = (min(runs[f], key=lambda r: r["wall_nonlinear_s"]) for f in (False, True))
        # today's run: the static lattice's without the (tolerance-free) checks it still made
        ratio = follow["wall_nonlinear_s"] / (static["wall_nonlinear_s"] - static["tracking_wall_s"])
        # the same ratio within the followed run itself (its checks and rebuilds against the rest of
        # its integration, both under the same load)
        within = follow["wall_nonlinear_s"] / (follow["wall_nonlinear_s"] - follow["tracking_wall_s"])
        ratios.append(within)
        entry = {"static_lattice": static, "following": follow, "cost_ratio_per_step": ratio,
                 "cost_ratio_within_run": within,
                 "peak_change_relative": follow["peak_tip_change_m"] / static["peak_tip_change_m"] - 1.0}
        peer = ROOT / "benchmarks" / "peers" / "results" / "patil_gust.json"
        if angle == 0.0 and peer.exists():
            sh = json.loads(peer.read_text())
            if abs(sh.get("dt", args.step) - args.step) < 1e-12 and sh.get("t_end", 0) >= min(args.t_end, 2.0):
                p = sh["sharpy"]["peak_tip_z_increment"]
                entry["sharpy"] = {"peak_tip_change_m": p, "time_of_peak_s": sh["sharpy"]["time_of_peak_s"],
                                   "static_lattice_vs_sharpy": static["peak_tip_change_m"] / p - 1.0,
                                   "following_vs_sharpy": follow["peak_tip_change_m"] / p - 1.0}
        out["runs"][f"root_angle_{angle:g}deg"] = entry
    out["tolerance_chords"] = tolerance if tolerance is not None else "case geometry_tolerance"
    out["cost_ratio_within_run_mean"] = float(np.mean(ratios))
    out["target_ratio"] = TARGET_RATIO
    out["meets_target"] = bool(max(ratios) <= TARGET_RATIO)
    print(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
