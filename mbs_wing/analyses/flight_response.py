"""Analysis 'flight_response': nonlinear time response of the free-flying aircraft from trim to a
gust (1-cos, tuned family or continuous turbulence), a control-surface deflection history and /
or a thrust history, beside the free-free system linearised about the same trimmed, deformed
state driven by the same inputs."""
from dataclasses import replace

import numpy as np
import exudyn as exu

from ..errors import InputError
from ..physics.inputs import SHAPES, InputSchedule
from ..physics.response import ResponseInputs, flight_response
from ..progress import QUIET
from ..schema import REQUIRED, Field, Table
from ..schema.fields import renamed
from .base import AnalysisOutput, AnalysisType, FigureData, check_time_steps
from .base import ANY_KEY, LIST, MODEL, OPEN, VALUE
from .gust_response import (GUST, TURBULENCE_TYPES, check_gust, gust_field, peaks, rms, snapshot_figure,
                            tuned_family, turbulence_field)

WING_OUTPUTS = ("tip_deflection", "tip_twist", "root_bending_moment", "root_torque", "root_shear")
BODY_OUTPUTS = ("body_velocity_x", "body_velocity_z", "body_plunge", "body_pitch", "body_pitch_rate")
OUTPUTS = WING_OUTPUTS + BODY_OUTPUTS
#: a full-span model's lateral-directional body outputs besides (physics.response.aircraft_outputs)
LATERAL_OUTPUTS = ("body_velocity_y", "body_roll_rate", "body_yaw_rate")
ALL_OUTPUTS = OUTPUTS + LATERAL_OUTPUTS
UNITS = {"body_velocity_y": "m/s", "body_roll_rate": "rad/s", "body_yaw_rate": "rad/s", "tip_deflection": "m", "tip_twist": "rad", "root_bending_moment": "N m", "root_torque": "N m",
         "root_shear": "N", "body_velocity_x": "m/s", "body_velocity_z": "m/s", "body_plunge": "m",
         "body_pitch": "rad", "body_pitch_rate": "rad/s"}


def _schedule_table(what, amplitude, unit, former=None):
    return Table(f"{what} history, added to its trim value: shape 'step' (amplitude from `start` on), 'doublet' "
                 f"(+amplitude for duration/2, then -amplitude for duration/2) or 'one_minus_cosine' (amplitude/2 "
                 f"(1 - cos(2 pi (t - start) / duration)) over the duration).", (
        Field("shape", "string", REQUIRED, description="input shape", choices=SHAPES),
        Field(amplitude, "number", REQUIRED, unit, f"amplitude ({what.lower()})"),
        Field("start", "number", 0.0, "s", "time at which the input starts", ge=0),
        Field("duration", "number", None, "s", "doublet and 1-cos (required): duration of the input", gt=0),
    ), renamed=former or {})


CONTROL = _schedule_table("Control-surface deflection (sign convention of [controls.<name>], trailing edge "
                          "down positive)", "amplitude_deg", "deg",
                          {"amplitude": renamed("amplitude_deg", "degrees, as before")})
THRUST = _schedule_table("Thrust per propulsor (scaled by each propulsor's share, as the trim thrust)", "amplitude", "N")

SCHEMA = Table("Nonlinear time response of the free-flying aircraft from trim (rigid-body, flexible and aerodynamic "
               "states integrated by Exudyn) to a gust, a control-surface and / or a thrust history, and the response "
               "of the free-free system linearised about the same trim state (trapezoidal rule). A vertical gust acts "
               "along the earth vertical at the trim attitude, a lateral gust along +y_G (full-span models only); "
               "both are convected with the flow.", (
    Field("models", "strings", ["strip"], description="aerodynamic models: 'strip' and / or 'vlm' (the VLM trim "
          "starts from the strip trim of the condition)", choices=("strip", "vlm"), unique=True),
    Field("condition", "string", REQUIRED, description="name of the [[flight.conditions]] entry flown"),
    Field("gust", "table", None, description="a gust ([analyses.<name>.gust], as for gust_response)", table=GUST),
    Field("control", "table", None, description="a deflection history of the control named 'flap' "
          "([analyses.<name>.control]; the flap of a case without [controls])", table=CONTROL),
    Field("controls", "tables", {}, description="deflection histories by control name "
          "([analyses.<name>.controls.<control>])", table=CONTROL),
    Field("thrust", "table", None, description="a thrust history ([analyses.<name>.thrust])", table=THRUST),
    Field("t_end", "number", 10.0, "s", "simulated time", gt=0),
    Field("step_size", "number", 0.02, "s", "time step (nonlinear and linear)", gt=0),
    Field("n_chord", "integer", 4, description="chordwise gust points per strip (strip theory)", ge=1, le=16),
    Field("relative_tolerance", "number", 1e-7, "-", "Newton relative tolerance of the nonlinear run (1e-6 "
          "accumulated a 23 % error in a small phugoid's decay rate of the flying wing)", gt=0, lt=1),
))


