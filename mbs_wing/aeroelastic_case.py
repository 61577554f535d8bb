"""Case-file support of the aeroelastic analyses: the [aero] table and the analysis types
'flutter' (stability sweeps with strip theory and/or the VLM, with convergence tables),
'flutter_deformation' (flutter about deformed static states) and 'flutter_time_response'
(nonlinear time response against the linear eigenvalue). Importing this module registers them.
"""
from dataclasses import replace
from pathlib import Path

import numpy as np

from .case import Field, Table, REQUIRED, register_table, register_analysis, TOP_LEVEL, ANALYSIS_TYPES
from .runners import register_runner, RUNNERS
from .model import build_model
from .aero_coupling import AeroCoupling, FlowCondition
from .aero_models import make_operator
from .stability import sweep, flutter_versus_deformation
from .aeroelastic import linearise_coupled, static_aeroelastic
from .response import mode_response
from .static import StaticSettings
from .errors import InputError
from . import stability_plots, plots

STRIP = Table("Strip-theory section data (thin airfoil, per strip).", (
    Field("lift_slope", "number", 2 * np.pi, "1/rad", "2D lift-curve slope", gt=0),
    Field("alpha0", "number", 0.0, "rad", "zero-lift angle"),
    Field("cm0", "number", 0.0, "-", "pitching-moment coefficient about the aerodynamic centre"),
    Field("ac_fraction", "number", 0.25, "-", "aerodynamic centre, chord fraction aft of the leading edge", ge=0, le=1),
    Field("unsteady", "string", "fit", description="'fit' (lags fitted to Theodorsen's function), 'jones' "
          "(R.T. Jones two-lag Wagner approximation), 'peters' (Peters' finite-state inflow) or 'quasi_steady'",
          choices=("fit", "jones", "peters", "quasi_steady")),
    Field("n_lags", "integer", 6, description="lag states per strip for 'fit', inflow states for 'peters'", ge=1),
    Field("added_mass", "bool", True, description="non-circulatory (added-mass) terms"),
    Field("cd0", "number", 0.0, "-", "profile drag coefficient (nonlinear steady loads of free flight)", ge=0),
    Field("flap_effectiveness", "number", 0.0, "-", "lift per rad of flap / lift per rad of incidence", ge=0),
    Field("flap_cm", "number", 0.0, "1/rad", "pitching-moment coefficient per rad of flap"),
    Field("compressibility", "string", "none", description="'prandtl_glauert': lift slope, cm0 and flap cm of "
          "each free-flight condition times 1/sqrt(1 - M^2) (M of the condition); 'none': incompressible",
          choices=("none", "prandtl_glauert")),
))

VLM = Table("Vortex-lattice settings (continuous-time state space with wake states).", (
    Field("n_chordwise", "integer", 4, description="chordwise panels", ge=1),
    Field("spanwise_subdivisions", "integer", 1, description="spanwise panels per beam element", ge=1),
    Field("chord_spacing", "string", "uniform", choices=("uniform", "cosine")),
    Field("wake_length_chords", "number", 20.0, "chords", "wake length", gt=0),
    Field("induced_drag", "string", "trefftz", description="free-flight VLM loads: each strip's force along "
          "the free stream from the Trefftz plane ('trefftz') or the near-field Kutta-Joukowski force "
          "('near_field')", choices=("trefftz", "near_field")),
))

AERO = Table("Aerodynamics of one member (strips = its beam elements).", (
    Field("member", "string", REQUIRED, description="lifting member"),
    Field("chord", "number", REQUIRED, "m", "chord (or its root value with `chord_table`)", gt=0),
    Field("reference_axis_chord", "number", REQUIRED, "-", "beam reference axis, chord fraction aft of the leading edge",
          ge=0, le=1),
    Field("chord_table", "free", None, "m", "[[s, chord], ...] piecewise linear along the member's arc length "
          "(overrides `chord`)"),
    Field("reference_axis_table", "free", None, "-", "[[s, fraction], ...] piecewise linear (overrides "
          "`reference_axis_chord`)"),
    Field("density", "number", REQUIRED, "kg/m^3", "air density", gt=0),
    Field("flow_direction", "vector3", [1.0, 0.0, 0.0], "-", "direction of the air velocity relative to the model"),
    Field("mirror_plane", "string", "none", description="'xz': the root lies on a symmetry plane (VLM image "
          "of the other half wing)", choices=("none", "xz")),
    Field("strip", "table", {}, description="strip-theory settings", table=STRIP),
    Field("vlm", "table", {}, description="VLM settings", table=VLM),
    Field("references_note", "string", "", description="what the references assumed"),
))

