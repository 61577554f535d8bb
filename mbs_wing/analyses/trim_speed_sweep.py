"""Analysis 'trim_speed_sweep': free-flight trim and linearisation about trim over a range of
airspeeds at one flight condition (altitude, density, masses of the named condition; only the
speed varies), each trim continued from the previous speed's; the flexible-aircraft eigenvalues
tracked over speed by eigenvector MAC (mbs_wing.physics.mode_tracking), the phugoid kept
separately, the first crossing of a tracked eigenvalue into the right half plane (flight
flutter, interpolated) with its rigid-body share, and an optional comparison with reference
arrays given in the case file (`reference`)."""
from dataclasses import replace

import numpy as np
import exudyn as exu

from ..errors import InputError, SolverError
from ..physics.mode_tracking import crossings, oscillatory_modes, track
from ..progress import QUIET
from ..schema import Field, Table
from .aero_fields import check_vlm_sizes
from .base import AnalysisOutput, AnalysisType, FigureData, check_speed_range, speed_range
from .base import ANY_KEY, LIST, MODEL, OPEN, VALUE

SCHEMA = Table("Free-flight trim and tracked flexible-aircraft eigenvalues over airspeed at one condition.", (
    Field("models", "strings", ["strip"], description="aerodynamic models", choices=("strip", "vlm"), unique=True),
    Field("speed_range", "numbers", [30.0, 160.0, 5.0], "m/s", "[first, last, step] airspeeds (TAS or EAS as "
          "[flight] speed_kind)", gt=0),
    Field("condition", "string", None, description="flight condition giving altitude, density, Mach and masses "
          "(default: the first)"),
    Field("n_modes", "integer", 8, description="tracked oscillatory modes (the lowest in frequency at the first "
          "speed)", ge=1),
    Field("min_frequency", "number", 1.0, "rad/s", "modes below are not tracked (the phugoid is reported "
          "separately)", ge=0),
    Field("max_frequency", "number", 150.0, "rad/s", "largest |lambda| tracked", gt=0),
    Field("min_mac", "number", 0.3, "-", "least MAC of a match between neighbouring speeds", ge=0, le=1),
    Field("reference", "free", None, description="reference arrays (or the name of another analysis whose "
          "reference table is used): speeds_m_s, trim_aoa_deg, trim_elevon_deg, "
          "trim_thrust_N_per_engine, frequencies_Hz and damping_1_s (rows = modes), flutter_speed_m_s, "
          "flutter_frequency_rad_s, label, source, compare_range [low, high] m/s, tolerances {aoa_deg, "
          "elevon_deg, thrust_fraction, frequency_fraction, damping_fraction, damping_absolute, "
          "flutter_speed_fraction}, compared_modes (reference rows, 1-based, each compared with the tracked "
          "branch nearest in frequency at the first compared speed)"),
))

BODY_FREEDOM_SHARE = 0.3   # least rigid-body kinetic-energy share of a body-freedom flutter mode
REFERENCE_ARRAYS = ("speeds_m_s", "trim_aoa_deg", "trim_elevon_deg", "trim_thrust_N_per_engine")
DEFAULT_TOLERANCES = {"aoa_deg": 0.15, "elevon_deg": 0.3, "thrust_fraction": 0.10, "frequency_fraction": 0.05,
                      "damping_fraction": 0.10, "damping_absolute": 0.1, "flutter_speed_fraction": 0.05}


def _condition(case, name, settings):
    flight = case.flight_spec(f"analyses.{name}")
    if settings["condition"] is None:
        return flight.conditions[0]
    return flight.condition(settings["condition"], f"analyses.{name}.condition")


def reference_of(case, name, settings):
    """The reference table of the analysis: its `reference`, or that of the analysis it names
    (a string: the other analysis' name), or None."""
    ref = settings["reference"]
    if isinstance(ref, str):
        other = case.analyses.get(ref)
        if other is None or not isinstance(other.get("reference"), dict):
            raise InputError(f"analyses.{name}.reference", f"names analysis {ref!r}, which has no reference table; "
                             f"analyses: {', '.join(case.analyses)}")
        ref = other["reference"]
    return ref