def _schedule(table, amplitude="amplitude", scale=1.0):
    if table is None:
        return None
    return InputSchedule(table["shape"], table[amplitude] * scale, table["start"],
                         table["duration"] if table["duration"] is not None else 1.0)


def _earth_vertical(ff):
    theta = ff.alpha + ff.flight_path
    return np.array([-np.sin(theta), 0.0, np.cos(theta)])


def _inputs(ff, settings, amplitude=None, H=None):
    """ResponseInputs of the analysis for a trimmed FreeFlight (the gust along the earth vertical
    at the trim attitude, or lateral); returns (inputs, gust description)."""
    gust = settings["gust"]
    field, described = None, None
    if gust is not None:
        direction = _earth_vertical(ff) if gust["direction"] == "vertical" else np.array([0.0, 1.0, 0.0])
        if gust["type"] in TURBULENCE_TYPES:
            field = turbulence_field(gust, direction=direction)
            described = {k: gust[k] for k in ("type", "direction", "intensity", "scale_length", "n_modes")}
            described["seed"] = int(gust["seed"])
        else:
            amplitude = gust["amplitude"] if amplitude is None else amplitude
            H = gust["gradient_length"] if H is None else H
            field, x_start = gust_field(ff.coupling, gust, amplitude, H, direction=direction)
            described = {"type": gust["type"], "direction": gust["direction"], "amplitude": amplitude,
                         "gradient_length": H, "x_start": x_start}
    return ResponseInputs(gust=field, n_chord=settings["n_chord"], controls={
        name: _schedule(table, "amplitude_deg", np.pi / 180) for name, table in _control_tables(settings).items()},
                          thrust=_schedule(settings["thrust"])), described


def _control_tables(settings):
    """control name -> schedule table of the analysis' control inputs (`control`: the 'flap')."""
    tables = dict(settings["controls"])
    if settings["control"] is not None:
        tables["flap"] = settings["control"]
    return tables


def _one_run(case, kind, settings, task, initial=None, amplitude=None, H=None, record=False):
    flight = case.flight_spec()
    condition = flight.condition(settings["condition"], "analysis.condition")
    ff = case.free_flight(condition, kind=kind)
    trim_settings = replace(flight.trim, initial=dict(flight.trim.initial))
    if initial:
        trim_settings.initial.update({k: float(v) for k, v in initial.items() if k in trim_settings.variables})
    trim = ff.trim(trim_settings)
    # the trim attitude fixes the gust direction; flight_response re-trims from the solution (one residual)
    trim_settings.initial.update(trim.values())
    inputs, described = _inputs(ff, settings, amplitude, H)
    r = flight_response(ff, trim_settings, inputs, settings["t_end"], settings["step_size"],
                        relative_tolerance=settings["relative_tolerance"], progress=task.update,
                        record_coordinates=record)
    if record:
        # every member's nodes (wing, tail, fin, fuselage ...), in the case's member order
        nodes = [n for h in ff.model.members.values() for n in h.nodes]
        r.node_indices = np.array([ff.model.node_coordinate_indices(n) for n in nodes])
        r.node_reference = np.vstack([ff.model.node_positions(m, exu.ConfigurationType.Reference)
                                      for m in ff.model.members])
        r.node_member = np.array([m for m, h in ff.model.members.items() for _ in h.nodes])
        r.main_member = ff.coupling.member
    return r, described


