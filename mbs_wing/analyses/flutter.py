"""Analysis 'flutter': flutter and divergence speed sweeps about the static aeroelastic states
with strip theory and/or the VLM, convergence tables and unsteady-model variants."""
from dataclasses import replace

import numpy as np

from ..physics.convergence import richardson
from ..physics.stability import sweep, unstable_json, unstable_message
from ..physics.static import StaticSettings
from ..schema import Field, Table
from .aero_fields import SWEEP_FIELDS, UNSTEADY_VARIANTS, check_sweep, unsteady_variants
from ..progress import QUIET
from ..errors import InputError
from .base import AnalysisOutput, AnalysisType, FigureData, check_mode_count, speed_range
from .base import ANY_KEY, LIST, MODEL, OPEN, VALUE

SCHEMA = Table("Flutter and divergence speed sweeps about the static aeroelastic states.", SWEEP_FIELDS + (
    UNSTEADY_VARIANTS,
    Field("elements", "integer", None, description="beam elements of the aerodynamic member for this analysis "
          "(default: the case's mesh; the structure and the strips / VLM columns are refined together)", ge=1),
    Field("convergence_elements", "integers", None, description="beam element counts of the convergence table", ge=1, study=True),
    Field("convergence_chordwise", "integers", None, description="VLM chordwise panel counts of the convergence table", ge=1, study=True),
    Field("convergence_wake_chords", "numbers", None, "chords", "VLM wake lengths of the convergence table", gt=0, study=True),
    Field("structural_modes", "integer", None, description="opt-in approximation: the coupled systems of the "
          "sweeps projected on this many lowest in-vacuo modes of the beam (at least n_modes; default: the "
          "full beam model). Faster eigen-solves; its error against the full beam is the user's to measure "
          "(20 modes: within 1e-6 of the bundled Goland and Patil VLM flutter speeds)", ge=1),
))


def point_json(point):
    return {"speed": None if point is None else point.speed,
            "frequency_rad_s": None if point is None else point.frequency_rad_s}


def flutter_json(sw):
    """Flutter speed and frequency of a SweepResult and the eigenvalues ([re, im]) already
    unstable at its first speed (null when it started stable: then a null speed means no
    flutter in the range)."""
    return {**point_json(sw.flutter), "unstable_at_first_speed": unstable_json(sw)}


def sweep_json(result):
    return {"speeds": result.speeds.tolist(), "eigenvalues_real": result.eigenvalues.real.tolist(),
            "eigenvalues_imag": result.eigenvalues.imag.tolist(), "labels": result.labels,
            "min_static_stiffness": result.min_static_stiffness.tolist(), "timings_s": result.timings,
            "stopped": result.stopped, "structural_shares": result.structural_shares.tolist(),
            "unstable_at_start": [{"eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag], "mode": m.mode,
                                   "label": m.label, "structural_share": m.structural_share}
                                  for m in result.unstable_at_start]}


def sweep_figure_data(sw):
    """Keyword data of the V-g / V-f and root-locus figures of a SweepResult."""
    return dict(speeds=sw.speeds, eigenvalues=sw.eigenvalues, labels=sw.labels,
                flutter=None if sw.flutter is None else sw.flutter.speed,
                divergence=None if sw.divergence is None else sw.divergence.speed)


def span_loading(coupling, speed=10.0):
    """Steady section lift-curve slope along the span of the undeformed member: cl_alpha_j =
    F_n,j / (q c_j w_j alpha) for a uniform small incidence (c_j the strip's own chord); also the
    total lift relative to 2 pi strip theory. Explains the strip/VLM difference (finite-span
    lift loss)."""
    cp = coupling
    flow = replace(cp.flow, speed=speed)
    N = cp.n_strips
    u = np.concatenate([np.full(N, speed), np.zeros(N)])   # w_ref = V alpha with alpha = 1 rad (linear)
    # the main member's strips (further surfaces follow them); the steady gain at `flow`, the
    # coupling left at its own
    main = cp.geometry.member_strips[cp.member]
    F = (cp.operator_cache.at(flow).D_ss @ u)[main]
    chord = cp.chord[main]
    axis = cp.handle.axis
    widths = axis.element_lengths
    s_mid = 0.5 * (axis.s[:-1] + axis.s[1:])
    q = 0.5 * flow.density * speed ** 2
    cl = F / (q * chord * widths)
    return {"s": s_mid.tolist(), "cl": cl.tolist(),
            "lift_relative_to_2pi_strips": float(F.sum() / (q * 2 * np.pi * (chord * widths).sum()))}


