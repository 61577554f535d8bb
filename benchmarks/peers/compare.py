"""This project beside SHARPy 2.4 on the same models, built from one case file of this project.

    SHARPY_VENV=~/.venvs/sharpy PYTHONPATH=$PWD python benchmarks/peers/compare.py [COMPARISON ...]
        [--chordwise 4,8,16] [--out benchmarks/peers/results]

COMPARISON: patil_static (root 2 and 4 deg, 25 m/s, no gravity), pazy_static (7 deg, 50 m/s,
gravity), goland_flutter, patil_flutter (flutter and divergence), patil_gust (1-cos, nonlinear);
default: all. Each comparison converts the case (through mbs_wing's build layer,
sharpy_input.case_to_sharpy) into SHARPy's inputs, runs SHARPy in its own venv as a subprocess
(sharpy_run.py), runs this project in-process (the mbs_wing found on the import path), and writes
both results and both wall times to <out>/<comparison>.json (and prints them). `--chordwise`
adds SHARPy runs at those chordwise panel counts to the flutter comparisons, with a Richardson
extrapolation. SHARPy is a verification peer only: nothing in mbs_wing imports it.
"""
import argparse
import copy
import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from sharpy_input import DYNAMIC_ROTARY_INERTIA, RIGID_CAP, case_to_sharpy  # noqa: E402

ROOT = HERE.parent.parent
CASES = ROOT / "cases"
SHARPY_VENV = Path(os.environ.get("SHARPY_VENV", Path.home() / ".venvs" / "sharpy")).expanduser()


def sharpy_python():
    python = SHARPY_VENV / "bin" / "python"
    if not python.exists():
        raise SystemExit(f"no SHARPy venv at {SHARPY_VENV}: run benchmarks/peers/install_sharpy.sh "
                         "(or set SHARPY_VENV)")
    return str(python)


def load(name):
    from mbs_wing.pipeline import load_case
    return load_case(CASES / f"{name}.toml")