def check(case, name, settings):
    """A free-body root, [flight] and [aero], a valid speed range and condition, the VLM within
    the panel limit, reference arrays of matching lengths."""
    if case.root_type != "free_body":
        raise InputError("root.type", f"analyses.{name} (trim_speed_sweep) needs a free-floating aircraft: root "
                         f"type 'free_body', got {case.root_type!r}")
    _condition(case, name, settings)
    check_speed_range(case, settings, f"analyses.{name}")
    check_vlm_sizes(case, name, settings)
    ref = reference_of(case, name, settings)
    if ref is not None:
        where = f"analyses.{name}.reference"
        if not isinstance(ref, dict) or "speeds_m_s" not in ref:
            raise InputError(where, "must be a table with at least speeds_m_s")
        k = len(ref["speeds_m_s"])
        for key in REFERENCE_ARRAYS[1:]:
            if key in ref and len(ref[key]) != k:
                raise InputError(f"{where}.{key}", f"needs {k} values (one per speed of speeds_m_s), got {len(ref[key])}")
        for key in ("frequencies_Hz", "damping_1_s"):
            if key in ref and any(len(row) != k for row in ref[key]):
                raise InputError(f"{where}.{key}", f"every row needs {k} values (one per speed)")
        unknown = set(ref.get("tolerances", {})) - set(DEFAULT_TOLERANCES)
        if unknown:
            raise InputError(f"{where}.tolerances", f"unknown tolerance(s) {sorted(unknown)}; known: "
                             f"{sorted(DEFAULT_TOLERANCES)}")


def root_aoa(ff):
    """Angle of attack (rad) of the first aerodynamic strip (the root element) in its deformed
    section plane normal to the axis: atan2(v_z, -v_y) of the relative air velocity in the section
    frame (x along the axis, y forward chord, z up) - the quantity AeroBeams reports as the trim
    root AoA (flow angle alpha_e of the root element)."""
    cp = ff.coupling
    frames = cp.frames(exu.ConfigurationType.Current)
    v_G = cp.flow.speed * np.asarray(cp.flow.direction_G, float) - frames.v_G[0]
    v_S = frames.C_GS[0].T @ v_G
    return float(np.arctan2(v_S[2], -v_S[1]))


def rigid_shares(ff, system, velocities):
    """Rigid-body kinetic-energy share (k,) of velocity eigenvectors (n_q, k) (forward, plunge and
    pitch about the body node, mass metric, as FreeFlight.flight_modes)."""
    n = system.n_q
    R = ff.rigid_body_modes(system)
    M = system.E[n:2 * n, n:2 * n]
    MR = M @ R
    RMR = R.T @ MR
    out = []
    for j in range(velocities.shape[1]):
        v = velocities[:, j]
        energy = np.real(np.conj(v) @ M @ v)
        c = np.linalg.solve(RMR, MR.T @ v)
        out.append(float(np.sum(np.real(np.abs(c) ** 2 * np.diag(RMR))) / energy) if energy > 0 else np.nan)
    return np.array(out)


def add_stiffness_damping(ff, system, beta):
    """Add stiffness-proportional structural damping D = beta K_el (beta in s; K_el the elastic
    stiffness of the structure at the current state, without loads) to a coupled free-flight
    system in place (Exudyn's geometrically exact beam does not apply a section damping matrix).
    Rigid-body motions carry no elastic stiffness, so they stay undamped."""
    from ..physics.linear import structural_matrices
    n = system.n_q
    free, T = system.structure.free, system.structure.T
    K = structural_matrices(ff.model, include_loads=False)[1]
    K = K[np.ix_(free, free)] if T is None else T.T @ K @ T
    system.A[n:2 * n, n:2 * n] -= beta * K
    return system


def sweep_point(case, condition, kind, initial, settings, stiffness_damping=0.0):
    """Trim + linearisation at one speed: dict of trim values, oscillatory modes (eigenvalues,
    displacement vectors, rigid shares) and the phugoid. stiffness_damping: beta (s) of a
    stiffness-proportional structural damping added to the linear system (a sensitivity)."""
    flight = case.flight_spec()
    ff = case.free_flight(condition, None, kind)
    trim_settings = replace(flight.trim, initial=dict(flight.trim.initial))
    if initial:
        trim_settings.initial.update(initial)
    trim = ff.trim(trim_settings)
    aoa = root_aoa(ff)
    system = ff.linearise(trim.state)
    if stiffness_damping:
        add_stiffness_damping(ff, system, stiffness_damping)
    lam, Q, V = oscillatory_modes(system, settings["min_frequency"], settings["max_frequency"])
    shares = rigid_shares(ff, system, V)
    _, phugoid, short = ff.flight_modes(system, reference_length=ff.coupling.reference_length,
                                        max_frequency=settings["max_frequency"])
    return {"trim": trim.values(), "root_aoa": aoa,
            "tip_deflection": trim.tip_deflection[ff.coupling.member], "lam": lam, "Q": Q, "shares": shares,
            "phugoid": None if phugoid is None else [phugoid.eigenvalue.real, phugoid.eigenvalue.imag],
            "short_period": None if short is None else [short.eigenvalue.real, short.eigenvalue.imag]}