_SWEEP_FIELDS = (
    Field("models", "strings", ["strip", "vlm"], description="aerodynamic models", choices=("strip", "vlm")),
    Field("speed_range", "numbers", REQUIRED, "m/s", "[first, last, step] airspeeds of the sweep", gt=0),
    Field("n_modes", "integer", 6, description="structural modes tracked", ge=1),
    Field("static_steps", "integer", 4, description="load steps of each static aeroelastic solve", ge=1),
)

UNSTEADY_VARIANTS = Field("strip_unsteady_variants", "strings", None, description="also the strip model with "
                          "these unsteady models, 'fit[:n]', 'jones', 'peters:n' (n inflow states) or 'quasi_steady' "
                          "(sensitivity to the lift-deficiency approximation; JSON: flutter "
                          "<analysis>.strip_unsteady.<variant>, flight_modes strip.unsteady_variants.<variant>.<condition>)")

FLUTTER = Table("Flutter and divergence speed sweeps about the static aeroelastic states.", _SWEEP_FIELDS + (
    UNSTEADY_VARIANTS,
    Field("convergence_elements", "integers", None, description="beam element counts of the convergence table", ge=1),
    Field("convergence_chordwise", "integers", None, description="VLM chordwise panel counts of the convergence table", ge=1),
    Field("convergence_wake_chords", "numbers", None, "chords", "VLM wake lengths of the convergence table", gt=0),
))

FLUTTER_DEFORMATION = Table("Flutter about deformed static states: the root is pitched by each angle "
                            "(with the case's gravity), the wing deflects, flutter is found about that state.",
                            _SWEEP_FIELDS + (
    Field("root_angles_deg", "numbers", REQUIRED, "deg", "root angles of attack"),
))

FLUTTER_TIME = Table("Nonlinear time response from a small perturbation along the flutter mode at factors of the "
                     "flutter speed, against the linear eigenvalue.", _SWEEP_FIELDS + (
    Field("speed_factors", "numbers", [0.9, 1.1], "-", "multiples of the flutter speed", gt=0),
    Field("amplitude", "number", 2e-3, "m", "largest coordinate of the initial perturbation", gt=0),
    Field("t_end", "number", 2.0, "s", "simulated time", gt=0),
    Field("step_size", "number", 2e-3, "s", "time step", gt=0),
))


def _register():
    if "aero" not in TOP_LEVEL:
        register_table("aero", AERO, description="aerodynamics ([aero], [aero.strip], [aero.vlm])")
    for name, table, runner in (("flutter", FLUTTER, run_flutter), ("flutter_deformation", FLUTTER_DEFORMATION,
                                run_flutter_deformation), ("flutter_time_response", FLUTTER_TIME, run_flutter_time_response)):
        if name not in ANALYSIS_TYPES:
            register_analysis(name, table, result_roots=("divergence", "sweep") if name == "flutter" else ())
        if name not in RUNNERS:
            register_runner(name, runner)


def _aero(case):
    aero = case.data.get("aero")
    if not aero:
        raise InputError("aero", "this analysis needs an [aero] table")
    return aero


def _speeds(analysis, where):
    r = analysis["speed_range"]
    if len(r) != 3 or not r[0] < r[1]:
        raise InputError(f"{where}.speed_range", f"must be [first, last, step] with first < last, got {r}")
    return np.arange(r[0], r[1] + 0.5 * r[2], r[2])


def _table(value, where, low=None, high=None):
    try:
        t = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(where, "must be a list of [s, value] pairs of numbers") from None
    if t.ndim != 2 or t.shape[1] != 2 or t.shape[0] < 2 or not np.all(np.isfinite(t)):
        raise InputError(where, "must be a list of at least two [s, value] pairs of finite numbers")
    if np.any(np.diff(t[:, 0]) <= 0):
        raise InputError(where, "arc lengths s must increase")
    if (low is not None and np.any(t[:, 1] <= low)) or (high is not None and np.any(t[:, 1] > high)):
        raise InputError(where, f"values must be within ({low}, {high}]")
    return t


