"""Case-file support of free flight: the [flight] table (conditions, propulsors, flap, trim) and
the analysis type 'flight_modes' (trim, linearisation about trim, phugoid and short period, for
each flight condition, optionally beside the same aircraft with a very stiff wing). Importing
this module registers them (mbs_wing.case.EXTENSIONS)."""
from dataclasses import replace
from pathlib import Path

import numpy as np

from aero.atmosphere import isa, eas_to_tas, prandtl_glauert_factor

from .case import Field, Table, REQUIRED, register_table, register_analysis, TOP_LEVEL, ANALYSIS_TYPES
from .runners import register_runner, RUNNERS
from .model import build_model
from .aero_coupling import AeroCoupling, FlowCondition
from .aero_models import make_operator, nonlinear_strip_model, nonlinear_vlm_model
from .aeroelastic_case import aero_distribution, strip_unsteady_variants, UNSTEADY_VARIANTS
from .flight import FreeFlight, Propulsor, PointDrag, TrimSettings
from .static import StaticSettings
from .errors import InputError, SolverError
from . import plots, stability_plots

PROPULSOR = Table("Propulsor: thrust (a trim variable, equal for all) following the structure.", (
    Field("member", "string", REQUIRED, description="member carrying it"),
    Field("s", "number", REQUIRED, "m", "arc length", ge=0),
    Field("direction", "vector3", [0.0, 1.0, 0.0], "-", "thrust direction in the section frame (+y_S: forward)"),
    Field("offset", "vector3", [0.0, 0.0, 0.0], "m", "application point from the reference axis, section frame"),
    Field("share", "number", 1.0, "-", "fraction of the trim thrust it carries (0.5 on the symmetry plane of a "
          "half model)", gt=0),
))

DRAG_POINT = Table("Parasite drag of a body outside the aerodynamic strips (pod, fuselage): 1/2 rho |v|^2 "
                   "area cd along the local relative air velocity.", (
    Field("member", "string", REQUIRED, description="member carrying it (the [aero] member)"),
    Field("s", "number", REQUIRED, "m", "arc length of the node carrying it", ge=0),
    Field("offset", "vector3", [0.0, 0.0, 0.0], "m", "position from the reference axis, section frame"),
    Field("area", "number", REQUIRED, "m^2", "reference area of cd", ge=0),
    Field("cd", "number", REQUIRED, "-", "drag coefficient", ge=0),
    Field("share", "number", 1.0, "-", "fraction carried by this model (0.5 on the symmetry plane of a half model)", gt=0),
))

CONDITION = Table("One flight condition.", (
    Field("name", "string", REQUIRED, description="label (results are listed in the given order)"),
    Field("speed", "number", REQUIRED, "m/s", "airspeed (`speed_kind` of [flight])", gt=0),
    Field("altitude", "number", 0.0, "m", "ISA altitude (density and, for EAS, the TAS)", ge=0, le=47000),
    Field("density", "number", None, "kg/m^3", "air density (overrides the ISA value)", gt=0),
    Field("point_masses", "number_map", None, "kg", "point-mass name = mass for this condition (payload)", gt=0),
    Field("flight_path_deg", "number", 0.0, "deg", "flight-path angle"),
    Field("mach", "number", None, "-", "Mach number for [aero.strip] compressibility (default: TAS / ISA speed "
          "of sound at `altitude`)", ge=0, lt=1),
))

TRIM = Table("Trim settings.", (
    Field("variables", "strings", ["alpha", "thrust", "flap"], description="trim unknowns",
          choices=("alpha", "thrust", "flap")),
    Field("alpha", "number", 0.05, "rad", "initial (or fixed) angle of attack"),
    Field("thrust", "number", 0.0, "N", "initial (or fixed) thrust per propulsor"),
    Field("flap", "number", 0.0, "rad", "initial (or fixed) flap deflection, trailing edge down positive"),
    Field("alpha_bounds", "numbers", [-0.3, 0.3], "rad", "[low, high]"),
    Field("thrust_bounds", "numbers", [-1.0e5, 1.0e5], "N", "[low, high]"),
    Field("flap_bounds", "numbers", [-0.5, 0.5], "rad", "[low, high]"),
    Field("tolerance", "number", 1e-6, "-", "force residual relative to the weight", gt=0),
    Field("static_steps", "integer", 2, description="load steps of each static solve", ge=1),
))