def run(case, name, settings, progress=QUIET):
    """Result: <model> -> {trim: {alpha_deg, thrust_N, controls_deg: {<control>: deg}, flap_deg
    (with a control 'flap')}, nonlinear: {t, <output>...},
    linear: {the same}, static: {the outputs at trim}, peaks: {nonlinear, linear: {<output>:
    {max_abs_change, change_at_peak, time}}, relative_difference}, rms (turbulence),
    wall_time_per_simulated_second: {nonlinear, linear}, aero_states: {count, reduction, geometry (the
    time run's operators, lattice_tracking.time_domain_geometry: rebuilds, their times, load jumps)},
    inputs: {gust, controls (by name), thrust},
    tuned (1-cos with tuned_gradient_lengths)}. Outputs: the wing's tip deflection (m, relative
    to the body) and twist (rad), root bending moment and torque (N m), root shear (N), and the
    body node's velocity x / z (m/s, G: x aft, z up), plunge (m), pitch (rad, nose up) and pitch
    rate (rad/s); a full-span model adds the body's side velocity (m/s, along y_G), roll rate and
    yaw rate (rad/s, about x_G and z_G)."""
    result, figures, arrays = {}, [], {}
    n_steps = int(round(settings["t_end"] / settings["step_size"]))
    gust = settings["gust"]
    trims = {}
    for kind in settings["models"]:
        task = progress.task(f"{kind} flight response ({settings['condition']})", n_steps)
        initial = trims.get("strip") if kind == "vlm" else None
        r, described = _one_run(case, kind, settings, task, initial=initial, record=True)
        trims[kind] = r.trim.values()
        outputs = [k for k in ALL_OUTPUTS if k in r.linear]     # the lateral ones of a full-span model
        q = r.coordinates[:, r.node_indices]
        arrays[f"{kind}_t"] = r.t_nonlinear
        arrays[f"{kind}_node_displacement_G"] = q[:, :, :3]
        arrays[f"{kind}_node_angle_change"] = q[:, :, 3:]
        arrays[f"{kind}_node_member"] = r.node_member       # the member of each node
        pk = {"nonlinear": peaks(r.nonlinear, r.static, r.t_nonlinear, outputs),
              "linear": peaks(r.linear, r.static, r.t_linear, outputs)}
        pk["relative_difference"] = {k: pk["nonlinear"][k]["max_abs_change"] / pk["linear"][k]["max_abs_change"] - 1.0
                                     if pk["linear"][k]["max_abs_change"] > 0 else None for k in outputs}
        trim = {"alpha_deg": float(np.rad2deg(r.trim.alpha)), "thrust_N": float(r.trim.thrust),
                "controls_deg": {k: float(np.rad2deg(v)) for k, v in r.trim.controls.items()}}
        if "flap" in r.trim.controls:
            trim["flap_deg"] = trim["controls_deg"]["flap"]
        entry = {"trim": trim,
                 "nonlinear": {"t": r.t_nonlinear.tolist(), **{k: r.nonlinear[k].tolist() for k in outputs}},
                 "linear": {"t": r.t_linear.tolist(), **{k: r.linear[k].tolist() for k in outputs}},
                 "static": r.static, "peaks": pk,
                 "wall_time_per_simulated_second": {"nonlinear": r.wall_time_nonlinear / settings["t_end"],
                                                    "linear": r.wall_time_linear / settings["t_end"]},
                 "aero_states": r.aero_states,
                 "inputs": {"gust": described, "controls": _control_tables(settings), "thrust": settings["thrust"]}}
        if gust is not None and gust["type"] in TURBULENCE_TYPES:
            entry["rms"] = {"nonlinear": rms(r.nonlinear, r.static, outputs), "linear": rms(r.linear, r.static, outputs)}
        title = f"{case.name}: {settings['condition']}, {_describe_inputs(settings)} ({kind})"
        for k in outputs:
            figures.append(FigureData(f"{case.name}_{name}_{kind}_{k}.png", "time_histories", dict(
                t=r.t_nonlinear, series={"nonlinear": r.nonlinear[k],
                                         "linear": np.interp(r.t_nonlinear, r.t_linear, r.linear[k])},
                ylabel=f"{k.replace('_', ' ')} [{UNITS[k]}]", title=title)))
        wing = r.node_member == r.main_member      # the snapshots of the [aero] member
        figures.append(snapshot_figure(f"{case.name}_{name}_{kind}_snapshots.png", r.node_reference[wing],
                                       q[:, wing, :3], r.t_nonlinear, r.nonlinear["tip_deflection"], title))
        if gust is not None and gust["type"] not in TURBULENCE_TYPES and gust["tuned_gradient_lengths"]:
            entry["tuned"], figure = tuned_family(
                case, name, kind, gust, progress, n_steps,
                lambda task, U, H: _one_run(case, kind, settings, task, initial=trims[kind], amplitude=U, H=H)[0],
                outputs)
            figures.append(figure)
        result[kind] = entry
    return AnalysisOutput(result, figures, arrays=arrays)


