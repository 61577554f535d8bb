"""Text report of a run: every analysis' key results and status, the comparison with every
[[references]] entry (component names and units, full labels, tolerance and verdict, the case
file's note beside a large difference), mesh-convergence tables and nonlinear-vs-linearised
measures."""
import textwrap

import numpy as np

from ..references import compute_reference

#: last key of a result path -> (component names or None for numbered ones, unit of each component)
COMPONENTS = {
    "tip_displacement": (["axial", "chordwise", "flatwise"], "m"),
    "tip_displacement_G": (["x_G", "y_G", "z_G"], "m"),
    "initial_tip_displacement": (["axial", "chordwise", "flatwise"], "m"),
    "frequencies_rad_s": (None, "rad/s"),
    "speed": (["speed"], "m/s"),
    "frequency_rad_s": (["frequency"], "rad/s"),
    "flutter_speed": (["speed"], "m/s"),
    "phugoid": (["Re", "Im"], ["1/s", "rad/s"]),
    "short_period": (["Re", "Im"], ["1/s", "rad/s"]),
    "short_period_coupled": (["Re", "Im"], ["1/s", "rad/s"]),
    "roll": (["Re", "Im"], ["1/s", "rad/s"]),
    "spiral": (["Re", "Im"], ["1/s", "rad/s"]),
    "dutch_roll": (["Re", "Im"], ["1/s", "rad/s"]),
    "alpha": (["alpha"], "rad"),
    "flap": (["flap"], "rad"),
    "thrust": (["thrust"], "N"),
    "tip_deflection": (["tip deflection"], "m"),
    "tip_deflection_fraction": (["tip deflection / half span"], "-"),
    "max_difference": (["max difference / amplitude"], "-"),
}
LARGE = 0.1   # a relative difference above this (without a tolerance) shows the reference's note


def component_labels(quantity, n):
    """Names with units of the n components of a result at dotted path quantity."""
    key = quantity.split(".")[-1]
    names, units = COMPONENTS.get(key, (None, ""))
    if names is None or len(names) != n:
        names = [f"mode {i + 1}" if key == "frequencies_rad_s" else f"[{i}]" for i in range(n)]
    units = units if isinstance(units, list) and len(units) == n else [units if isinstance(units, str) else ""] * n
    return [f"{name} [{unit}]" if unit else name for name, unit in zip(names, units)]


def lookup(results, dotted):
    """Value at a dotted path of the results dict (integer parts index lists), or None."""
    value = results
    for key in dotted.split("."):
        if isinstance(value, list) and key.isdigit() and int(key) < len(value):
            value = value[int(key)]
        elif isinstance(value, dict) and key in value:
            value = value[key]
        else:
            return None
    return value


def comparison_rows(case, results):
    """One row per reference whose quantity was computed: dict(quantity, label, source, note,
    metric, tolerance, result, reference, rel_diff (per component), rel_norm (vector norm),
    verdict ('within' / 'outside' the tolerance, or None without one))."""
    rows = []
    for ref in case.references:
        value = lookup(results, ref["quantity"])
        if value is None:
            continue
        got = np.atleast_1d(np.asarray(value, dtype=float))
        expected = compute_reference(case, ref, got) if ref["compute"] else ref["value"]
        expected = np.atleast_1d(np.asarray(expected, dtype=float))
        if ref["scale"] is not None:
            expected = expected * np.atleast_1d(np.asarray(ref["scale"], dtype=float))
        n = min(got.size, expected.size)
        g, e = got[:n], expected[:n]
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(e != 0, (g - e) / np.abs(e), np.nan)
        rel_norm = float(np.linalg.norm(g - e) / np.linalg.norm(e)) if np.any(e) else float("nan")
        tolerance = ref.get("tolerance")
        verdict = None
        if tolerance is not None:
            measure = np.array([rel_norm]) if ref["metric"] == "norm" else np.abs(rel[np.isfinite(rel)])
            verdict = "within" if np.all(measure <= tolerance) else "outside"
        rows.append({"quantity": ref["quantity"], "label": ref["label"], "source": ref["source"],
                     "note": ref.get("note", ""), "metric": ref["metric"], "tolerance": tolerance,
                     "result": g.tolist(), "reference": e.tolist(), "rel_diff": rel.tolist(),
                     "rel_norm": rel_norm, "verdict": verdict})
    return rows


def _large(row):
    if row["verdict"] is not None:
        return row["verdict"] == "outside"
    values = [row["rel_norm"]] if row["metric"] == "norm" else row["rel_diff"]
    return any(np.isfinite(v) and abs(v) > LARGE for v in values)