def aero_distribution(model, aero):
    """Chord (m) and reference-axis chord fraction at the nodes of the aero member."""
    s = model.members[aero["member"]].axis.s
    chord = np.full(s.size, aero["chord"])
    ref = np.full(s.size, aero["reference_axis_chord"])
    if aero["chord_table"] is not None:
        t = _table(aero["chord_table"], "aero.chord_table", low=0.0)
        chord = np.interp(s, t[:, 0], t[:, 1])
    if aero["reference_axis_table"] is not None:
        t = _table(aero["reference_axis_table"], "aero.reference_axis_table", low=-1e-12, high=1.0)
        ref = np.interp(s, t[:, 0], t[:, 1])
    return chord, ref


def build_coupling(case, kind, elements=None, root_angle_deg=0.0, speed=None, vlm_overrides=None):
    """AeroCoupling of the case's model (optionally refined to `elements`, root pitched by
    root_angle_deg) with the `kind` ('strip' or 'vlm') aerodynamics of its [aero] table."""
    aero = _aero(case)
    spec = case.model_spec(elements=elements)
    if root_angle_deg:
        spec.members = [replace(m, segments=[replace(s, twist_deg=tuple(np.asarray(s.twist_deg) + root_angle_deg))
                                             for s in m.segments]) for m in spec.members]
    model = build_model(spec)
    if kind == "strip":
        options = dict(aero["strip"])
        if options.pop("compressibility") != "none":
            raise InputError("aero.strip.compressibility", "compressibility needs a Mach number: it applies to "
                             "free-flight conditions ([[flight.conditions]]) only; set it to 'none' here")
    else:
        options = {**aero["vlm"], **(vlm_overrides or {})}
        options.pop("induced_drag", None)   # steady free-flight loads only
        if aero["mirror_plane"] != "none":
            options["mirror_plane"] = aero["mirror_plane"]
    chord, ref = aero_distribution(model, aero)
    operator = make_operator(model, aero["member"], kind, chord, ref, **options)
    flow = FlowCondition(speed or 10.0, aero["density"], direction_G=tuple(aero["flow_direction"]))
    coupling = AeroCoupling(model, aero["member"], flow, operator)
    coupling.chord = float(np.mean(chord))
    return coupling


def _point(p):
    return None if p is None else {"speed": p.speed, "frequency_rad_s": p.frequency_rad_s}


def _sweep_json(result):
    return {"speeds": result.speeds.tolist(), "eigenvalues_real": result.eigenvalues.real.tolist(),
            "eigenvalues_imag": result.eigenvalues.imag.tolist(), "labels": result.labels,
            "min_static_stiffness": result.min_static_stiffness.tolist(), "timings_s": result.timings,
            "stopped": result.stopped}


def strip_unsteady_variant(case, variant, where):
    """A copy of case whose [aero.strip] unsteady model is `variant`: 'fit', 'fit:n', 'jones',
    'peters:n' or 'quasi_steady' (InputError naming `where` otherwise)."""
    import copy
    kind, _, count = variant.partition(":")
    if kind not in ("fit", "jones", "peters", "quasi_steady") or (count and not count.isdigit()) \
            or (kind == "peters" and not count) or (count and kind in ("jones", "quasi_steady")):
        raise InputError(where, f"unknown unsteady variant {variant!r}: use 'fit', 'fit:n', 'jones', 'peters:n' "
                                "(n inflow states) or 'quasi_steady'")
    other = copy.copy(case)
    other.data = dict(case.data)
    other.data["aero"] = dict(case.data["aero"])
    strip = dict(case.data["aero"]["strip"], unsteady=kind)
    if count:
        if int(count) < 2:
            raise InputError(where, f"unsteady variant {variant!r}: at least 2 states")
        strip["n_lags"] = int(count)
    other.data["aero"]["strip"] = strip
    return other


def strip_unsteady_variants(case, name, analysis):
    """{variant: case copy} of the analysis' strip_unsteady_variants, all checked before any
    computation (a bad entry must not cost the results of the others)."""
    return {v: strip_unsteady_variant(case, v, f"analyses.{name}.strip_unsteady_variants[{i}]")
            for i, v in enumerate(analysis["strip_unsteady_variants"] or [])}