FLIGHT = Table("Free flight: gravity, conditions, propulsors, flap, trim.", (
    Field("gravity", "number", 9.81, "m/s^2", "gravitational acceleration (its direction follows the attitude)", gt=0),
    Field("speed_kind", "string", "tas", description="'tas' or 'eas'", choices=("tas", "eas")),
    Field("flap_range", "numbers", None, "m", "[s_start, s_end] arc-length range of the strips with the flap "
          "(default: the whole member)", ge=0),
    Field("flap_hinge_chord", "number", 0.75, "-", "flap hinge, chord fraction aft of the leading edge (VLM)", gt=0, lt=1),
    Field("vlm_airfoil_corrections", "bool", False, description="VLM free flight: add the [aero.strip] camber "
          "moment cm0 and the table flap derivatives (flap_effectiveness, flap_cm) as section loads, the flap "
          "then is not a lattice control surface (like with like against strip references)"),
    Field("conditions", "array", REQUIRED, description="[[flight.conditions]]", table=CONDITION),
    Field("propulsors", "array", [], description="[[flight.propulsors]]", table=PROPULSOR),
    Field("drag_points", "array", [], description="[[flight.drag_points]]", table=DRAG_POINT),
    Field("trim", "table", {}, description="[flight.trim]", table=TRIM),
))

FLIGHT_MODES = Table("Trim and flight-dynamic eigenvalues about trim for every flight condition.", (
    Field("models", "strings", ["strip", "vlm"], description="aerodynamic models", choices=("strip", "vlm")),
    Field("conditions", "strings", None, description="condition names (default: all)"),
    Field("rigid_stiffness_factor", "number", None, "-", "also the same aircraft with all section stiffness "
          "multiplied by this factor (rigid-aircraft comparison)", gt=1),
    Field("max_frequency", "number", 50.0, "rad/s", "largest |lambda| considered for flight modes", gt=0),
    Field("payload_sweep_mass", "string", None, description="point mass varied for the root locus over payload"),
    Field("payload_sweep_values", "numbers", None, "kg", "its masses (condition: the first selected)", gt=0),
    UNSTEADY_VARIANTS,
))


def _register():
    if "flight" not in TOP_LEVEL:
        register_table("flight", FLIGHT, description="free flight ([flight], [[flight.conditions]], ...)")
    if "flight_modes" not in ANALYSIS_TYPES:
        register_analysis("flight_modes", FLIGHT_MODES, result_roots=("strip", "vlm"))
    if "flight_modes" not in RUNNERS:
        register_runner("flight_modes", run_flight_modes)


def condition_flow(flight, condition):
    """(TAS m/s, density kg/m^3) of a flight condition."""
    _, _, rho, _ = isa(condition["altitude"])
    rho = condition["density"] or rho
    V = condition["speed"]
    if flight["speed_kind"] == "eas":
        V = eas_to_tas(V, condition["altitude"])
    return float(V), float(rho)


def condition_mach(flight, condition):
    """Mach number of a flight condition: its `mach`, else TAS / ISA speed of sound at its altitude."""
    if condition.get("mach") is not None:
        return float(condition["mach"])
    V, _ = condition_flow(flight, condition)
    return V / isa(condition["altitude"])[3]


def strip_options(aero, flight, condition, compressible=True):
    """[aero.strip] options for make_operator at a flight condition: with compressibility
    'prandtl_glauert' the circulatory lift slope, cm0 and flap cm are scaled by 1/sqrt(1 - M^2)
    (the flap lift follows the lift slope: flap_effectiveness is relative to it). compressible=False:
    the incompressible data (the VLM's section corrections: the lattice is incompressible)."""
    options = dict(aero["strip"])
    if options.pop("compressibility") == "prandtl_glauert" and compressible:
        M = condition_mach(flight, condition)
        if M >= 1.0:
            raise InputError(f"flight.conditions.{condition['name']}.mach",
                             f"Prandtl-Glauert needs a subsonic Mach number, got {M:.3f}")
        f = prandtl_glauert_factor(M)
        for key in ("lift_slope", "cm0", "flap_cm"):
            options[key] = options[key] * f
    return options


