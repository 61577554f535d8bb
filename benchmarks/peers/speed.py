"""Wall time of this project against SHARPy 2.4 on the shared cases, at equal mesh, in one run.

    SHARPY_VENV=~/.venvs/sharpy PYTHONPATH=$PWD python benchmarks/peers/speed.py [CASE ...]
        [--out benchmarks/peers/results/speed.json]

CASE: patil_static (root 2 and 4 deg, 25 m/s), pazy_static (7 deg, 50 m/s, gravity),
goland_flutter, patil_flutter (flutter and divergence sweeps); default: all four. Each case runs
this project, then SHARPy, then this project again (the machine's load changes while SHARPy runs
for minutes: the project's two runs bracket it), and prints one JSON line: both codes' results,
wall times and process CPU times (SHARPy's `wall_time_s` / `cpu_time_s`: its solution alone, the
ones compared; `wall_time_total_s` / `cpu_time_total_s`: its subprocess with the interpreter
start and the input writing), the ratio SHARPy / project of the wall times (the project's mean
of its two runs) and of the CPU times, and the load averages before and after. The models and settings are compare.py's: the
same beam elements, chordwise and spanwise panels; the flutter wakes are 20 chords (Goland, both
codes) and 40 / 10 chords (Patil, this project / SHARPy). Each project run starts cold: the
in-process cache of balanced wake reductions is cleared first. The flutter cases also run the
project's opt-in modal projection of the beam (`project_modal`: the coupled system on the
STRUCTURAL_MODES lowest in-vacuo modes of the half wing, SHARPy's route; SHARPy keeps the
symmetric ones of 2 n_modes full-span modes) twice, bracketing SHARPy likewise, with its flutter
and divergence errors relative to the full beam of the same run and its own time ratios, and
once more at SHARPy's own resolution (`project_equal_resolution`: SHARPy's wake length and the
modal beam; the same panels and elements).
"""
import argparse
import json
import os
import resource
import sys
import time
from pathlib import Path
import tempfile

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import compare  # noqa: E402
from sharpy_input import RIGID_CAP, case_to_sharpy  # noqa: E402


def _cold():
    """Forget the balanced reductions kept in this process (each project run starts cold)."""
    import aero.model_reduction as reduction
    reduction._BASES.clear()


def _children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed(run):
    """(result, wall s, CPU s of this process) of run()."""
    _cold()
    t0, c0 = time.perf_counter(), time.process_time()
    result = run()
    return result, time.perf_counter() - t0, time.process_time() - c0


def _sharpy(model, job, work):
    c0 = _children_cpu()
    result = compare.run_sharpy(model, job, work)
    result["cpu_time_total_s"] = _children_cpu() - c0
    return result


#: static cases: case, root angles (deg), speed (m/s), SHARPy's axial / shear cap and settings
STATIC = {"patil_static": ("patil_hale_wing", [2.0, 4.0], 25.0, RIGID_CAP, compare.PATIL_STATIC_SETTINGS),
          "pazy_static": ("pazy_wing", [7.0], 50.0, None, compare.PAZY_STATIC_SETTINGS)}


def static_speed(name, work):
    case_name, angles, speed, cap, settings = STATIC[name]
    case = compare.load(case_name)
    aero = case.aero_spec()
    g = case.model_spec().gravity_G
    model = case_to_sharpy(case, axial_shear_cap=cap)

    def project():
        return [compare.project_static(case, angle, speed)["tip_displacement_G"][2] for angle in angles]

    first = _timed(project)
    sharpy = []
    for angle in angles:
        job = {"case_name": f"{case_name}_{angle:g}deg", "kind": "static", "u_inf": speed, "rho": aero.density,
               "alpha_deg": angle, "gravity": list(g) if g else None, **settings}
        sharpy.append(_sharpy(model, job, Path(work) / job["case_name"]))
    second = _timed(project)
    sharpy_result = {"tip_z_G": [r["tip_displacement_G"][2] for r in sharpy],
                     "wall_time_s": sum(r["wall_time_s"] for r in sharpy),
                     "wall_time_total_s": sum(r["wall_time_total_s"] for r in sharpy),
                     "cpu_time_s": sum(r["cpu_time_s"] for r in sharpy),
                     "cpu_time_total_s": sum(r["cpu_time_total_s"] for r in sharpy)}
    mesh = {"elements_per_half": model.elements, "n_chordwise": aero.vlm.n_chordwise,
            "spanwise_per_element": aero.vlm.spanwise_subdivisions}
    return _summary(name, {"root_angles_deg": angles, "speed": speed}, mesh, first, second, sharpy_result,
                    lambda r: {"tip_z_G": r})


#: in-vacuo modes of the opt-in modal projection in the flutter cases (half wing)
STRUCTURAL_MODES = 20