def run_flutter(case, name, analysis, out_dir):
    """Flutter/divergence sweeps with each model, figures, convergence tables. JSON:
    <name>.<model>.speed / frequency_rad_s, and top-level divergence.<model>.speed and
    sweep.<model> (speeds, tracked eigenvalues)."""
    speeds = _speeds(analysis, f"analyses.{name}")
    aero = _aero(case)
    member = aero["member"]
    variants = strip_unsteady_variants(case, name, analysis)
    result, divergence, sweeps, figures = {}, {}, {}, []
    settings = StaticSettings(n_steps=analysis["static_steps"])
    loading = {}
    for kind in analysis["models"]:
        cp = build_coupling(case, kind)
        loading[kind] = span_loading(cp)
        sw = sweep(cp, speeds, n_modes=analysis["n_modes"], static_settings=settings)
        result[kind] = _point(sw.flutter) or {"speed": None, "frequency_rad_s": None}
        result[kind]["n_aero_states"] = int(cp.ss.n_states)
        result[kind]["elements"] = len(cp.handle.elements)
        divergence[kind] = {"speed": sw.divergence.speed if sw.divergence else None}
        sweeps[kind] = _sweep_json(sw)
        figures.append(stability_plots.plot_vg_vf(sw, Path(out_dir) / f"{case.name}_{name}_{kind}_vg.png",
                                                  f"{case.name}: V-g / V-f ({kind})"))
        figures.append(stability_plots.plot_root_locus(sw, Path(out_dir) / f"{case.name}_{name}_{kind}_locus.png",
                                                       f"{case.name}: root locus ({kind})"))
        if sw.flutter is not None:
            cp.set_flow(replace(cp.flow, speed=sw.flutter.speed))
            static_aeroelastic(cp, settings)
            system = linearise_coupled(cp)
            figures.append(stability_plots.plot_complex_mode(
                cp.model, member, system, sw.flutter.eigenvalue, Path(out_dir) / f"{case.name}_{name}_{kind}_mode.png",
                f"{case.name}: flutter mode ({kind}, {sw.flutter.speed:.2f} m/s)"))
        result[kind]["convergence"] = _convergence(case, kind, analysis, speeds, settings)
    if variants:
        result["strip_unsteady"] = {}
        for variant, other in variants.items():
            sw = sweep(build_coupling(other, "strip"), speeds, n_modes=analysis["n_modes"], static_settings=settings)
            result["strip_unsteady"][variant] = {**(_point(sw.flutter) or {"speed": None, "frequency_rad_s": None}),
                                                 "divergence": sw.divergence.speed if sw.divergence else None}
    result["span_loading"] = loading
    if len(loading) > 1:
        figures.append(plots.plot_time_histories(
            np.asarray(loading[analysis["models"][0]]["s"]), {k: np.asarray(v["cl"]) for k, v in loading.items()},
            Path(out_dir) / f"{case.name}_{name}_span_loading.png", "section lift coefficient per rad",
            f"{case.name}: steady span loading of the undeformed wing", xlabel="arc length from the root [m]"))
    result["mesh"] = {"elements": case.member_elements(member), "vlm": dict(aero["vlm"]), "strip": dict(aero["strip"])}
    result["_top_level"] = {"divergence": divergence, "sweep": sweeps}
    return result, figures


def span_loading(coupling, speed=10.0):
    """Steady section lift-curve slope along the span of the undeformed member: cl_alpha_j =
    F_n,j / (q c_j w_j alpha) for a uniform small incidence; also the total lift relative to 2 pi
    strip theory. Explains the strip/VLM difference (finite-span lift loss)."""
    cp = coupling
    cp.set_flow(replace(cp.flow, speed=speed))
    N = cp.n_strips
    u = np.concatenate([np.full(N, speed), np.zeros(N)])   # w_ref = V alpha with alpha = 1 rad (linear)
    F = cp.D_ss @ u
    h = cp.handle
    widths = h.axis.element_lengths
    s_mid = 0.5 * (h.axis.s[:-1] + h.axis.s[1:])
    q = 0.5 * cp.flow.density * speed ** 2
    c = np.full(N, cp.chord)
    cl = F[:N] / (q * c * widths)
    return {"s": s_mid.tolist(), "cl": cl.tolist(), "lift_relative_to_2pi_strips": float(F[:N].sum() / (q * 2 * np.pi * (c * widths).sum()))}