def build_free_flight(case, condition, stiffness_factor=None, kind="strip"):
    """FreeFlight of the case's aircraft at a flight condition (payload overrides applied)."""
    flight = case.data.get("flight")
    aero = case.data.get("aero")
    if not flight or not aero:
        raise InputError("flight", "free-flight analyses need [flight] and [aero] tables")
    spec = case.model_spec()
    overrides = condition["point_masses"] or {}
    names = {pm.name for pm in spec.point_masses}
    for name in overrides:
        if name not in names:
            raise InputError(f"flight.conditions.{condition['name']}.point_masses.{name}",
                             f"unknown point mass; point masses: {', '.join(sorted(names)) or 'none'}")
    spec.point_masses = [replace(pm, mass=overrides.get(pm.name, pm.mass)) for pm in spec.point_masses]
    if stiffness_factor:
        spec.sections = {k: _stiffened(sec, stiffness_factor) for k, sec in spec.sections.items()}
    spec.gravity_G = None
    model = build_model(spec)
    member = aero["member"]
    chord, ref = aero_distribution(model, aero)
    h = model.members[member]
    s_mid = 0.5 * (h.axis.s[:-1] + h.axis.s[1:])
    mask = np.ones(s_mid.size, bool)
    if flight["flap_range"] is not None:
        lo, hi = flight["flap_range"]
        mask = (s_mid >= lo) & (s_mid <= hi)
    mirror = aero["mirror_plane"] if aero["mirror_plane"] != "none" else None
    if kind == "strip":
        provider = make_operator(model, member, "strip", chord, ref, **strip_options(aero, flight, condition))
        steady = nonlinear_strip_model(provider)
    else:
        vlm = dict(aero["vlm"])
        induced_drag = vlm.pop("induced_drag")
        provider = make_operator(model, member, "vlm", chord, ref, mirror_plane=mirror, **vlm)
        airfoil = None
        if flight["vlm_airfoil_corrections"]:
            airfoil = make_operator(model, member, "strip", chord, ref,
                                    **strip_options(aero, flight, condition, compressible=False))
        steady = nonlinear_vlm_model(model, member, chord, ref, n_chordwise=vlm["n_chordwise"], mirror_plane=mirror,
                                     cd0=aero["strip"]["cd0"], flap_hinge_chord=flight["flap_hinge_chord"],
                                     flap_strips=mask, chord_spacing=vlm["chord_spacing"], airfoil=airfoil,
                                     induced_drag=induced_drag)
    V, rho = condition_flow(flight, condition)
    cp = AeroCoupling(model, member, FlowCondition(V, rho), provider, steady_model=steady)
    cp.chord = float(np.mean(chord))
    props = [Propulsor(p["member"], p["s"], tuple(p["direction"]), tuple(p["offset"]), p["share"])
             for p in flight["propulsors"]]
    drags = [PointDrag(d["member"], d["s"], d["area"], d["cd"], tuple(d["offset"]), d["share"])
             for d in flight["drag_points"]]
    return FreeFlight(cp, props, flap_strips=mask, flight_path_deg=condition["flight_path_deg"],
                      gravity=flight["gravity"], drags=drags)


def _stiffened(section, factor):
    """Section with torsion and bending stiffness (and their couplings) multiplied by factor, capped
    at the axial/shear stiffness so the beam stays well conditioned (rigid-aircraft comparison)."""
    K = section.stiffness.copy()
    cap = np.min(np.diag(K)[:3])
    f = min(factor, cap / np.max(np.diag(K)[3:]))
    K[3:, 3:] *= f
    K[:3, 3:] *= np.sqrt(f)
    K[3:, :3] *= np.sqrt(f)
    return replace(section, stiffness=K)


def trim_settings(flight):
    t = flight["trim"]
    return TrimSettings(variables=tuple(t["variables"]), initial={"alpha": t["alpha"], "thrust": t["thrust"], "flap": t["flap"]},
                        bounds={"alpha": tuple(t["alpha_bounds"]), "thrust": tuple(t["thrust_bounds"]),
                                "flap": tuple(t["flap_bounds"])},
                        tolerance=t["tolerance"], static=StaticSettings(n_steps=t["static_steps"], relative_tolerance=1e-8))


def _pair(mode):
    return None if mode is None else [mode.eigenvalue.real, mode.eigenvalue.imag]