def flutter_speed(name, work):
    case_name, sharpy_speeds, wake_chords = compare.FLUTTER[name]
    case = compare.load(case_name)
    settings = case.analyses["flutter"]
    M = case.aero_spec().vlm.n_chordwise
    first = _timed(lambda: compare.project_flutter(case))
    modal_first = _timed(lambda: compare.project_flutter(case, structural_modes=STRUCTURAL_MODES))
    equal = {"wake_length_chords": wake_chords}
    equal_first = _timed(lambda: compare.project_flutter(case, vlm_overrides=equal, structural_modes=STRUCTURAL_MODES))
    model, job = compare.sharpy_flutter_job(case, M, sharpy_speeds, wake_chords, 2 * settings["n_modes"])
    sharpy = _sharpy(model, job, Path(work) / job["case_name"])
    second = _timed(lambda: compare.project_flutter(case))
    modal_second = _timed(lambda: compare.project_flutter(case, structural_modes=STRUCTURAL_MODES))
    equal_second = _timed(lambda: compare.project_flutter(case, vlm_overrides=equal, structural_modes=STRUCTURAL_MODES))
    aero = case.aero_spec()
    mesh = {"elements_per_half": settings["elements"], "n_chordwise": M,
            "spanwise_per_element": aero.vlm.spanwise_subdivisions,
            "wake_chords": {"project": aero.vlm.wake_length_chords, "sharpy": wake_chords},
            "speeds": {"project": settings["speed_range"], "sharpy": sharpy_speeds}}
    keep = ("flutter", "divergence", "aero_states")
    out = _summary(name, {}, mesh, first, second, {k: sharpy.get(k) for k in ("flutter", "divergence", "states")}
                   | {k: sharpy[k] for k in ("wall_time_s", "wall_time_total_s", "cpu_time_s", "cpu_time_total_s")},
                   lambda r: {k: r[k] for k in keep})
    modal = _summary(name, {}, mesh, modal_first, modal_second, out["sharpy"], lambda r: {k: r[k] for k in keep})
    full, approx = second[0], modal_second[0]
    errors = {}
    if full["flutter"] and approx["flutter"]:
        errors["flutter_speed"] = approx["flutter"]["speed"] / full["flutter"]["speed"] - 1.0
        errors["flutter_frequency"] = approx["flutter"]["frequency_rad_s"] / full["flutter"]["frequency_rad_s"] - 1.0
    if full["divergence"] and approx["divergence"]:
        errors["divergence_speed"] = approx["divergence"]["speed"] / full["divergence"]["speed"] - 1.0
    out["project_modal"] = {"structural_modes": STRUCTURAL_MODES, **modal["project"],
                            "relative_error_against_full_beam": errors,
                            "wall_time_ratio_sharpy_over_project": modal["wall_time_ratio_sharpy_over_project"],
                            "cpu_time_ratio_sharpy_over_project": modal["cpu_time_ratio_sharpy_over_project"]}
    # SHARPy's own resolution: its wake length and a modal beam (it runs on 2 n_modes full-span modes)
    same = _summary(name, {}, mesh, equal_first, equal_second, out["sharpy"], lambda r: {k: r[k] for k in keep})
    out["project_equal_resolution"] = {"structural_modes": STRUCTURAL_MODES, "wake_chords": wake_chords,
                                       **same["project"],
                                       "wall_time_ratio_sharpy_over_project": same["wall_time_ratio_sharpy_over_project"],
                                       "cpu_time_ratio_sharpy_over_project": same["cpu_time_ratio_sharpy_over_project"]}
    return out


def _summary(name, point, mesh, first, second, sharpy, project_result):
    (r1, wall1, cpu1), (r2, wall2, cpu2) = first, second
    wall, cpu = 0.5 * (wall1 + wall2), 0.5 * (cpu1 + cpu2)
    return {"case": name, **point, "mesh": mesh,
            "project": {**project_result(r2), "wall_time_s": [wall1, wall2], "cpu_time_s": [cpu1, cpu2]},
            "sharpy": sharpy,
            "wall_time_ratio_sharpy_over_project": sharpy["wall_time_s"] / wall,
            "cpu_time_ratio_sharpy_over_project": sharpy["cpu_time_s"] / cpu}


CASES = {"patil_static": static_speed, "pazy_static": static_speed, "goland_flutter": flutter_speed,
         "patil_flutter": flutter_speed}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("cases", nargs="*", help=f"any of {', '.join(CASES)} (default: all)")
    p.add_argument("--out", default=str(HERE / "results" / "speed.json"))
    p.add_argument("--work", default=None, help="SHARPy work folder (default: a temporary folder)")
    args = p.parse_args(argv)
    names = args.cases or list(CASES)
    unknown = [n for n in names if n not in CASES]
    if unknown:
        p.error(f"unknown case {unknown[0]!r}; choose from {', '.join(CASES)}")
    work = Path(args.work or tempfile.mkdtemp(prefix="sharpy_speed_"))
    out = {"cpu_count": os.cpu_count(), "load_average_start": os.getloadavg(), "cases": {}}
    for name in names:
        load_before = os.getloadavg()
        result = CASES[name](name, work / name)
        result["load_average"] = {"before": load_before, "after": os.getloadavg()}
        out["cases"][name] = result
        print(json.dumps(result), flush=True)
    out["load_average_end"] = os.getloadavg()
    out["summary"] = {name: {"wall_time_ratio_sharpy_over_project": r["wall_time_ratio_sharpy_over_project"],
                             "cpu_time_ratio_sharpy_over_project": r["cpu_time_ratio_sharpy_over_project"]}
                      | ({"modal_wall_time_ratio_sharpy_over_project": r["project_modal"]["wall_time_ratio_sharpy_over_project"],
                          "modal_cpu_time_ratio_sharpy_over_project": r["project_modal"]["cpu_time_ratio_sharpy_over_project"]}
                         if "project_modal" in r else {})
                      | ({"equal_resolution_wall_time_ratio_sharpy_over_project":
                          r["project_equal_resolution"]["wall_time_ratio_sharpy_over_project"],
                          "equal_resolution_cpu_time_ratio_sharpy_over_project":
                          r["project_equal_resolution"]["cpu_time_ratio_sharpy_over_project"]}
                         if "project_equal_resolution" in r else {})
                      for name, r in out["cases"].items()}
    print(json.dumps(out["summary"]), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=1))
    print(f"speed: {args.out}", flush=True)


if __name__ == "__main__":
    main()