def _pairs(row):
    return [None if np.isnan(l) else [float(l.real), float(l.imag)] for l in row]


def compare(entry, ref, tracked):
    """Differences from the reference arrays at the common speeds inside compare_range: trim AoA,
    elevon (deg), thrust (fraction), and per reference mode (the tracked branch nearest in
    frequency at the first compared speed) frequency (fraction) and damping (fraction, or absolute
    1/s where the reference damping is small); max over the speeds, tolerance and pass/fail."""
    tol = dict(DEFAULT_TOLERANCES, **ref.get("tolerances", {}))
    lo, hi = ref.get("compare_range", [-np.inf, np.inf])
    rs = np.asarray(ref["speeds_m_s"], float)
    ours = np.asarray(entry["speeds"], float)
    pairs = [(i, int(np.argmin(np.abs(ours - v)))) for i, v in enumerate(rs) if lo <= v <= hi]
    pairs = [(i, j) for i, j in pairs if abs(ours[j] - rs[i]) < 1e-6 and entry["trim_aoa_deg"][j] is not None]
    out = {"label": ref.get("label", "reference"), "source": ref.get("source", ""), "speeds": [float(rs[i]) for i, _ in pairs],
           "tolerances": tol}
    if not pairs:
        return out
    rows = []

    def line(quantity, diffs, tolerance, unit):
        diffs = np.asarray(diffs, float)
        worst = float(np.nanmax(np.abs(diffs))) if diffs.size and np.any(np.isfinite(diffs)) else None
        rows.append({"quantity": quantity, "max_difference": worst, "tolerance": tolerance, "unit": unit,
                     "differences": [None if not np.isfinite(d) else float(d) for d in diffs],
                     "pass": worst is not None and worst <= tolerance})

    for key, ref_key, t, unit in (("trim_aoa_deg", "trim_aoa_deg", tol["aoa_deg"], "deg"),
                                  ("trim_elevon_deg", "trim_elevon_deg", tol["elevon_deg"], "deg")):
        if ref_key in ref:
            line(key, [entry[key][j] - ref[ref_key][i] for i, j in pairs], t, unit)
    if "trim_thrust_N_per_engine" in ref:
        line("trim_thrust_N", [(entry["trim_thrust_N"][j] - ref["trim_thrust_N_per_engine"][i])
                               / abs(ref["trim_thrust_N_per_engine"][i]) for i, j in pairs],
             tol["thrust_fraction"], "fraction")
    if "frequencies_Hz" in ref and "damping_1_s" in ref:
        f_ref = 2 * np.pi * np.asarray(ref["frequencies_Hz"], float)
        d_ref = np.asarray(ref["damping_1_s"], float)
        compared = ref.get("compared_modes", [1, 2, 3])
        compared = list(range(1, int(compared) + 1)) if isinstance(compared, (int, float)) else list(compared)
        i0, j0 = pairs[0]
        mapping = []
        for m in [int(k) - 1 for k in compared if 1 <= int(k) <= f_ref.shape[0]]:
            w = tracked[j0].imag
            b = int(np.nanargmin(np.abs(w - f_ref[m, i0]))) if np.any(np.isfinite(w)) else None
            mapping.append({"reference_mode": m + 1, "branch": b})
            if b is None:
                continue
            lam = np.array([tracked[j, b] for _, j in pairs])
            fr = np.array([f_ref[m, i] for i, _ in pairs])
            dr = np.array([d_ref[m, i] for i, _ in pairs])
            line(f"reference_mode_{m + 1}_frequency", (lam.imag - fr) / fr, tol["frequency_fraction"], "fraction")
            # damping: within damping_fraction of the reference or damping_absolute (1/s), whichever is larger
            allowed = np.maximum(tol["damping_fraction"] * np.abs(dr), tol["damping_absolute"])
            diff = lam.real - dr
            ratio = np.abs(diff) / allowed
            worst = float(np.nanmax(ratio)) if np.any(np.isfinite(ratio)) else None
            rows.append({"quantity": f"reference_mode_{m + 1}_damping", "max_difference": float(np.nanmax(np.abs(diff)))
                         if worst is not None else None, "max_ratio_to_allowed": worst, "unit": "1/s",
                         "tolerance": f"max({tol['damping_fraction']:g} x |reference|, {tol['damping_absolute']:g} 1/s)",
                         "differences": [None if not np.isfinite(d) else float(d) for d in diff],
                         "pass": worst is not None and worst <= 1.0})
        out["mode_branches"] = mapping
    if "flutter_speed_m_s" in ref and entry.get("flutter"):
        line("flutter_speed", [(entry["flutter"]["speed"] - ref["flutter_speed_m_s"]) / ref["flutter_speed_m_s"]],
             tol["flutter_speed_fraction"], "fraction")
    out["rows"] = rows
    out["all_pass"] = all(r["pass"] for r in rows)
    return out


