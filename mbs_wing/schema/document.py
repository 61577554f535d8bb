"""A whole case file: the top-level tables (an explicit list), validation of a parsed TOML
document against them and the analysis tables it is given, and the cross-references between
tables (sections, members, loads named by other fields).

The analysis tables come from the caller (`mbs_wing.analyses.ANALYSIS_TYPES`): this layer knows
the format, not the analyses."""
import tomllib
from pathlib import Path

import numpy as np

from ..errors import InputError
from .fields import Field, Table, REQUIRED, former_names, validate_table
from .case_meta import CASE, check_file_name
from .sections import SECTION
from .materials import MATERIAL, LAMINATE
from .members import MEMBER
from .root import ROOT
from .point_masses import POINT_MASS
from .loads import LOAD
from .environment import ENVIRONMENT
from .references import REFERENCE
from .aero import AERO
from .flight import FLIGHT, TRIM, TRIM_FIELDS
from .controls import CONTROL


def analysis_table(analysis_tables):
    """The [analyses.<name>] table: `type` selects one of analysis_tables (type -> Table)."""
    return Table("One analysis; `type` selects its fields. Results go to <case>.json under the analysis name.",
                 (Field("type", "string", REQUIRED, description="analysis type"),
                  Field("study", "bool", False, description="the whole analysis is a study: it runs only with "
                        "`mbs-wing run --studies`"),
                  Field("full_span", "bool", False, description="run it on the full-span aircraft mirrored from this "
                        "half model (as [root] full_span; its settings keep the half model's values: a payload mass on the "
                        "symmetry plane is doubled)")),
                 discriminator="type", variants=dict(analysis_tables))


def top_level_fields(analysis_tables):
    """name -> Field of every top-level table, in documentation order (anything else is an error)."""
    fields = (
        Field("case", "table", {}, description="metadata", table=CASE),
        Field("materials", "tables", {}, description="[materials.<name>] ply materials", table=MATERIAL),
        Field("laminates", "tables", {}, description="[laminates.<name>] laminates", table=LAMINATE),
        Field("sections", "tables", REQUIRED, description="[sections.<name>] beam sections", table=SECTION),
        Field("members", "tables", REQUIRED, description="[members.<name>] beam members", table=MEMBER),
        Field("root", "table", REQUIRED, description="root condition", table=ROOT),
        Field("point_masses", "array", [], description="[[point_masses]] lumped masses", table=POINT_MASS),
        Field("loads", "tables", {}, description="[loads.<name>] point loads", table=LOAD),
        Field("environment", "table", {}, description="gravity", table=ENVIRONMENT),
        Field("analyses", "tables", REQUIRED, description="[analyses.<name>] analyses to run",
              table=analysis_table(analysis_tables)),
        Field("references", "array", [], description="[[references]] published results", table=REFERENCE),
        Field("aero", "table", None, description="aerodynamics ([aero], [aero.strip], [aero.vlm])", table=AERO),
        Field("flight", "table", None, description="free flight ([flight], [[flight.conditions]], ...)", table=FLIGHT),
        Field("controls", "tables", {}, description="[controls.<name>] control surfaces", table=CONTROL),
    )
    return {f.name: f for f in fields}


def _check_inertia(J, where, definite):
    """A 3x3 inertia tensor must be symmetric and positive (semi-)definite."""
    if not np.allclose(J, J.T, rtol=1e-10, atol=1e-14 * max(np.abs(J).max(), 1e-300)):
        raise InputError(where, "must be symmetric")
    smallest = np.linalg.eigvalsh(J).min()
    if smallest < 0 or (definite and smallest == 0):
        raise InputError(where, f"must be positive {'definite' if definite else 'semi-definite'} "
                         f"(smallest eigenvalue {smallest:.6g} kg m^2)")