def convergence_rows(case, kind, settings, speeds, static, progress=QUIET, warnings=None):
    """Flutter and divergence speeds over the convergence parameters of the settings (a sweep
    that starts unstable adds a message to warnings)."""
    rows = []
    mesh = dict(elements=settings["elements"])
    grid = [("elements", n, dict(elements=n)) for n in (settings["convergence_elements"] or [])]
    if kind == "vlm":
        grid += [("n_chordwise", m, dict(mesh, vlm_overrides={"n_chordwise": m}))
                 for m in (settings["convergence_chordwise"] or [])]
        grid += [("wake_length_chords", L, dict(mesh, vlm_overrides={"wake_length_chords": L}))
                 for L in (settings["convergence_wake_chords"] or [])]
    for parameter, value, kwargs in grid:
        cp = case.coupling(kind, **kwargs)
        task = progress.task(f"{kind} sweep, {parameter} = {value:g}", len(speeds))
        sw = sweep(cp, speeds, n_modes=settings["n_modes"], static_settings=static, progress=task.update,
                   structural_modes=settings["structural_modes"])
        message = unstable_message(sw, f"{kind}, {parameter} = {value:g}")
        if message and warnings is not None:
            warnings.append(message)
        rows.append({"parameter": parameter, "value": value, "n_aero_states": int(cp.ss.n_states),
                     "flutter_speed": sw.flutter.speed if sw.flutter else None,
                     "flutter_frequency_rad_s": sw.flutter.frequency_rad_s if sw.flutter else None,
                     "unstable_at_first_speed": unstable_json(sw),
                     "divergence_speed": sw.divergence.speed if sw.divergence else None})
    return rows


def extrapolations(rows, base):
    """Richardson extrapolation (observed order, extrapolated value) of the flutter and
    divergence speeds over each mesh parameter of the convergence rows (elements, chordwise
    panels), the case's own mesh included. base: parameter -> (value, flutter speed,
    divergence speed) of the case's mesh."""
    out = {}
    for parameter, (value, flutter, divergence) in base.items():
        family = [r for r in rows if r["parameter"] == parameter and r["value"] != value]
        if len(family) < 2:
            continue
        n = [value] + [r["value"] for r in family]
        out[parameter] = {
            "flutter_speed": richardson(n, [flutter] + [r["flutter_speed"] for r in family]),
            "divergence_speed": richardson(n, [divergence] + [r["divergence_speed"] for r in family])}
    return out