def _convergence(case, kind, analysis, speeds, settings):
    """Flutter and divergence speeds over the convergence parameters of analysis (list of rows)."""
    rows = []
    grid = [("elements", n, dict(elements=n)) for n in (analysis["convergence_elements"] or [])]
    if kind == "vlm":
        grid += [("n_chordwise", m, dict(vlm_overrides={"n_chordwise": m})) for m in (analysis["convergence_chordwise"] or [])]
        grid += [("wake_length_chords", L, dict(vlm_overrides={"wake_length_chords": L}))
                 for L in (analysis["convergence_wake_chords"] or [])]
    for parameter, value, kwargs in grid:
        cp = build_coupling(case, kind, **kwargs)
        sw = sweep(cp, speeds, n_modes=analysis["n_modes"], static_settings=settings)
        rows.append({"parameter": parameter, "value": value, "n_aero_states": int(cp.ss.n_states),
                     "flutter_speed": sw.flutter.speed if sw.flutter else None,
                     "flutter_frequency_rad_s": sw.flutter.frequency_rad_s if sw.flutter else None,
                     "divergence_speed": sw.divergence.speed if sw.divergence else None})
    return rows


def run_flutter_deformation(case, name, analysis, out_dir):
    """Flutter speed about deformed static states (root angle, gravity) for each model."""
    speeds = _speeds(analysis, f"analyses.{name}")
    settings = StaticSettings(n_steps=analysis["static_steps"])
    result, figures = {}, []
    for kind in analysis["models"]:
        points = flutter_versus_deformation(lambda a: build_coupling(case, kind, root_angle_deg=a),
                                            analysis["root_angles_deg"], speeds, n_modes=analysis["n_modes"],
                                            static_settings=settings)
        result[kind] = points
        figures.append(stability_plots.plot_flutter_trend(
            points, Path(out_dir) / f"{case.name}_{name}_{kind}.png",
            f"{case.name}: flutter about deformed states ({kind})"))
    return result, figures


def run_flutter_time_response(case, name, analysis, out_dir):
    """Nonlinear coupled time response at factors of the flutter speed vs linear eigenvalues."""
    speeds = _speeds(analysis, f"analyses.{name}")
    settings = StaticSettings(n_steps=analysis["static_steps"])
    result, figures = {}, []
    for kind in analysis["models"]:
        sw = sweep(build_coupling(case, kind), speeds, n_modes=analysis["n_modes"], static_settings=settings)
        if sw.flutter is None:
            raise InputError(f"analyses.{name}.speed_range", f"no flutter found with {kind} aerodynamics in the range")
        runs, series = [], {}
        for factor in analysis["speed_factors"]:
            cp = build_coupling(case, kind, speed=factor * sw.flutter.speed)
            history, lam, fit = mode_response(cp, sw.flutter.eigenvalue, analysis["amplitude"], analysis["t_end"],
                                              analysis["step_size"])
            runs.append({"speed_factor": factor, "speed": factor * sw.flutter.speed,
                         "linear": [lam.real, lam.imag], "nonlinear_fit": [fit.sigma, fit.omega],
                         "rate_rel_diff": abs(fit.sigma - lam.real) / abs(lam.real),
                         "frequency_rel_diff": abs(fit.omega - lam.imag) / abs(lam.imag),
                         "t": history.t.tolist(), "tip": history.data["signal"].tolist()})
            series[f"{factor:g} x Vf (fit {fit.sigma:+.3f} {fit.omega:+.2f}i, linear {lam.real:+.3f} {lam.imag:+.2f}i)"] = \
                history.data["signal"] - history.data["signal"][0]
        result[kind] = {"flutter_speed": sw.flutter.speed, "runs": runs}
        figures.append(plots.plot_time_histories(history.t, series, Path(out_dir) / f"{case.name}_{name}_{kind}.png",
                                                 "tip flatwise displacement change [m]",
                                                 f"{case.name}: nonlinear response near flutter ({kind})"))
    return result, figures


_register()