def _check_references(data):
    """Cross-references between tables: sections, members, loads named by other fields."""
    sections, members, loads = data["sections"], data["members"], data["loads"]
    materials, laminates = data["materials"], data["laminates"]

    def material(name, where):
        if name not in materials:
            raise InputError(where, f"unknown material {name!r}; materials: {', '.join(materials) or 'none'}")

    for lname, lam in laminates.items():
        if lam["type"] == "lamination_parameters":
            material(lam["material"], f"laminates.{lname}.material")
            continue
        if (lam["material"] is None) == (lam["materials"] is None):
            raise InputError(f"laminates.{lname}.material", "give exactly one of `material` or `materials`")
        if lam["materials"] is not None:
            if len(lam["materials"]) != len(lam["angles_deg"]):
                raise InputError(f"laminates.{lname}.materials", f"{len(lam['materials'])} materials for "
                                 f"{len(lam['angles_deg'])} plies (angles_deg)")
            for i, m in enumerate(lam["materials"]):
                material(m, f"laminates.{lname}.materials[{i}]")
        else:
            material(lam["material"], f"laminates.{lname}.material")
        if isinstance(lam["ply_thickness"], list) and len(lam["ply_thickness"]) != len(lam["angles_deg"]):
            raise InputError(f"laminates.{lname}.ply_thickness", f"{len(lam['ply_thickness'])} thicknesses for "
                             f"{len(lam['angles_deg'])} plies (angles_deg)")
    for sname, sec in sections.items():
        if sec["type"] != "thin_walled":
            continue
        for i, wall in enumerate(sec["walls"]):
            if wall["laminate"] not in laminates:
                raise InputError(f"sections.{sname}.walls[{i}].laminate", f"unknown laminate {wall['laminate']!r}; "
                                 f"laminates: {', '.join(laminates) or 'none'}")
            if len(wall["points"]) != 2:
                raise InputError(f"sections.{sname}.walls[{i}].points", f"must be [first, second] point indices, "
                                 f"got {wall['points']}")

    def member(name, where):
        if name not in members:
            raise InputError(where, f"unknown member {name!r}; members: {', '.join(members)}")

    for mname, m in members.items():
        for i, seg in enumerate(m["segments"]):
            if seg["section"] not in sections:
                raise InputError(f"members.{mname}.segments[{i}].section",
                                 f"unknown section {seg['section']!r}; sections: {', '.join(sections)}")
        if m["segments"][0]["type"] == "arc" and m["segments"][0]["start_tangent_G"] is None:
            raise InputError(f"members.{mname}.segments[0].start_tangent_G", "an arc that starts a member needs its "
                             "start tangent")
    member(data["root"]["member"], "root.member")
    if data["root"]["type"] == "free_body":
        _check_inertia(data["root"]["inertia_G"], "root.inertia_G", definite=True)
    for i, p in enumerate(data["point_masses"]):
        member(p["member"], f"point_masses[{i}].member")
        if p["inertia_S"] is not None:
            _check_inertia(p["inertia_S"], f"point_masses[{i}].inertia_S", definite=False)
    for name, load in loads.items():
        member(load["member"], f"loads.{name}.member")
        dead = [k for k in ("force_G", "moment_G") if load[k] is not None]
        follower = [k for k in ("force_S", "moment_S") if load[k] is not None]
        if dead and follower:
            raise InputError(f"loads.{name}.{follower[0]}", f"a load is dead (force_G / moment_G) or a follower "
                             f"(force_S / moment_S), not both (also given: {', '.join(dead)})")
        if not any(np.any(load[k]) for k in dead + follower):
            raise InputError(f"loads.{name}.force_G", "the load has neither force nor moment (force_G / moment_G "
                             "for a dead load, force_S / moment_S for a follower load)")
    for aname, a in data["analyses"].items():
        for key in ("loads", "preload"):
            for lname in (a.get(key) or {}):
                if lname not in loads:
                    raise InputError(f"analyses.{aname}.{key}.{lname}", f"unknown load; loads: {', '.join(loads) or 'none'}")
        if a.get("member") is not None:
            member(a["member"], f"analyses.{aname}.member")
    aero, flight = data.get("aero"), data.get("flight")
    if aero:
        member(aero["member"], "aero.member")
        lifting = {aero["member"]: "aero.member"}
        for sname, surface in aero["surfaces"].items():
            where = f"aero.surfaces.{sname}.member"
            member(surface["member"], where)
            if surface["member"] in lifting:
                raise InputError(where, f"member {surface['member']!r} already carries a lifting surface "
                                 f"({lifting[surface['member']]}): one surface per member")
            lifting[surface["member"]] = where
    if flight:
        for key in ("propulsors", "drag_points"):
            for i, item in enumerate(flight[key]):
                member(item["member"], f"flight.{key}[{i}].member")
        if aero:
            # a drag point is carried by a strip: a lifting member's
            lifting_members = [aero["member"], *(t["member"] for t in (aero.get("surfaces") or {}).values())]
            for i, d in enumerate(flight["drag_points"]):
                if d["member"] not in lifting_members:
                    raise InputError(f"flight.drag_points[{i}].member", f"must be a lifting member (aero.member or "
                                     f"an aero.surfaces member: {', '.join(lifting_members)}), got {d['member']!r}")
        names = [p["name"] for p in data["point_masses"]]
        for i, c in enumerate(flight["conditions"]):
            for pname in (c["point_masses"] or {}):
                where = f"flight.conditions[{i}].point_masses.{pname}"
                if pname not in names:
                    raise InputError(where, f"unknown point mass; point masses: {', '.join(names) or 'none'}")
                if names.count(pname) > 1:
                    raise InputError(where, f"{names.count(pname)} point masses are called {pname!r}: give them "
                                     "distinct names in [[point_masses]] name")
    for i, r in enumerate(data["references"]):
        if (r["value"] is None) == (r["compute"] is None):
            raise InputError(f"references[{i}].value", "give exactly one of `value` or `compute`")
        head = r["quantity"].split(".")[0]
        if head not in data["analyses"]:
            raise InputError(f"references[{i}].quantity", f"{r['quantity']!r} does not start with an analysis "
                             f"name; analyses: {', '.join(data['analyses'])}")