def run(case, name, settings, progress=QUIET):
    """Sweeps with each model. Result (under the analysis name): <model>.speed / frequency_rad_s /
    unstable_at_first_speed / n_aero_states / elements / convergence, divergence.<model>.speed,
    sweep.<model> (speeds and tracked eigenvalues), span_loading.<model>,
    strip_unsteady.<variant>, mesh. <model>.unstable_at_first_speed: [[re, im], ...] of the
    eigenvalues already unstable at the first speed (then speed is null: the flutter speed lies
    below the range, and a warning says so), null when the sweep started stable."""
    speeds = speed_range(settings, f"analyses.{name}")
    variants = unsteady_variants(case, name, settings)
    static = StaticSettings(n_steps=settings["static_steps"])
    result, figures, warnings = {"divergence": {}, "sweep": {}, "span_loading": {}}, [], []
    title = f"{case.name}: {name}"
    for kind in settings["models"]:
        cp = case.coupling(kind, elements=settings["elements"])
        result["span_loading"][kind] = span_loading(cp)
        task = progress.task(f"{kind} sweep", len(speeds))
        sw = sweep(cp, speeds, n_modes=settings["n_modes"], static_settings=static, progress=task.update,
                   structural_modes=settings["structural_modes"])
        message = unstable_message(sw, kind)
        if message:
            warnings.append(message)
        result[kind] = {**flutter_json(sw), "n_aero_states": int(cp.ss.n_states),
                        "aero_state_reduction": cp.state_reduction, "aero_geometry": cp.aero_geometry,
                        "elements": len(cp.handle.elements)}
        result["divergence"][kind] = {"speed": sw.divergence.speed if sw.divergence else None}
        result["sweep"][kind] = sweep_json(sw)
        data = sweep_figure_data(sw)
        figures.append(FigureData(f"{case.name}_{name}_{kind}_vg.png", "vg_vf",
                                  dict(data, title=f"{title}: V-g / V-f ({kind})")))
        figures.append(FigureData(f"{case.name}_{name}_{kind}_locus.png", "root_locus",
                                  dict(speeds=sw.speeds, eigenvalues=sw.eigenvalues, title=f"{title}: root locus ({kind})")))
        if sw.flutter is not None and sw.flutter.mode_shape is not None:
            figures.append(FigureData(f"{case.name}_{name}_{kind}_mode.png", "complex_mode", dict(
                **sw.flutter.mode_shape, title=f"{title}: flutter mode ({kind}, {sw.flutter.speed:.2f} m/s)")))
        rows = convergence_rows(case, kind, settings, speeds, static, progress, warnings)
        result[kind]["convergence"] = rows
        if rows:
            nan = float("nan")
            speed = sw.flutter.speed if sw.flutter else nan
            divergence = sw.divergence.speed if sw.divergence else nan
            aero = case.aero_spec()
            base = {"elements": (len(cp.handle.elements), speed, divergence),
                    "n_chordwise": (aero.vlm.n_chordwise, speed, divergence)}
            result[kind]["extrapolated"] = extrapolations(
                [{k: (nan if v is None else v) for k, v in r.items()} for r in rows], base)
    if variants:
        result["strip_unsteady"] = {}
        for variant, other in variants.items():
            task = progress.task(f"strip sweep, unsteady {variant}", len(speeds))
            sw = sweep(other.coupling("strip", elements=settings["elements"]), speeds, n_modes=settings["n_modes"],
                       static_settings=static, progress=task.update,
                       structural_modes=settings["structural_modes"])
            message = unstable_message(sw, f"strip, unsteady {variant}")
            if message:
                warnings.append(message)
            result["strip_unsteady"][variant] = {**flutter_json(sw),
                                                 "divergence": sw.divergence.speed if sw.divergence else None}
    loading = result["span_loading"]
    if len(loading) > 1:
        first = loading[settings["models"][0]]
        figures.append(FigureData(f"{case.name}_{name}_span_loading.png", "time_histories", dict(
            t=np.asarray(first["s"]), series={k: np.asarray(v["cl"]) for k, v in loading.items()},
            ylabel="section lift coefficient per rad", xlabel="arc length from the root [m]",
            title=f"{case.name}: steady span loading of the undeformed wing")))
    aero = case.aero_spec()
    result["mesh"] = {"elements": settings["elements"] or case.member_elements(aero.member), "vlm": vars(aero.vlm),
                      "strip": vars(aero.strip)}
    return AnalysisOutput(result, figures, warnings)



#: the declared results (base.AnalysisType.outputs)
RESULTS = {MODEL: {"speed": VALUE, "frequency_rad_s": VALUE, "unstable_at_first_speed": LIST,
                   "n_aero_states": VALUE, "aero_state_reduction": OPEN, "aero_geometry": OPEN, "elements": VALUE,
                   "convergence": [OPEN],
                   "extrapolated": OPEN},
           "divergence": {MODEL: {"speed": VALUE}},
           "sweep": {MODEL: {"speeds": LIST, "eigenvalues_real": LIST, "eigenvalues_imag": LIST, "labels": LIST,
                             "min_static_stiffness": LIST, "timings_s": OPEN, "stopped": OPEN,
                             "structural_shares": LIST, "unstable_at_start": [OPEN]}},
           "span_loading": {MODEL: {"s": LIST, "cl": LIST, "lift_relative_to_2pi_strips": VALUE}},
           "strip_unsteady": {ANY_KEY: {"speed": VALUE, "frequency_rad_s": VALUE, "unstable_at_first_speed": LIST,
                                        "divergence": VALUE}},
           "mesh": OPEN}

def check(case, name, settings):
    """check_sweep, and structural_modes (when set) at least n_modes and at most the free
    coordinates of the analysis' mesh."""
    check_sweep(case, name, settings)
    modes = settings["structural_modes"]
    if modes is not None and modes < settings["n_modes"]:
        raise InputError(f"analyses.{name}.structural_modes", f"{modes} modes cannot hold the n_modes = "
                         f"{settings['n_modes']} tracked ones: give at least {settings['n_modes']} (or leave it out: "
                         "the full beam)")
    if modes is not None:
        check_mode_count(case, modes, f"analyses.{name}.structural_modes", settings["elements"])


ANALYSIS = AnalysisType("flutter", SCHEMA, run, check=check, outputs=RESULTS)
