"""Analysis 'static_polar': nonlinear static aeroelastic tip deflection against airspeed at several
root angles of attack, strip theory and/or the VLM, each speed continued from the static state of
the previous one; compared with measured points given in the case file."""
from dataclasses import replace

import numpy as np

from ..errors import InputError, SolverError
from ..physics.aeroelastic import static_aeroelastic
from ..physics.static import StaticSettings
from ..progress import QUIET
from ..schema import REQUIRED, Field, Table
from .aero_fields import ROOT_ANGLE_FORMER, root_angle_field
from .base import AnalysisOutput, AnalysisType, FigureData, check_speed_range, speed_range
from .base import LIST, MODEL, OPEN, VALUE

MEASURED = Table("A measured (or published) tip deflection: the prediction is interpolated (linearly in speed) "
                 "at this point and the residual reported.", (
    Field("root_angle_deg", "number", REQUIRED, "deg", "root angle (one of the analysis' root_angle_deg)"),
    Field("speed", "number", REQUIRED, "m/s", "airspeed (inside speed_range)", gt=0),
    Field("tip_deflection_percent", "number", REQUIRED, "%", "tip deflection along z_G in % of the span"),
    Field("label", "string", "measured", description="series label (figure, JSON)"),
    Field("source", "string", "", description="where the number comes from"),
), renamed=ROOT_ANGLE_FORMER)

SCHEMA = Table("Nonlinear static aeroelastic tip deflection against airspeed at each root angle of attack (root "
               "pitched, with the case's gravity), each speed continued from the previous one.", (
    Field("models", "strings", ["strip", "vlm"], description="aerodynamic models; 'strip_polar' / 'vlm_polar': "
          "the same with the viscous section lift of [aero.section_polar]",
          choices=("strip", "vlm", "strip_polar", "vlm_polar"), unique=True),
    Field("speed_range", "numbers", REQUIRED, "m/s", "[first, last, step] airspeeds", gt=0),
    root_angle_field(many=True),
    Field("static_steps", "integer", 4, description="load steps of each static aeroelastic solve", ge=1),
    Field("span", "number", None, "m", "length the tip deflection is divided by (default: the aero member's "
          "length)", gt=0),
    Field("measured", "array", [], description="[[analyses.<name>.measured]] points to compare with",
          table=MEASURED),
), renamed=ROOT_ANGLE_FORMER)


def run(case, name, settings, progress=QUIET):
    """Result per model: points (list of {root_angle_deg, speed, tip_deflection_percent,
    tip_twist_deg, aero_geometry (the operator's geometry and the outer geometry iterations,
    AeroCoupling.aero_geometry)}, with a section polar also section_lift_factor, effective_angle_deg and
    reynolds per strip and polar_clamped_strips; None where no equilibrium was found), stopped (root angle -> message where
    the continuation lost the equilibrium), at_measured (list of {root_angle_deg, speed, label,
    measured, predicted, residual} in % of the span), predicted_at_measured (the predictions
    alone, in the order of `measured`), wall_time_s."""
    import time
    speeds = speed_range(settings, f"analyses.{name}")
    angles = settings["root_angle_deg"]
    span = settings["span"] or case.member_length(case.aero_spec().member)
    result, figures, warnings = {}, [], []
    for kind in settings["models"]:
        t0 = time.perf_counter()
        task = progress.task(f"{kind} static polar", len(angles) * len(speeds))
        done = 0
        points, stopped, curves = [], {}, []
        clamped_any = False
        for angle in angles:
            cp = case.coupling(kind, root_angle_deg=angle)
            member = cp.member
            values = []
            for k, V in enumerate(speeds):
                try:
                    static = static_aeroelastic(cp, StaticSettings(n_steps=settings["static_steps"]),
                                                flow=replace(cp.flow, speed=float(V)))
                except SolverError as error:
                    stopped[f"{angle:g}"] = str(error)
                    warnings.append(f"{kind}, root {angle:g} deg: no static equilibrium from {V:g} m/s on ({error})")
                    values += [None] * (len(speeds) - k)
                    points += [dict(root_angle_deg=float(angle), speed=float(v), tip_deflection_percent=None,
                                    tip_twist_deg=None) for v in speeds[k:]]
                    break
                d = np.asarray(cp.model.tip_displacement(member), dtype=float)
                percent = 100.0 * float(d[2]) / span
                values.append(percent)
                point = dict(root_angle_deg=float(angle), speed=float(V), tip_deflection_percent=percent,
                             tip_twist_deg=_tip_twist_deg(cp.model, member) - float(angle),
                             aero_geometry=static.aero_geometry)
                if cp.section_polar is not None:
                    point.update(_polar_summary(cp))
                    clamped_any |= bool(np.any(cp.section_polar_state["clamped"]))
                points.append(point)
                done += 1
                task.update(done, note=f"root {angle:g} deg, V = {V:g} m/s: tip {percent:.2f} %")
            curves.append((f"{kind}, {angle:g} deg", speeds.tolist(), values))
        if clamped_any:
            warnings.append(f"{kind}: some strips' Reynolds number or effective angle lies outside the "
                            "[aero.section_polar] table (held at its edge): see points[].polar_clamped_strips")
        at = []
        for m in settings["measured"]:
            series = [p for p in points if p["root_angle_deg"] == m["root_angle_deg"]]
            v = np.array([p["speed"] for p in series])
            y = np.array([np.nan if p["tip_deflection_percent"] is None else p["tip_deflection_percent"]
                          for p in series])
            pred = float(np.interp(m["speed"], v, y))
            pred = None if not np.isfinite(pred) else pred
            at.append(dict(root_angle_deg=m["root_angle_deg"], speed=m["speed"], label=m["label"],
                           measured=m["tip_deflection_percent"], predicted=pred,
                           residual=None if pred is None else pred - m["tip_deflection_percent"]))
        result[kind] = dict(points=points, stopped=stopped, at_measured=at,
                            predicted_at_measured=[a["predicted"] for a in at], span=span,
                            wall_time_s=time.perf_counter() - t0)
        figures.append(FigureData(f"{case.name}_{name}_{kind}.png", "curves_and_points", dict(
            curves=curves, points=_measured_series(settings["measured"]), xlabel="airspeed, m/s",
            ylabel="tip deflection, % of span", title=f"{case.name}: static aeroelastic tip deflection ({kind})")))
    return AnalysisOutput(result, figures, warnings)