#: modules that register tables / analysis types when imported (loaded before validation)


def _check_unique_names(data):
    """Names that results and overrides refer to must be unique."""
    for key, where in (("point_masses", "point_masses"),):
        seen = {}
        for i, item in enumerate(data[key]):
            if item["name"] in seen and item["name"] != "point_mass":
                raise InputError(f"{where}[{i}].name", f"duplicate name {item['name']!r} (also {where}[{seen[item['name']]}])")
            seen.setdefault(item["name"], i)
    flight = data.get("flight")
    if flight:
        seen = {}
        for i, c in enumerate(flight["conditions"]):
            if c["name"] in seen:
                raise InputError(f"flight.conditions[{i}].name", f"duplicate condition name {c['name']!r}")
            seen[c["name"]] = i
        for i, c in enumerate(flight["conditions"]):
            check_file_name(c["name"], f"flight.conditions[{i}].name", "condition name")
        trim = flight["trim"]
        variables = trim["variables"]
        if len(set(variables)) != len(variables):
            raise InputError("flight.trim.variables", f"each trim variable at most once, got {variables}")
        for v in (v for v in variables if v in TRIM_FIELDS and (v != "flap" or not data["controls"])):
            initial, bounds = TRIM_FIELDS[v]
            low, high = trim[bounds]
            if not low <= trim[initial] <= high:
                raise InputError(f"flight.trim.{initial}", f"initial value {trim[initial]:g} lies outside "
                                 f"flight.trim.{bounds} [{low:g}, {high:g}]")
        if np.any(data["environment"]["gravity_G"]):
            raise InputError("environment.gravity_G", "free flight takes gravity from [flight] gravity (its direction "
                             "follows the trim attitude); leave [environment] gravity_G zero in a case with [flight]")