def run(case, name, settings, progress=QUIET):
    """Result per model: speeds, trim_alpha_deg (body), trim_aoa_deg (root strip), trim_elevon_deg
    (the pitch control: the flap, else the control surface trimmed; none without either),
    trim_thrust_N (per propulsor), tip_deflection, eigenvalues (per speed, [real, imag] of the
    tracked modes, rad/s; null where a branch has no match), rigid_share (per speed and mode),
    phugoid, short_period (per speed), failed ({speed, error}), flutter (first crossing: speed,
    frequency_rad_s, mode, rigid_share, kind) and comparison (with `reference`)."""
    base = _condition(case, name, settings)
    speeds = speed_range(settings, f"analyses.{name}")
    ref = reference_of(case, name, settings)
    result, figures, failures, warnings = {"condition": base.name}, [], [], []
    for kind in settings["models"]:
        task = progress.task(f"{kind} trim and modes over speed", len(speeds))
        seed, points = None, []
        for k, V in enumerate(speeds):
            c = replace(base, speed=float(V), name=f"{base.name} at {V:g} m/s")
            try:
                try:
                    p = sweep_point(case, c, kind, seed, settings)
                except SolverError:
                    if seed is None:
                        raise
                    p = sweep_point(case, c, kind, None, settings)   # retry from the case's initial values
                seed = p["trim"]
                note = f"{V:g} m/s: alpha {np.rad2deg(p['trim']['alpha']):.2f} deg" + "".join(
                    f", {k} {np.rad2deg(v):.2f} deg" for k, v in p["trim"].items() if k not in ("alpha", "thrust"))
            except SolverError as error:
                p = {"error": str(error)}
                failures.append(f"{kind}, {V:g} m/s: {error}")
                note = f"{V:g} m/s: no trim"
            points.append(p)
            task.update(k + 1, note=note)
        good = [p if "error" not in p else {"lam": None, "Q": None} for p in points]
        tracked, macs = track([p["lam"] for p in good], [p["Q"] for p in good], settings["n_modes"],
                              settings["min_mac"])
        shares = np.full(tracked.shape, np.nan)
        for i, p in enumerate(points):
            if "error" in p:
                continue
            for b in range(tracked.shape[1]):
                hit = np.nonzero(p["lam"] == tracked[i, b])[0]
                if hit.size:
                    shares[i, b] = p["shares"][hit[0]]

        def col(f):
            return [None if "error" in p else f(p) for p in points]

        entry = {"speeds": speeds.tolist(),
                 "trim_alpha_deg": col(lambda p: float(np.rad2deg(p["trim"]["alpha"]))),
                 "trim_aoa_deg": col(lambda p: float(np.rad2deg(p["root_aoa"]))),
                 "trim_controls_deg": {c.name: col(lambda p, c=c: float(np.rad2deg(p["trim"][c.name])))
                                       for c in case.control_surfaces()},
                 "trim_thrust_N": col(lambda p: float(p["trim"]["thrust"])),
                 "tip_deflection": col(lambda p: float(p["tip_deflection"])),
                 "eigenvalues": [_pairs(row) for row in tracked],
                 "rigid_share": [[None if np.isnan(s) else float(s) for s in row] for row in shares],
                 "tracking_mac": [[None if np.isnan(m) else float(m) for m in row] for row in macs],
                 "phugoid": col(lambda p: p["phugoid"]), "short_period": col(lambda p: p["short_period"]),
                 "failed": [{"speed": float(V), "error": p["error"]} for V, p in zip(speeds, points) if "error" in p]}
        # the pitch control of the trim: the single flap, else the control surface trimmed (e.g. an elevator)
        trimmed = [n for n in case.flight_spec().trim.variables if n in entry["trim_controls_deg"]]
        pitch_control = "flap" if "flap" in entry["trim_controls_deg"] else (trimmed[0] if trimmed else None)
        if pitch_control is not None:
            entry["trim_elevon_deg"] = entry["trim_controls_deg"][pitch_control]
        cross = crossings(speeds, tracked)
        entry["flutter"] = None
        if cross:
            f = cross[0]
            i, b = f["index"], f["mode"]
            share = np.nanmean([s for s in (shares[i, b], shares[i + 1, b]) if np.isfinite(s)] or [np.nan])
            entry["flutter"] = {"speed": f["speed"], "frequency_rad_s": f["frequency_rad_s"], "mode": b,
                                "rigid_share": None if np.isnan(share) else float(share),
                                # rigid-body kinetic-energy share of the crossing mode (forward, plunge, pitch)
                                "kind": "body-freedom flutter" if share >= BODY_FREEDOM_SHARE else "wing flutter",
                                "all_crossings": [{k: v for k, v in c.items() if k != "index"} for c in cross]}
        if ref is not None:
            entry["comparison"] = compare(entry, ref, tracked)
            missed = [r for r in entry["comparison"].get("rows", []) if not r["pass"]]
            if missed:
                warnings.append(f"{kind}: against {entry['comparison']['label']}, outside the tolerance: " + "; ".join(
                    f"{r['quantity']} (max {r['max_difference']:.3g} {r['unit'].split(' ')[0]}, tolerance {r['tolerance']})"
                    if r["max_difference"] is not None else f"{r['quantity']} (no common point)" for r in missed))
        result[kind] = entry
        label = ref.get("label", "reference") if ref else None
        figures.append(FigureData(f"{case.name}_{name}_{kind}_trim.png", "trim_speed_sweep", dict(
            speeds=speeds, aoa_deg=entry["trim_aoa_deg"],
            elevon_deg=entry.get("trim_elevon_deg", [0.0] * len(speeds)),
            thrust_N=entry["trim_thrust_N"], reference=ref, reference_label=label,
            title=f"{case.name}: trim over airspeed ({kind})")))
        figures.append(FigureData(f"{case.name}_{name}_{kind}_modes.png", "tracked_modes_speed", dict(
            speeds=speeds, eigenvalues=tracked, reference=ref, reference_label=label,
            flutter=entry["flutter"], title=f"{case.name}: tracked modes over airspeed ({kind})")))
        figures.append(FigureData(f"{case.name}_{name}_{kind}_locus.png", "tracked_root_locus", dict(
            speeds=speeds, eigenvalues=tracked, reference=ref, reference_label=label,
            title=f"{case.name}: root locus over airspeed ({kind})")))
    return AnalysisOutput(result, figures, warnings=warnings, failures=failures)



#: the declared results (base.AnalysisType.outputs)
RESULTS = {"condition": VALUE, MODEL: {
    "speeds": LIST, "trim_alpha_deg": LIST, "trim_aoa_deg": LIST, "trim_elevon_deg": LIST, "trim_controls_deg": {ANY_KEY: LIST},
    "trim_thrust_N": LIST,
    "tip_deflection": LIST, "eigenvalues": LIST, "rigid_share": LIST, "tracking_mac": LIST, "phugoid": LIST,
    "short_period": LIST, "failed": [OPEN],
    "flutter": {"speed": VALUE, "frequency_rad_s": VALUE, "mode": VALUE, "rigid_share": VALUE, "kind": VALUE,
                "all_crossings": [OPEN]},
    "comparison": OPEN}}

ANALYSIS = AnalysisType("trim_speed_sweep", SCHEMA, run, check=check, outputs=RESULTS)