def run_sharpy(model, job, work):
    """Run one SHARPy job (dict, see sharpy_run.py) on SharpyModel `model` in folder `work`;
    returns its result dict, with the subprocess wall time (interpreter start and input writing
    included) as wall_time_total_s."""
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    npz = work / f"{job['case_name']}.npz"
    model.save(npz)
    job = dict(job, npz=str(npz), route=str(work) + "/", chord=model.chord_ref, n_chordwise=model.n_chordwise,
               tip_node=model.tip_node)
    (work / "job.json").write_text(json.dumps(job))
    t0 = time.perf_counter()
    proc = subprocess.run([sharpy_python(), str(HERE / "sharpy_run.py"), str(work / "job.json")],
                          capture_output=True, text=True, cwd=str(work))
    wall = time.perf_counter() - t0
    lines = [line for line in proc.stdout.splitlines() if line.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"SHARPy failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    result = json.loads(lines[-1][len("RESULT "):])
    result["wall_time_total_s"] = wall
    return result


def richardson3(h, values):
    """Richardson extrapolation of three values at mesh sizes h (refinement ratio constant):
    (limit, observed order)."""
    f1, f2, f3 = values
    r = h[0] / h[1]
    ratio = (f1 - f2) / (f2 - f3)
    if ratio <= 0:
        return None, None
    p = float(np.log(ratio) / np.log(r))
    return float(f3 + (f3 - f2) / (r ** p - 1.0)), p


# ---------------------------------------------------------------------------------- static
def project_static(case, angle, speed, vlm_overrides=None):
    from mbs_wing.physics.aeroelastic import static_aeroelastic
    from mbs_wing.physics.static import StaticSettings
    t0 = time.perf_counter()
    cp = case.coupling("vlm", root_angle_deg=angle, vlm_overrides=vlm_overrides)
    cp.set_flow(replace(cp.flow, speed=float(speed)))
    static_aeroelastic(cp, StaticSettings(n_steps=4))
    d = np.asarray(cp.model.tip_displacement(cp.member), dtype=float)
    return {"tip_displacement_G": d.tolist(), "wall_time_s": time.perf_counter() - t0}


def with_gravity(case, gravity_G):
    """A copy of the case with [environment] gravity replaced (the Pazy wing horizontal, as SHARPy's test)."""
    other = copy.copy(case)
    environment = {k: v for k, v in case.data["environment"].items() if k != "gravity"}
    other.data = dict(case.data, environment=dict(environment, gravity_G=np.asarray(gravity_G, dtype=float)))
    return other


def static_comparison(case_name, angles, speed, work, gravity, sharpy_reference, cap=None, sharpy_settings=None,
                      gravity_override=None):
    case = load(case_name)
    if gravity_override is not None:
        case, gravity = with_gravity(case, gravity_override), list(gravity_override)
    aero = case.aero_spec()
    model = case_to_sharpy(case, axial_shear_cap=cap)
    span = model.half_span
    out = {"case": case_name, "speed": speed, "density": aero.density, "half_span_m": span,
           "mesh": {"project": {"elements": model.elements, "n_chordwise": aero.vlm.n_chordwise,
                                "spanwise_per_element": aero.vlm.spanwise_subdivisions,
                                "wake": f"{aero.vlm.wake_length_chords:g} chords (static lattice)",
                                "half_span_with_mirror_plane": aero.mirror_plane == "xz",
                                "tip_inset": aero.vlm.tip_inset},
                    "sharpy": {"elements_per_half": model.elements, "nodes_per_element": 3,
                               "n_chordwise": model.n_chordwise, "spanwise_per_element": 2,
                               "wake": "horseshoe (steady)", "full_span": True,
                               "tip_inset": 0.0, "note": "SHARPy's lattice has no tip inset: the like-for-like "
                                                         "project result is project_tip_inset_0",
                               "axial_shear_cap_x_max_GJ_EIflat": cap}},
           "gravity_G": gravity, "points": []}
    for angle in angles:
        job = {"case_name": f"{case_name}_{angle:g}deg", "kind": "static", "u_inf": speed, "rho": aero.density,
               "alpha_deg": angle, "gravity": gravity, **(sharpy_settings or {})}
        sh = run_sharpy(model, job, Path(work) / job["case_name"])
        pr = project_static(case, angle, speed)
        pr0 = project_static(case, angle, speed, vlm_overrides={"tip_inset": 0.0})
        z_s, z_p, z_p0 = sh["tip_displacement_G"][2], pr["tip_displacement_G"][2], pr0["tip_displacement_G"][2]
        point = {"root_angle_deg": angle,
                 "sharpy": {**sh, "tip_z_percent_span": 100 * z_s / span},
                 "project": {**pr, "tip_z_percent_span": 100 * z_p / span},
                 "project_tip_inset_0": {**pr0, "tip_z_percent_span": 100 * z_p0 / span},
                 "project_over_sharpy_minus_1": z_p / z_s - 1.0,
                 "project_tip_inset_0_over_sharpy_minus_1": z_p0 / z_s - 1.0,
                 "wall_time_ratio_sharpy_over_project": sh["wall_time_s"] / pr["wall_time_s"]}
        if sharpy_reference and angle in sharpy_reference:
            ref = sharpy_reference[angle]
            point["sharpy_test_reference"] = ref
            # SHARPy's tests give the tip in its A frame, pitched with the wing by the root angle
            # about y_G (the reference axis starts at the origin along +y_G: the writer checks it)
            a = np.radians(angle)
            for key, res in (("project", pr), ("project_tip_inset_0", pr0), ("sharpy", sh)):
                d = res["tip_displacement_G"]
                z_A = d[0] * np.sin(a) + d[2] * np.cos(a)
                point[f"{key}_tip_z_A_over_sharpy_test_minus_1"] = float(z_A / ref["tip_z_A"] - 1.0)
        out["points"].append(point)
        print(json.dumps({k: point[k] for k in ("root_angle_deg", "project_over_sharpy_minus_1")}
                         | {"sharpy_z": z_s, "project_z": z_p, "project_inset0_z": z_p0}), flush=True)
    return out


def patil_static(work):
    # SHARPy's own tests (tests/coupled/static/test_static.py, smith_nog_2deg / smith_nog_4deg: its
    # Smith-Patil model, 10 3-node elements per half, M = 10, horseshoe): tip node position in A
    reference = {2.0: {"tip_y_A": 15.599, "tip_z_A": 3.326, "note": "SHARPy test smith_nog_2deg (its section: EA = GA = 1e5, "
                       "EI_chord 5e6, rotary inertias 0.05)"},
                 4.0: {"tip_y_A": 14.87, "tip_z_A": 5.5078, "note": "SHARPy test smith_nog_4deg"}}
    return static_comparison("patil_hale_wing", [2.0, 4.0], 25.0, work, None, reference, cap=RIGID_CAP,
                             sharpy_settings=PATIL_STATIC_SETTINGS)


#: SHARPy settings of its Smith-Patil static tests (one load step: its Newton diverges at 4 deg with 4 steps)
PATIL_STATIC_SETTINGS = {"load_steps": 1}
#: SHARPy settings of test_pazy_static (generate_pazy.py)
PAZY_STATIC_SETTINGS = {"structural": {"num_load_steps": 5, "delta_curved": 1e-6, "min_delta": 1e-8},
                        "coupled": {"n_load_steps": 4, "tolerance": 1e-5, "relaxation_factor": 0.1}}


def pazy_static(work):
    case = load("pazy_wing")
    g = case.model_spec().gravity_G
    reference = {7.0: {"tip_z_A": 0.2033291, "note": "SHARPy test_pazy_static (its own Pazy model, M = 16, N = 64, "
                       "gravity along -z: wing horizontal), tip node z in A"}}
    settings = PAZY_STATIC_SETTINGS
    out = static_comparison("pazy_wing", [7.0], 50.0, Path(work) / "case_gravity", list(g) if g else None,
                            reference, sharpy_settings=settings)
    # the same model mounted horizontally, gravity along -z as in SHARPy's test
    out["horizontal_gravity"] = static_comparison("pazy_wing", [7.0], 50.0, Path(work) / "horizontal", None,
                                                  reference, sharpy_settings=settings,
                                                  gravity_override=(0.0, 0.0, -9.81))
    return out


# ---------------------------------------------------------------------------------- flutter
def project_flutter(case, vlm_overrides=None, structural_modes=None):
    """This project's flutter and divergence of the case's [analyses.flutter] with its VLM
    (vlm_overrides: [aero.vlm] fields changed); structural_modes: the opt-in modal projection of
    the beam on that many in-vacuo modes (default: the full beam)."""
    from mbs_wing.physics.stability import sweep
    from mbs_wing.physics.static import StaticSettings
    settings = case.analyses["flutter"]
    first, last, step = settings["speed_range"]
    t0 = time.perf_counter()
    cp = case.coupling("vlm", elements=settings["elements"], vlm_overrides=vlm_overrides)
    sw = sweep(cp, np.arange(first, last + 0.5 * step, step), n_modes=settings["n_modes"],
               static_settings=StaticSettings(n_steps=settings.get("static_steps", 4)),
               structural_modes=structural_modes)
    wall = time.perf_counter() - t0
    flutter = sw.flutter
    return {"flutter": None if flutter is None else {"speed": float(flutter.speed),
                                                      "frequency_rad_s": float(flutter.frequency_rad_s)},
            "divergence": None if sw.divergence is None else {"speed": float(sw.divergence.speed)},
            "aero_states": int(cp.ss.n_states), "elements": settings["elements"], "wall_time_s": wall}


def sharpy_flutter_job(case, M, sharpy_speeds, wake_chords, n_modes):
    """(SharpyModel, job) of SHARPy's flutter run of the case at M chordwise panels (the case's
    [analyses.flutter] elements, wake_chords chords of wake, n_modes full-span modes)."""
    settings = case.analyses["flutter"]
    model = case_to_sharpy(case, elements=settings["elements"], n_chordwise=M,
                           min_rotary_inertia=DYNAMIC_ROTARY_INERTIA, axial_shear_cap=RIGID_CAP)
    job = {"case_name": f"{case.name}_M{M}", "kind": "flutter", "u_inf": 1.0, "rho": case.aero_spec().density,
           "alpha_deg": 0.0, "gravity": None, "wake_panels": int(round(wake_chords * M)),
           "num_modes": n_modes, "speeds": sharpy_speeds, "rom_order": 6, "frequency_cutoff": 300.0}
    return model, job


def flutter_comparison(case_name, work, sharpy_speeds, wake_chords, chordwise=None, num_modes=None):
    case = load(case_name)
    aero = case.aero_spec()
    settings = case.analyses["flutter"]
    # SHARPy's full-span modes come in symmetric / antisymmetric pairs and remove_sym_modes keeps the
    # symmetric ones (those of the half wing with its mirror plane): twice the project's count
    n_modes = num_modes or 2 * settings["n_modes"]
    runs = {}
    for M in [aero.vlm.n_chordwise] + [m for m in (chordwise or []) if m != aero.vlm.n_chordwise]:
        model, job = sharpy_flutter_job(case, M, sharpy_speeds, wake_chords, n_modes)
        runs[M] = run_sharpy(model, job, Path(work) / job["case_name"])
        print(json.dumps({"case": case_name, "sharpy_M": M, "flutter": runs[M].get("flutter"),
                          "divergence": runs[M].get("divergence"), "wall_s": runs[M]["wall_time_s"]}), flush=True)
    project = project_flutter(case)
    print(json.dumps({"case": case_name, "project": project}), flush=True)
    M0 = aero.vlm.n_chordwise
    out = {"case": case_name, "density": aero.density,
           "mesh": {"project": {"elements": settings["elements"], "n_chordwise": M0,
                                "spanwise_per_element": aero.vlm.spanwise_subdivisions,
                                "wake_chords": aero.vlm.wake_length_chords, "mirror_plane": aero.mirror_plane,
                                "time": "continuous", "state_reduction": "balanced wake reduction "
                                f"(tolerance {aero.vlm.reduction_tolerance:g})", "n_modes": settings["n_modes"]},
                    "sharpy": {"elements_per_half": settings["elements"], "nodes_per_element": 3,
                               "spanwise_per_element": 2, "wake_chords": wake_chords, "full_span": True,
                               "time": "discrete (dt = chord / (M V))", "rom": "Krylov rational Arnoldi r = 6 at k = 0",
                               "num_modes_full_span": n_modes, "symmetric_modes_kept": n_modes // 2, "bending_rotary_inertia_floor_kg_m": DYNAMIC_ROTARY_INERTIA,
                               "axial_shear_cap_x_max_GJ_EIflat": RIGID_CAP}},
           "sharpy": {str(M): r for M, r in runs.items()}, "project": project}
    base = runs[M0]
    if base.get("flutter") and project["flutter"]:
        out["project_over_sharpy_minus_1"] = {
            "flutter_speed": project["flutter"]["speed"] / base["flutter"]["speed"] - 1.0,
            "flutter_frequency": project["flutter"]["frequency_rad_s"] / base["flutter"]["frequency_rad_s"] - 1.0}
        if base.get("divergence") and project["divergence"]:
            out["project_over_sharpy_minus_1"]["divergence_speed"] = (project["divergence"]["speed"]
                                                                      / base["divergence"]["speed"] - 1.0)
        out["wall_time_ratio_sharpy_over_project"] = base["wall_time_s"] / project["wall_time_s"]
    Ms = sorted(runs)
    if len(Ms) >= 3 and all(runs[m].get("flutter") for m in Ms[-3:]):
        h = [1.0 / m for m in Ms[-3:]]
        limit, order = richardson3(h, [runs[m]["flutter"]["speed"] for m in Ms[-3:]])
        out["sharpy_chordwise_extrapolation"] = {"M": Ms[-3:], "flutter_speed_limit": limit, "observed_order": order}
        if limit and project["flutter"]:
            out["project_over_sharpy_limit_minus_1"] = project["flutter"]["speed"] / limit - 1.0
    return out


#: flutter comparisons: case, SHARPy's speed sweep [first, last, step] (m/s), SHARPy's wake (chords)
FLUTTER = {"goland_flutter": ("goland_wing", [120.0, 200.0, 5.0], 20.0),
           "patil_flutter": ("patil_hale_wing", [20.0, 50.0, 1.0], 10.0)}


def goland_flutter(work, chordwise=None, wake_chords=None):
    name, speeds, wake = FLUTTER["goland_flutter"]
    return flutter_comparison(name, work, speeds, wake_chords or wake, chordwise)


def patil_flutter(work, chordwise=None, wake_chords=None):
    name, speeds, wake = FLUTTER["patil_flutter"]
    return flutter_comparison(name, work, speeds, wake_chords or wake, chordwise)


# ---------------------------------------------------------------------------------- gust
def project_gust(case, speed, dt, t_end, amplitude, gradient_length):
    from mbs_wing.analyses import gust_response
    settings = dict(case.analyses["gust_response"], models=["vlm"], speed=speed, step_size=dt, t_end=t_end)
    settings["gust"] = dict(settings["gust"], amplitude=amplitude, gradient_length=gradient_length)
    t0 = time.perf_counter()
    out = gust_response.run(case, "gust_response", settings)
    wall = time.perf_counter() - t0
    r = out.result["vlm"]
    return {"peak_tip_deflection_change": r["peaks"]["nonlinear"]["tip_deflection"],
            "wall_time_s": wall, "wall_time_per_simulated_second": r["wall_time_per_simulated_second"]}


def patil_gust(work, t_end=2.0):
    case = load("patil_hale_wing")
    aero = case.aero_spec()
    g = case.analyses["gust_response"]
    speed, H, amplitude = g["speed"], g["gust"]["gradient_length"], g["gust"]["amplitude"]
    M = 4    # SHARPy's dt = chord / (M V) = 0.01 s: the case's step_size; the project keeps its own VLM mesh
    model = case_to_sharpy(case, n_chordwise=M, min_rotary_inertia=DYNAMIC_ROTARY_INERTIA, axial_shear_cap=RIGID_CAP)
    dt = model.chord_ref / M / speed
    n_steps = int(round(t_end / dt))
    # the project's 1-cos gust: peak A, gradient length H (gust length 2 H), front just upstream of the
    # leading edge at t = 0; SHARPy's: gust_intensity the peak, gust_length the full length, front at
    # x = offset = 0 (the reference axis) at t = 0 (the peak's timing differs by about 0.02 s, not its size)
    job = {"case_name": "patil_gust", "kind": "gust", "u_inf": speed, "rho": aero.density, "alpha_deg": 0.0,
           "gravity": None, "wake_panels": int(round(10 * M)), "dt": dt, "n_steps": n_steps,
           "gust_length": 2 * H, "gust_intensity": amplitude, "gust_offset": 0.0}
    sh = run_sharpy(model, job, Path(work) / "patil_gust")
    pr = project_gust(case, speed, dt, t_end, amplitude, H)
    vlm = aero.vlm
    mesh = {"project": {"elements": case.mesh(None, aero.member)[aero.member], "n_chordwise": vlm.n_chordwise,
                        "spanwise_per_element": vlm.spanwise_subdivisions, "wake_chords": vlm.wake_length_chords,
                        "mirror_plane": aero.mirror_plane},
            "sharpy": {"elements_per_half": model.elements, "n_chordwise": M, "spanwise_per_element": 2,
                       "wake_chords": 10.0, "full_span": True, "newmark_damp": 1e-4,
                       "bending_rotary_inertia_floor_kg_m": DYNAMIC_ROTARY_INERTIA}}
    return {"case": "patil_hale_wing", "speed": speed, "dt": dt, "t_end": t_end, "mesh": mesh,
            "wall_time_ratio_sharpy_over_project": sh["wall_time_s"] / pr["wall_time_s"],
            "project_over_sharpy_minus_1": pr["peak_tip_deflection_change"]["max_abs_change"]
            / sh["peak_tip_z_increment"] - 1.0,
            "gust": {"amplitude": amplitude, "gradient_length": H}, "sharpy": {k: v for k, v in sh.items() if k != "tip_z_history"},
            "sharpy_tip_z_history": sh["tip_z_history"], "project": pr}


COMPARISONS = {"patil_static": patil_static, "pazy_static": pazy_static, "goland_flutter": goland_flutter,
               "patil_flutter": patil_flutter, "patil_gust": patil_gust}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("comparisons", nargs="*", help=f"any of {', '.join(COMPARISONS)} (default: all)")
    p.add_argument("--chordwise", default="", help="extra SHARPy chordwise counts for the flutter comparisons")
    p.add_argument("--sharpy-wake", type=float, default=None,
                   help="SHARPy wake length (chords) of the flutter comparisons (default: Goland 20, Patil 10)")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--work", default=None, help="SHARPy work folder (default: a temporary folder)")
    args = p.parse_args(argv)
    names = args.comparisons or list(COMPARISONS)
    unknown = [n for n in names if n not in COMPARISONS]
    if unknown:
        p.error(f"unknown comparison {unknown[0]!r}; choose from {', '.join(COMPARISONS)}")
    chordwise = [int(x) for x in args.chordwise.split(",") if x]
    out_dir = Path(args.out)
    out_dir.mkdir(parents=True, exist_ok=True)
    import mbs_wing
    work = args.work or tempfile.mkdtemp(prefix="sharpy_peer_")
    for name in names:
        kwargs = {"chordwise": chordwise, "wake_chords": args.sharpy_wake} if name.endswith("flutter") else {}
        result = COMPARISONS[name](Path(work) / name, **kwargs)
        result["mbs_wing"] = str(Path(mbs_wing.__file__).parent)
        stem = name
        if name.endswith("flutter"):
            stem += "_chordwise" if chordwise else ""
            stem += f"_wake{args.sharpy_wake:g}" if args.sharpy_wake else ""
        path = out_dir / f"{stem}.json"
        path.write_text(json.dumps(result, indent=1))
        print(f"{name}: {path}", flush=True)


if __name__ == "__main__":
    main()