def format_table(rows, width=100):
    """Plain-text comparison table of comparison_rows: one block per quantity with its
    components (names, units), this result, and per reference its value, the relative
    difference, the tolerance and verdict, and its note where the difference is large."""
    lines = []
    for quantity in dict.fromkeys(r["quantity"] for r in rows):
        group = [r for r in rows if r["quantity"] == quantity]
        n = len(group[0]["result"])
        labels = component_labels(quantity, n)
        col = max(14, max(len(x) for x in labels) + 2)
        lines.append(quantity)
        lines.append(f"  {'':30s}" + "".join(f"{x:>{col}s}" for x in labels))
        lines.append(f"  {'this result':30s}" + "".join(f"{v:>{col}.6g}" for v in group[0]["result"]))
        for r in group:
            label = textwrap.wrap(r["label"], 30) or [""]
            lines.append(f"  {label[0]:30s}" + "".join(f"{v:>{col}.6g}" for v in r["reference"]))
            lines += [f"  {extra}" for extra in label[1:]]
            diff = "".join(f"{100 * v:>{col - 1}.3f}%" if np.isfinite(v) else f"{'-':>{col}s}" for v in r["rel_diff"])
            verdict = ""
            if r["metric"] == "norm":
                verdict += f"  |diff|/|ref| {100 * r['rel_norm']:.3f}%"
            if r["tolerance"] is not None:
                verdict += f"  tolerance {100 * r['tolerance']:g}%: {r['verdict']}"
            lines.append(f"  {'    relative difference':30s}" + diff + verdict)
            if r["note"] and _large(r):
                lines += textwrap.wrap(f"note: {r['note']}", width, initial_indent="    ", subsequent_indent="    ")
    return "\n".join(lines)


def format_convergence(results):
    """Plain-text mesh-convergence tables of every analysis with a 'convergence' entry."""
    lines = []
    for name, res in results.items():
        conv = res.get("convergence") if isinstance(res, dict) else None
        if not conv or not isinstance(conv, dict):
            continue
        table = []
        for n, v in conv.items():
            values = v.get("tip_displacement") if isinstance(v, dict) else v
            if not isinstance(values, list) or not all(isinstance(x, (int, float)) for x in values):
                table = []  # not a structural convergence table (other analyses report their own)
                break
            table.append(f"  {str(n):>5s} el." + "".join(f"{x:12.5g}" for x in values[:6]))
        extrapolated = res.get("extrapolated")
        if table and extrapolated:
            items = extrapolated.values() if isinstance(extrapolated, dict) else extrapolated
            table.append("  Richardson" + "".join(f"{e['extrapolated']:12.5g}" if e else f"{'-':>12s}" for e in items))
            table.append("  order     " + "".join(f"{e['order']:12.3g}" if e else f"{'-':>12s}" for e in items))
        if table:
            lines += [f"{name}: mesh convergence"] + table
    return "\n".join(lines)


def _pair(value):
    return "-" if value is None else f"{value[0]:+.4g} {value[1]:+.4g}i"


def _speed(value, unit="m/s"):
    return "none in the range" if value is None else f"{value:.4g} {unit}"


