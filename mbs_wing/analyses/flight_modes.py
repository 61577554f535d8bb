"""Analysis 'flight_modes': trim, linearisation about trim, phugoid and short period at every
flight condition with strip theory and/or the VLM, beside the same aircraft with a stiffened
wing, unsteady-model variants and a payload sweep (root locus over payload)."""
from dataclasses import replace

import numpy as np

from ..errors import InputError, SolverError
from ..physics.flight import flight_mode_shape
from ..schema import Field, Table
from .aero_fields import UNSTEADY_VARIANTS, check_vlm_sizes, unsteady_variants
from ..progress import QUIET
from .base import AnalysisOutput, AnalysisType, FigureData
from .base import ANY_KEY, LIST, MODEL, OPEN

SCHEMA = Table("Trim and flight-dynamic eigenvalues about trim for every flight condition.", (
    Field("models", "strings", ["strip", "vlm"], description="aerodynamic models", choices=("strip", "vlm"),
          unique=True),
    Field("conditions", "strings", None, description="condition names (default: all)", unique=True),
    Field("rigid_stiffness_factor", "number", None, "-", "also the same aircraft with all section stiffness "
          "multiplied by this factor (rigid-aircraft comparison)", gt=1, study=True),
    Field("max_frequency", "number", 50.0, "rad/s", "largest |lambda| considered for flight modes", gt=0),
    Field("elements", "integer", None, description="beam elements of the [aero] member for this analysis (default: "
          "the case's mesh; every member, its strips and VLM columns refined by the same factor)", ge=1),
    Field("payload_sweep_mass", "string", None, description="point mass varied for the root locus over payload"),
    Field("payload_sweep_values", "numbers", None, "kg", "its masses (condition: the first selected)", gt=0, study=True),
    UNSTEADY_VARIANTS,
))


def selected_conditions(case, name, settings):
    """FlightConditions of the analysis (all, or those named in its `conditions`)."""
    flight = case.flight_spec(f"analyses.{name}")
    if not settings["conditions"]:
        return flight.conditions
    return [flight.condition(c, f"analyses.{name}.conditions") for c in settings["conditions"]]


def check(case, name, settings):
    """[flight] and [aero] present, a free-body root, conditions and variants known, subsonic
    conditions with Prandtl-Glauert strips, the payload mass a point mass, the VLM within
    case.limits.max_panels."""
    conditions = selected_conditions(case, name, settings)
    if case.root_type != "free_body":
        raise InputError("root.type", f"analyses.{name} (flight_modes) needs a free-floating aircraft: root type "
                         f"'free_body', got {case.root_type!r}")
    unsteady_variants(case, name, settings)
    check_vlm_sizes(case, name, settings)
    flight = case.flight_spec(f"analyses.{name}")
    if "strip" in settings["models"] and case.aero_spec().strip.compressibility == "prandtl_glauert":
        for c in conditions:
            M = flight.mach(c)
            if M >= 1.0:
                i = [k.name for k in flight.conditions].index(c.name)
                raise InputError(f"flight.conditions[{i}].speed", f"Mach {M:.3f} at condition {c.name!r}: "
                                 "[aero.strip] compressibility 'prandtl_glauert' needs a subsonic Mach number")
    mass = settings["payload_sweep_mass"]
    if settings["payload_sweep_values"] and mass is None:
        raise InputError(f"analyses.{name}.payload_sweep_values", "needs payload_sweep_mass (the point mass whose "
                         "mass is varied)")
    if mass is not None:
        names = case.point_mass_names
        if mass not in names:
            raise InputError(f"analyses.{name}.payload_sweep_mass", f"unknown point mass {mass!r}; point masses: "
                             f"{', '.join(names) or 'none'}")


def _pair(mode):
    return None if mode is None else [mode.eigenvalue.real, mode.eigenvalue.imag]