def _check_controls(data):
    """[controls.<name>] on known members, each initial deflection within its bounds; the trim
    variables name 'alpha', 'thrust' or a control ('flap': the [flight] flap of a case without
    [controls]); [controls] and the single [flight] flap fields not both."""
    controls, members = data["controls"], data["members"]
    for name, c in controls.items():
        if c["member"] not in members:
            raise InputError(f"controls.{name}.member", f"unknown member {c['member']!r}; members: {', '.join(members)}")
        low, high = c["bounds_deg"]
        if not low <= c["deflection_deg"] <= high:
            raise InputError(f"controls.{name}.deflection_deg", f"initial value {c['deflection_deg']:g} lies outside "
                             f"controls.{name}.bounds_deg [{low:g}, {high:g}]")
    for name, c in controls.items():
        leader = c.get("follows")
        if leader is None:
            continue
        if leader not in controls or leader == name:
            raise InputError(f"controls.{name}.follows", f"names no other control; controls: {', '.join(controls)}")
        if controls[leader].get("follows") is not None:
            raise InputError(f"controls.{name}.follows", f"{leader!r} follows another control itself: follow "
                             f"{controls[leader]['follows']!r}")
        if c["hinge_chord"] != controls[leader]["hinge_chord"]:
            raise InputError(f"controls.{name}.hinge_chord", f"a following control has its leader's hinge: "
                             f"{controls[leader]['hinge_chord']:g} (controls.{leader}.hinge_chord)")
    flight = data.get("flight")
    if not flight:
        return
    trim = flight["trim"]
    if controls:
        if flight["flap_range"] is not None:
            raise InputError("flight.flap_range", "give the flap as a [controls.<name>] table (member, s_range) in a "
                             "case with [controls]")
        for key in ("flap_deg", "flap_bounds_deg"):
            default = next(f.default for f in TRIM.fields if f.name == key)
            if not np.array_equal(trim[key], default):
                raise InputError(f"flight.trim.{key}", "with [controls], give the initial deflection and bounds as "
                                 "controls.<name>.deflection_deg / bounds_deg")
        known = ("alpha", "thrust", *controls)
    else:
        known = ("alpha", "thrust", "flap")
    for v in trim["variables"]:
        if v in controls and controls[v].get("follows") is not None:
            raise InputError("flight.trim.variables", f"control {v!r} follows {controls[v]['follows']!r}: trim "
                             "the control it follows")
        if v not in known:
            raise InputError("flight.trim.variables", f"trim variable {v!r} names no control surface; choose from "
                             f"{', '.join(known)}{'' if controls else ' (or define [controls.<name>])'}")


def validate_document(raw, analysis_tables, where=""):
    """Validate a parsed TOML document (dict) against the case-file format with the given
    analysis tables (type -> Table). Returns the validated data (defaults filled, values
    converted); raises InputError naming the offending field. A file in a former format is refused
    at its first former field name, the message counting the others (so one run lists them)."""
    document = Table("case file", tuple(top_level_fields(analysis_tables).values()))
    former = former_names(raw, document, where)
    if former:
        (path, message), others = former[0], [p for p, _ in former[1:]]
        if others:
            shown = ", ".join(others[:6]) + (", ..." if len(others) > 6 else "")
            message += f"; {len(others)} more former field name{'s' if len(others) > 1 else ''} in this file: {shown}"
        raise InputError(path, message)
    data = validate_table(raw, document, where)
    for name in data["analyses"]:
        check_file_name(name, f"analyses.{name}", "analysis name")
    _check_unique_names(data)
    _check_references(data)
    _check_controls(data)
    return data


#: largest case file read (a case file is a few kB; anything this big is not one)
MAX_CASE_FILE_BYTES = 10_000_000


def read_document(path):
    """Parsed TOML of a case file (InputError naming the file when it cannot be read: missing, a
    directory, not a regular file, too big, not UTF-8 text, a NUL byte, not valid TOML)."""
    path = Path(path)
    where = str(path)
    try:
        if path.is_dir():
            raise InputError(where, "is a directory, not a case file")
        if path.exists() and not path.is_file():
            raise InputError(where, "is not a regular file (a case file is a TOML text file)")
        with open(path, "rb") as fh:
            content = fh.read(MAX_CASE_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError(where, "case file not found") from None
    except IsADirectoryError:
        raise InputError(where, "is a directory, not a case file") from None
    except PermissionError:
        raise InputError(where, "cannot be read (permission denied)") from None
    except OSError as error:
        raise InputError(where, f"cannot be read: {error.strerror or error}") from None
    if len(content) > MAX_CASE_FILE_BYTES:
        raise InputError(where, f"is larger than {MAX_CASE_FILE_BYTES // 1_000_000} MB: not a case file")
    try:
        text = content.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InputError(where, f"not a text (UTF-8) file (byte {error.start})") from None
    if "\x00" in text:
        raise InputError(where, f"contains a NUL character (byte {content.index(0)}): not a text file")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise InputError(where, f"not valid TOML: {error}") from None
    except RecursionError:
        raise InputError(where, "not valid TOML: nested too deeply") from None