def _describe_inputs(settings):
    parts = []
    g = settings["gust"]
    if g is not None:
        if g["type"] in TURBULENCE_TYPES:
            parts.append(f"{g['type'].replace('_', ' ')} sigma {g['intensity']:g} m/s")
        else:
            parts.append(f"1-cos gust H {g['gradient_length']:g} m, U {g['amplitude']:g} m/s")
    inputs = [(c, "amplitude_deg", f"deg {name}") for name, c in _control_tables(settings).items()]
    if settings["thrust"] is not None:
        inputs.append((settings["thrust"], "amplitude", "N thrust"))
    for c, amplitude, unit in inputs:
        parts.append(f"{c['shape'].replace('_', '-')} {c[amplitude]:g} {unit}")
    return ", ".join(parts)


def check(case, name, settings):
    """A free-body root with [flight] and [aero], the condition known, at least one input, the
    gust's fields those of its type, control / thrust durations for doublet and 1-cos, control
    inputs naming control surfaces of the case, the time steps within
    case.limits.max_time_steps."""
    where = f"analyses.{name}"
    if case.root_type != "free_body":
        raise InputError("root.type", f"{where} (flight_response) needs a free-floating aircraft: root type "
                         f"'free_body', got {case.root_type!r}")
    flight = case.flight_spec(where)
    flight.condition(settings["condition"], f"{where}.condition")
    case.aero_spec(where)
    check_time_steps(case, settings, where)
    if settings["t_end"] / settings["step_size"] < 2:
        raise InputError(f"{where}.step_size", "needs at least two time steps")
    if all(settings[k] is None for k in ("gust", "control", "thrust")) and not settings["controls"]:
        raise InputError(where, "needs an input: a [gust], [control], [controls.<name>] or [thrust] table")
    if settings["gust"] is not None:
        check_gust(settings["gust"], f"{where}.gust")
        half = case.half_model_field()
        if settings["gust"]["direction"] == "lateral" and half:
            raise InputError(f"{where}.gust.direction", f"a lateral gust is antisymmetric: a half model ({half}) "
                             f"cannot fly it; give the analysis full_span = true or a full-span case")
    if settings["control"] is not None and "flap" in settings["controls"]:
        raise InputError(f"{where}.control", "the history of the control 'flap' is also in controls.flap: give it once")
    known = [c.name for c in case.control_surfaces() if c.follows is None]   # a following control has no input
    tables = [(f"controls.{k}", t) for k, t in settings["controls"].items()] + [("control", settings["control"]),
                                                                                ("thrust", settings["thrust"])]
    for key, table in tables:
        if table is not None and table["shape"] != "step" and table["duration"] is None:
            raise InputError(f"{where}.{key}.duration", f"required for shape {table['shape']!r}")
    for key, control in [(f"controls.{k}", k) for k in settings["controls"]] + \
            ([("control", "flap")] if settings["control"] is not None else []):
        if control not in known:
            raise InputError(f"{where}.{key}", f"{control!r} names no control surface; controls: "
                             f"{', '.join(known) or 'none'}")
    if settings["thrust"] is not None and not flight.propulsors:
        raise InputError(f"{where}.thrust", "the case has no [[flight.propulsors]]")



#: the declared results (base.AnalysisType.outputs)
_HISTORIES = {"t": LIST, **{k: LIST for k in ALL_OUTPUTS}}
_PEAKS = {k: {"max_abs_change": VALUE, "change_at_peak": VALUE, "time": VALUE} for k in ALL_OUTPUTS}
RESULTS = {MODEL: {"trim": {"alpha_deg": VALUE, "thrust_N": VALUE, "flap_deg": VALUE, "controls_deg": {ANY_KEY: VALUE}},
                   "nonlinear": _HISTORIES, "linear": _HISTORIES, "static": {k: VALUE for k in ALL_OUTPUTS},
                   "peaks": {"nonlinear": _PEAKS, "linear": _PEAKS, "relative_difference": {k: VALUE for k in ALL_OUTPUTS}},
                   "rms": {"nonlinear": {k: VALUE for k in ALL_OUTPUTS}, "linear": {k: VALUE for k in ALL_OUTPUTS}},
                   "wall_time_per_simulated_second": {"nonlinear": VALUE, "linear": VALUE},
                   "aero_states": OPEN, "inputs": OPEN, "tuned": OPEN}}

ANALYSIS = AnalysisType("flight_response", SCHEMA, run, check=check, outputs=RESULTS)