def _polar_summary(cp):
    """Section-polar state of the static solution: per strip the load factor, the effective angle
    (deg) and the Reynolds number, and how many strips lay outside the table."""
    cp.strip_outputs()   # at the converged state (the solver's last evaluation may be a Jacobian probe)
    state = cp.section_polar_state
    return dict(section_lift_factor=[float(v) for v in state["factor"]],
                effective_angle_deg=[float(v) for v in state["alpha_eff_deg"]],
                reynolds=[float(v) for v in state["reynolds"]],
                polar_clamped_strips=int(np.count_nonzero(state["clamped"])))


def _tip_twist_deg(model, member):
    """Nose-up rotation (deg) of the tip section about the undeformed tip axis (from the tip
    section's chordwise axis y_S: its z_G component over its x_G-z_G length, nose up positive
    for a wing along +y_G with the flow along +x_G)."""
    y_S = np.asarray(model.node_rotations(member)[-1])[:, 1]
    return float(np.degrees(np.arctan2(y_S[2], -y_S[0])))


def _measured_series(measured):
    """(label, speeds, values) per label of the measured points."""
    out = {}
    for m in measured:
        out.setdefault(f"{m['label']}, {m['root_angle_deg']:g} deg", ([], []))
        x, y = out[f"{m['label']}, {m['root_angle_deg']:g} deg"]
        x.append(m["speed"])
        y.append(m["tip_deflection_percent"])
    return [(label, x, y) for label, (x, y) in out.items()]


def check(case, name, settings):
    """[aero] present, a valid speed range, measured points at a computed root angle and inside
    the speed range."""
    where = f"analyses.{name}"
    aero = case.aero_spec(where)
    check_speed_range(case, settings, where)
    polar_models = [m for m in settings["models"] if m.endswith("_polar")]
    if polar_models and aero.section_polar is None:
        raise InputError(f"{where}.models", f"{', '.join(polar_models)} need an [aero.section_polar] table "
                                            "(the viscous section lift)")
    first, last, _ = settings["speed_range"]
    for i, m in enumerate(settings["measured"]):
        if m["root_angle_deg"] not in settings["root_angle_deg"]:
            raise InputError(f"{where}.measured[{i}].root_angle_deg", f"{m['root_angle_deg']:g} deg is not one of "
                             f"root_angle_deg {settings['root_angle_deg']}")
        if not first <= m["speed"] <= last:
            raise InputError(f"{where}.measured[{i}].speed", f"{m['speed']:g} m/s lies outside the speed_range "
                             f"{first:g} to {last:g} m/s")



#: the declared results (base.AnalysisType.outputs)
RESULTS = {MODEL: {"points": [OPEN], "stopped": OPEN, "at_measured": [OPEN], "predicted_at_measured": LIST,
                   "span": VALUE, "wall_time_s": VALUE}}

ANALYSIS = AnalysisType("static_polar", SCHEMA, run, check=check, outputs=RESULTS)