def flight_point(case, condition, analysis, stiffness_factor=None, kind="strip", initial=None, figure_dir=None):
    """Trim + linearisation + identified modes at one condition (dict for the JSON). initial:
    optional trim-variable values to start from (a nearby trim, e.g. of another aero model).
    figure_dir: also save the phugoid and short-period mode shapes there (paths in 'figures')."""
    flight = case.data["flight"]
    ff = build_free_flight(case, condition, stiffness_factor, kind)
    settings = trim_settings(flight)
    if initial:
        settings.initial.update({k: float(v) for k, v in initial.items() if k in settings.variables})
    trim = ff.trim(settings)
    system = ff.linearise()
    modes, phugoid, short = ff.flight_modes(system, reference_length=ff.coupling.chord,
                                            max_frequency=analysis["max_frequency"])
    member = ff.coupling.member
    span = ff.model.members[member].axis.s[-1] * (2.0 if ff.symmetric else 1.0)
    V, rho = condition_flow(flight, condition)
    mach = condition_mach(flight, condition)
    figures = []
    if figure_dir is not None:
        for mode in (phugoid, short):
            if mode is not None:
                path = Path(figure_dir) / f"{case.name}_{kind}_{condition['name']}_{mode.name}.png"
                figures.append(str(stability_plots.plot_flight_mode(
                    ff.model, member, system, mode.eigenvalue, path, reference_length=ff.coupling.chord,
                    title=f"{case.name} ({kind}, {condition['name']}): {mode.name} "
                          f"{mode.eigenvalue.real:.4f} {mode.eigenvalue.imag:+.4f}i")))
    return {"name": condition["name"], "figures": figures, "speed_tas": V, "density": rho, "mach": mach,
            "compressibility": case.data["aero"]["strip"]["compressibility"] if kind == "strip" else "none",
            "trim": {"alpha": trim.alpha, "thrust": trim.thrust, "flap": trim.flap,
                     "residual": trim.residual.tolist(), "iterations": trim.iterations, "weight": trim.weight,
                     "tip_deflection": trim.tip_deflection[member],
                     "tip_deflection_fraction": trim.tip_deflection[member] / span},
            "phugoid": _pair(phugoid), "short_period": _pair(short),
            "short_period_real_pair": ff.short_period_real_pair,
            "phugoid_real_pair": ff.phugoid_real_pair,
            "short_period_coupled": ff.short_period_coupled,
            "eigenvalues": [[l.real, l.imag, *c.tolist()] for l, c in sorted(modes, key=lambda m: abs(m[0]))[:20]],
            "deformed_shape": ff.model.node_positions(member).tolist()}


def _guarded(case, condition, analysis, stiffness_factor=None, kind="strip", initial=None, figure_dir=None):
    """flight_point, or {'name', 'error'} when trim or the static solution fails there (the other
    conditions are still computed; the message is printed and kept in the JSON). A trim that
    fails from `initial` (a neighbouring solution) is retried from the case's initial values."""
    import sys
    try:
        try:
            return flight_point(case, condition, analysis, stiffness_factor, kind, initial, figure_dir)
        except SolverError:
            if not initial:
                raise
            return flight_point(case, condition, analysis, stiffness_factor, kind, None, figure_dir)
    except SolverError as error:
        what = f"{kind}, condition {condition['name']!r}" + (" (rigid aircraft)" if stiffness_factor else "")
        print(f"mbs-wing: {what}: {error}", file=sys.stderr)
        return {"name": condition["name"], "error": str(error), "phugoid": None, "short_period": None, "trim": None}