def flight_point(case, condition, settings, stiffness_factor=None, kind="strip", initial=None, figures=None,
                 prefix=None):
    """Trim + linearisation + identified modes at one FlightCondition (dict for the JSON).
    initial: trim-variable values to start from (a nearby trim, e.g. of another aero model).
    figures: a list to which the phugoid and short-period mode-shape FigureData are appended
    (file names <prefix>_<mode>.png, listed in the point's 'figures')."""
    flight = case.flight_spec()
    ff = case.free_flight(condition, stiffness_factor, kind, elements=settings.get("elements"))
    trim_settings = replace(flight.trim, initial=dict(flight.trim.initial))
    if initial:
        trim_settings.initial.update({k: float(v) for k, v in initial.items() if k in trim_settings.variables})
    trim = ff.trim(trim_settings)
    system = ff.linearise(trim.state)
    reference_length = ff.coupling.reference_length
    modes, phugoid, short = ff.flight_modes(system, reference_length=reference_length,
                                            max_frequency=settings["max_frequency"])
    # the [aero] member's: its tip deflection and span (the reference span of the shares and the
    # mode shapes; the coupling's reference length is its mean chord); a half model's and a mirrored
    # full span's [aero] member is the right half wing
    member = ff.coupling.member
    span = ff.model.members[member].axis.s[-1] * (2.0 if ff.symmetric or case.is_full_span else 1.0)
    V, rho = flight.flow(condition)
    names = []
    if figures is not None:
        for mode in (phugoid, short, *ff.lateral_modes.values()):
            if mode is not None:
                filename = f"{prefix}_{mode.name}.png"
                names.append(filename)
                figures.append(FigureData(filename, "flight_mode", dict(
                    **flight_mode_shape(ff.model, member, system, mode), reference_length=reference_length,
                    title=f"{case.name} ({kind}, {condition.name}): {mode.name} "
                          f"{mode.eigenvalue.real:.4f} {mode.eigenvalue.imag:+.4f}i")))
    return {"name": condition.name, "figures": names, "speed_tas": V, "density": rho, "mach": flight.mach(condition),
            "compressibility": case.aero_spec().strip.compressibility if kind == "strip" else "none",
            "trim": {**trim_summary(trim),
                     "residual": trim.residual.tolist(), "iterations": trim.iterations, "weight": trim.weight,
                     "tip_deflection": trim.tip_deflection[member],
                     "tip_deflection_fraction": trim.tip_deflection[member] / span,
                     "tip_deflections": dict(trim.tip_deflection)},
            "phugoid": _pair(phugoid), "short_period": _pair(short),
            "modes": {"phugoid": _pair(phugoid), "short_period": _pair(short),
                      **{k: _pair(m) for k, m in ff.lateral_modes.items()}},
            "short_period_real_pair": ff.short_period_real_pair,
            "phugoid_real_pair": ff.phugoid_real_pair,
            "short_period_coupled": ff.short_period_coupled,
            "eigenvalues": [[l.real, l.imag, *c.tolist()] for l, c in sorted(modes, key=lambda m: abs(m[0]))[:20]],
            "deformed_shape": _span_nodes(case, ff.model, member).tolist()}


def _span_nodes(case, model, member):
    """(n, 3) nodes of the [aero] member; of a mirrored full span from the left tip to the right
    tip (its image reversed, the plane node once)."""
    image = case.mirror_image(member)
    right = model.node_positions(member)
    return right if image is None else np.vstack([model.node_positions(image)[:-1], right])


def guarded_point(case, condition, settings, warnings, stiffness_factor=None, kind="strip", initial=None, **kwargs):
    """flight_point, or {'name', 'error'} when trim or the static solution fails there (the other
    conditions are still computed; the message goes to `warnings` and the JSON). A trim that
    fails from `initial` (a neighbouring solution) is retried from the case's initial values."""
    try:
        try:
            return flight_point(case, condition, settings, stiffness_factor, kind, initial, **kwargs)
        except SolverError:
            if not initial:
                raise
            return flight_point(case, condition, settings, stiffness_factor, kind, None, **kwargs)
    except SolverError as error:
        what = f"{kind}, condition {condition.name!r}" + (" (rigid aircraft)" if stiffness_factor else "")
        warnings.append(f"{what}: {error}")
        return {"name": condition.name, "error": str(error), "phugoid": None, "short_period": None, "modes": None,
                "trim": None}


def trim_summary(trim):
    """The results entry of a TrimResult: alpha (rad), thrust (N), alpha_deg, controls_deg (every
    control surface's deflection by name, deg), and flap / flap_deg for a control named 'flap'."""
    out = {"alpha": trim.alpha, "thrust": trim.thrust, "alpha_deg": float(np.degrees(trim.alpha)),
           "controls_deg": {name: float(np.degrees(v)) for name, v in trim.controls.items()}}
    if "flap" in trim.controls:
        out.update(flap=trim.flap, flap_deg=float(np.degrees(trim.flap)))
    return out


def _trim_values(point):
    """Initial trim values (SI) of a point's trim_summary."""
    t = point["trim"]
    return {"alpha": t["alpha"], "thrust": t["thrust"], **{k: np.radians(v) for k, v in t["controls_deg"].items()}}