def key_results(name, type_name, res):
    """Lines with the key results of one analysis (whatever references exist)."""
    lines = []
    if type_name == "static":
        u = res["tip_displacement"]
        lines.append(f"{name}: tip displacement axial {u[0]:.5g} m, chordwise {u[1]:.5g} m, flatwise {u[2]:.5g} m "
                     f"({res['elements']} elements)")
    elif type_name == "modes":
        f = res["frequencies_rad_s"][:8]
        lines.append(f"{name}: " + ", ".join(f"{w:.4g} ({l})" for w, l in zip(f, res["labels"])) + " rad/s"
                     f" ({res['elements']} elements)")
    elif type_name == "dynamic" and "difference" in res:
        d = res["difference"]
        lines.append(f"{name}: nonlinear vs linearised tip flatwise: max |diff| {d['max_abs']:.4g} m = "
                     f"{100 * d['relative_to_amplitude']:.2f} % of the linearised amplitude, amplitude ratio "
                     f"{d['amplitude_ratio']:.4f}")
    elif type_name == "prescribed_root_motion" and "max_difference" in res:
        lines.append(f"{name}: max difference between {' and '.join(res['compared'])}: "
                     f"{res['max_difference']:.3e} of the response amplitude {res['response_amplitude']:.4g} m")
    elif type_name == "flutter":
        for kind in ("strip", "vlm"):
            if kind in res:
                r = res[kind]
                freq = "" if r.get("frequency_rad_s") is None else f" at {r['frequency_rad_s']:.4g} rad/s"
                div = (res.get("divergence") or {}).get(kind, {}).get("speed")
                flutter = _speed(r.get("speed")) + freq
                if r.get("unstable_at_first_speed"):
                    flutter = ("below the first speed: already unstable there ("
                               + ", ".join(_pair(v) for v in r["unstable_at_first_speed"]) + ")")
                lines.append(f"{name} ({kind}, {r.get('elements')} elements, {r.get('n_aero_states')} aero states): "
                             f"flutter {flutter}, divergence {_speed(div)}")
                for row in r.get("convergence") or []:
                    lines.append(f"  {row['parameter']} = {row['value']}: flutter {_speed(row['flutter_speed'])}, "
                                 f"divergence {_speed(row['divergence_speed'])}")
                for parameter, e in (r.get("extrapolated") or {}).items():
                    for what, x in e.items():
                        if x:
                            lines.append(f"  {what} extrapolated over {parameter}: {x['extrapolated']:.5g} m/s "
                                         f"(observed order {x['order']:.2f}; the case's finest mesh differs by "
                                         f"{100 * x['finest_error_estimate'] / abs(x['extrapolated']):.2f} %)")
        for variant, r in (res.get("strip_unsteady") or {}).items():
            lines.append(f"  strip, unsteady {variant}: flutter {_speed(r.get('speed'))}, "
                         f"divergence {_speed(r.get('divergence'))}")
    elif type_name == "flutter_deformation":
        for kind, points in res.items():
            for p in points:
                tip = "-" if p["tip_deflection"] is None else f"{p['tip_deflection']:.3g} m"
                lines.append(f"{name} ({kind}): root {p['root_angle_deg']:g} deg: flutter "
                             f"{_speed(p['flutter_speed'])}, static tip deflection {tip}")
    elif type_name == "flutter_time_response":
        for kind, r in res.items():
            for run in r["runs"]:
                lines.append(f"{name} ({kind}): {run['speed_factor']:g} x flutter speed: linear "
                             f"{_pair(run['linear'])}, nonlinear fit {_pair(run['nonlinear_fit'])} "
                             f"(rate {100 * run['rate_rel_diff']:.2f} %, frequency {100 * run['frequency_rel_diff']:.2f} %)")
    elif type_name == "flight_modes":
        for kind in ("strip", "vlm"):
            for p in (res.get(kind) or {}).get("flight_conditions", []):
                if "error" in p:
                    lines.append(f"{name} ({kind}, {p['name']}): no result ({p['error']})")
                    continue
                t = p["trim"]
                short = _pair(p["short_period"]) if p["short_period"] else \
                    (f"coupled {_pair(p['short_period_coupled'])}" if p.get("short_period_coupled") else "-")
                controls = "".join(f", {k} {v:.3f} deg" for k, v in t["controls_deg"].items())
                lines.append(f"{name} ({kind}, {p['name']}): alpha {np.degrees(t['alpha']):.3f} deg, thrust "
                             f"{t['thrust']:.4g} N{controls}; phugoid {_pair(p['phugoid'])}, "
                             f"short period {short}" + "".join(
                                 f", {label.replace('_', ' ')} {_pair(value) if value else '-'}"
                                 for label, value in (p.get("modes") or {}).items()
                                 if label not in ("phugoid", "short_period")))
    elif type_name in ("gust_response", "flight_response"):
        for kind, r in res.items():
            pk = r["peaks"]
            parts = []
            for k, unit in (("tip_deflection", "m"), ("root_bending_moment", "N m"), ("body_pitch", "rad")):
                if k in pk["linear"]:
                    d = pk["relative_difference"][k]
                    parts.append(f"{k.replace('_', ' ')} {pk['nonlinear'][k]['max_abs_change']:.4g} / "
                                 f"{pk['linear'][k]['max_abs_change']:.4g} {unit}"
                                 + ("" if d is None else f" ({100 * d:+.2f} %)"))
            wall = r["wall_time_per_simulated_second"]
            lines.append(f"{name} ({kind}): peak change nonlinear / linear: " + ", ".join(parts)
                         + f"; wall time per simulated second {wall['nonlinear']:.3g} / {wall['linear']:.3g} s")
    return lines


def format_report(case, results, rows, only=None):
    """The printed report of a run: title, per analysis its status and key results (mesh,
    studies skipped), the comparison table, mesh-convergence tables, and the references not
    compared because their analysis (or study) did not run."""
    lines = [f"{case.name}: {case.title}"]
    runs = results.get("runs", {})
    for name, settings in case.analyses.items():
        run = runs.get(name)
        if only is not None and name not in only:
            if run is not None and run.get("stale"):
                lines.append(f"{name}: kept from an earlier run whose inputs have changed since: rerun it")
            continue
        if run is None:
            lines.append(f"{name}: not run" + (" (a study: --studies)" if settings.get("study") else ""))
            continue
        if name not in results:
            lines.append(f"{name}: {run['status']}")
            continue
        status = run["status"] if run["status"] == "ok" else run["status"].split(":")[0]
        extra = f"; studies skipped: {', '.join(run['studies_skipped'])}" if run.get("studies_skipped") else ""
        lines.append(f"{name}: {status} ({run.get('wall_time_s', 0.0):.1f} s{extra})")
        lines += ["  " + x for x in key_results(name, settings["type"], results[name])]
    table = format_table(rows)
    if table:
        lines += ["", "comparison with the references:", table]
    conv = format_convergence({k: v for k, v in results.items() if isinstance(v, dict) and k in case.analyses})
    if conv:
        lines += ["", conv]
    compared = {r["quantity"] for r in rows}
    missing = [r["quantity"] for r in case.references if r["quantity"] not in compared]
    if missing:
        shown = sorted(set(missing))
        listed = ", ".join(shown[:6]) + (f", ... ({len(shown) - 6} more)" if len(shown) > 6 else "")
        lines.append(f"{len(missing)} references not compared (their analysis or study did not run, or the "
                     f"result is null): {listed}")
    return "\n".join(lines)