def run_flight_modes(case, name, analysis, out_dir):
    """Trim and flight modes at every selected condition; JSON <model>.flight_conditions (list)
    published at the top level, plus the rigid-aircraft comparison."""
    flight = case.data.get("flight")
    if not flight:
        raise InputError("flight", f"analysis {name!r} needs a [flight] table")
    conditions = flight["conditions"]
    if analysis["conditions"]:
        known = {c["name"]: c for c in conditions}
        for c in analysis["conditions"]:
            if c not in known:
                raise InputError(f"analyses.{name}.conditions", f"unknown condition {c!r}; conditions: {', '.join(known)}")
        conditions = [known[c] for c in analysis["conditions"]]
    variants = strip_unsteady_variants(case, name, analysis)
    result, top, figures = {}, {}, []
    seeds = {}  # condition name -> last trim found (by any model): the next model starts from it
    for kind in analysis["models"]:
        points = [_guarded(case, c, analysis, None, kind, seeds.get(c["name"]), out_dir) for c in conditions]
        for p in points:
            if p.get("trim"):
                seeds[p["name"]] = _trim_values(p)
        entry = {"flight_conditions": points}
        # the same results by condition name: <model>.trim.<name>, .phugoid.<name>, .short_period.<name>
        for key in ("trim", "phugoid", "short_period"):
            entry[key] = {p["name"]: p.get(key) for p in points}
        if analysis["rigid_stiffness_factor"]:
            entry["rigid_aircraft"] = [_guarded(case, c, analysis, analysis["rigid_stiffness_factor"], kind,
                                                seeds.get(c["name"])) for c in conditions]
        if kind == "strip" and variants:
            entry["unsteady_variants"] = {}
            for variant, other in variants.items():
                entry["unsteady_variants"][variant] = {
                    c["name"]: {k: v for k, v in _guarded(other, c, analysis, None, kind, seeds.get(c["name"])).items()
                                if k in ("phugoid", "short_period", "short_period_real_pair", "phugoid_real_pair",
                                         "short_period_coupled", "error")} for c in conditions}
        top[kind] = entry
        points = [p for p in points if "error" not in p]
        figures += [Path(f) for p in points for f in p.get("figures", [])]
        if not points:
            continue
        shapes = {p["name"]: np.asarray(p["deformed_shape"]) for p in points}
        figures.append(plots.plot_time_histories(
            np.asarray(points[0]["deformed_shape"])[:, 1], {k: v[:, 2] for k, v in shapes.items()},
            Path(out_dir) / f"{case.name}_{name}_{kind}_trim_shape.png", "z_G [m]",
            f"{case.name}: trimmed deformed shape ({kind})", xlabel="y_G [m]"))
        figures.append(_root_locus(points, Path(out_dir) / f"{case.name}_{name}_{kind}_flight_modes.png",
                                   f"{case.name} ({kind})",
                                   rigid=[p for p in entry.get("rigid_aircraft", []) if "error" not in p]))
        if analysis["payload_sweep_mass"] and analysis["payload_sweep_values"]:
            base = conditions[0]
            sweep, seed = [], seeds.get(base["name"])
            for mass in analysis["payload_sweep_values"]:
                masses = {**(base["point_masses"] or {}), analysis["payload_sweep_mass"]: mass}
                c = dict(base, name=f"{mass:g} kg", point_masses=masses)
                p = _guarded(case, c, analysis, None, kind, seed)
                if p.get("trim"):
                    seed = _trim_values(p)  # continuation along the payload
                p.pop("deformed_shape", None)
                sweep.append(p)
            entry["payload_sweep"] = sweep
            figures.append(_root_locus([p for p in sweep if "error" not in p],
                                       Path(out_dir) / f"{case.name}_{name}_{kind}_payload_locus.png",
                                       f"{case.name}, {analysis['payload_sweep_mass']} mass ({kind})", connect=True))
    result["_top_level"] = top
    result["conditions"] = [c["name"] for c in conditions]
    return result, figures


def _trim_values(point):
    return {k: point["trim"][k] for k in ("alpha", "thrust", "flap")}


def _root_locus(points, path, title, rigid=None, connect=False):
    """Phugoid (left) and short period (right) in the complex plane for each point (condition or
    payload); connect: join them in order (a sweep); rigid: the same conditions with the stiffened
    wing (hollow markers); coupled (non-classical) short periods as crosses."""
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(12, 5))
    series = (("phugoid", "o", axes[0]), ("short_period", "s", axes[1]), ("short_period_coupled", "x", axes[1]))
    for group, filled in ((points, True), (rigid or [], False)):
        for key, marker, ax in series:
            xy = [(p[key][0], p[key][1], p["name"]) for p in group if p.get(key) is not None]
            if not xy:
                continue
            label = key.replace("_", " ") + ("" if filled else " (stiffened wing)")
            style = dict(marker=marker, linestyle="-" if connect else "none", label=label)
            if not filled:
                style.update(markerfacecolor="none")
            ax.plot([x for x, _, _ in xy], [y for _, y, _ in xy], **style)
            for x, y, name in xy:
                ax.annotate(name, (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points",
                            color="k" if filled else "0.5")
    for ax, what in zip(axes, ("phugoid", "short period")):
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("Re(lambda), 1/s")
        ax.set_ylabel("Im(lambda), rad/s")
        ax.set_title(f"{title}: {what}")
        if ax.lines:
            ax.legend(fontsize=8)
    return plots._save(fig, path)


_register()