def run(case, name, settings, progress=QUIET):
    """Result (under the analysis name): conditions (names), and per model <model>.flight_conditions
    (list), <model>.trim / .phugoid / .short_period by condition name, <model>.modes.<condition>
    (label -> [real, imaginary] or None: phugoid, short_period and, for a full-span model, roll,
    spiral, dutch_roll), <model>.rigid_aircraft,
    <model>.unsteady_variants.<variant>.<condition>, <model>.payload_sweep."""
    conditions = selected_conditions(case, name, settings)
    variants = unsteady_variants(case, name, settings)
    result, figures, warnings = {"conditions": [c.name for c in conditions]}, [], []
    seeds = {}  # condition name -> last trim found (by any model): the next model starts from it
    for kind in settings["models"]:
        task = progress.task(f"{kind} trim and modes", len(conditions))
        points = []
        for i, c in enumerate(conditions):
            points.append(guarded_point(case, c, settings, warnings, None, kind, seeds.get(c.name), figures=figures,
                                        prefix=f"{case.name}_{kind}_{c.name}"))
            task.update(i + 1, note=f"condition {c.name}")
        for p in points:
            if p.get("trim"):
                seeds[p["name"]] = _trim_values(p)
        entry = {"flight_conditions": points}
        for key in ("trim", "phugoid", "short_period", "modes"):
            entry[key] = {p["name"]: p.get(key) for p in points}
        if settings["rigid_stiffness_factor"]:
            entry["rigid_aircraft"] = [guarded_point(case, c, settings, warnings, settings["rigid_stiffness_factor"],
                                                     kind, seeds.get(c.name)) for c in conditions]
        if kind == "strip" and variants:
            keep = ("phugoid", "short_period", "short_period_real_pair", "phugoid_real_pair", "short_period_coupled",
                    "error")
            entry["unsteady_variants"] = {
                variant: {c.name: {k: v for k, v in guarded_point(other, c, settings, warnings, None, kind,
                                                                  seeds.get(c.name)).items() if k in keep}
                          for c in conditions} for variant, other in variants.items()}
        result[kind] = entry
        good = [p for p in points if "error" not in p]
        if not good:
            continue
        figures.append(FigureData(f"{case.name}_{name}_{kind}_trim_shape.png", "time_histories", dict(
            t=np.asarray(good[0]["deformed_shape"])[:, 1],
            series={p["name"]: np.asarray(p["deformed_shape"])[:, 2] for p in good}, ylabel="z_G [m]",
            xlabel="y_G [m]", title=f"{case.name}: trimmed deformed shape ({kind})")))
        rigid = [p for p in entry.get("rigid_aircraft", []) if "error" not in p]
        figures.append(FigureData(f"{case.name}_{name}_{kind}_flight_modes.png", "flight_root_locus", dict(
            points=good, rigid=rigid, title=f"{case.name} ({kind})")))
        if settings["payload_sweep_mass"] and settings["payload_sweep_values"]:
            base = conditions[0]
            sweep, seed = [], seeds.get(base.name)
            for mass in settings["payload_sweep_values"]:
                c = replace(base, name=f"{mass:g} kg", point_masses={**base.point_masses,
                                                                    settings["payload_sweep_mass"]: mass})
                p = guarded_point(case, c, settings, warnings, None, kind, seed)
                if p.get("trim"):
                    seed = _trim_values(p)  # continuation along the payload
                p.pop("deformed_shape", None)
                sweep.append(p)
            entry["payload_sweep"] = sweep
            figures.append(FigureData(f"{case.name}_{name}_{kind}_payload_locus.png", "flight_root_locus", dict(
                points=[p for p in sweep if "error" not in p], connect=True,
                title=f"{case.name}, {settings['payload_sweep_mass']} mass ({kind})")))
    return AnalysisOutput(result, figures, failures=warnings)   # conditions that did not trim



#: the declared results (base.AnalysisType.outputs)
RESULTS = {"conditions": LIST, MODEL: {
    "flight_conditions": [OPEN], "trim": {ANY_KEY: OPEN}, "phugoid": {ANY_KEY: OPEN}, "short_period": {ANY_KEY: OPEN},
    "modes": {ANY_KEY: OPEN},
    "rigid_aircraft": [OPEN], "unsteady_variants": {ANY_KEY: {ANY_KEY: OPEN}}, "payload_sweep": [OPEN]}}

ANALYSIS = AnalysisType("flight_modes", SCHEMA, run, check=check, outputs=RESULTS)
