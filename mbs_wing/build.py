"""Build layer: a validated case -> the specifications the physics takes (`ModelSpec`,
`AeroSpec`, `FlightSpec`) and the coupled objects built from them (`AeroCoupling`,
`FreeFlight`). This is the only module that reads the raw (validated) case data; analyses ask a
`Case` for what they need.

The case format gives angles in degrees (`*_deg`); the specs this module builds are in radians
and SI (a `*_deg` name keeps degrees: `twist_deg`, `flight_path_deg`), converted here.

Mesh refinement (`elements=`) counts the elements of one member (the analysed one); the other
members are refined by the same factor, so a convergence study refines the whole structure
uniformly."""
import copy
from contextlib import contextmanager
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Optional

import numpy as np

from aero.atmosphere import eas_to_tas, isa, prandtl_glauert_factor
from aero.errors import AeroInputError
from aero.interface import SectionFrames
from aero.section_polar import SectionPolar
from aero.strip import StripTheory
from aero.vlm_unsteady import WakeSettings, wake_edges

from .errors import InputError
from .full_span import LEFT, MIRRORED, check_symmetric_half, full_span_data, mirrored_section
from .physics.aero_coupling import AeroCoupling, FlowCondition
from .physics.aero_models import (JoinedStrips, StripSettings, VLMSettings, downwash_mixing, downwash_model,
                                  make_operator, nonlinear_strip_model, nonlinear_vlm_model, stacked_operator)
from .physics.aero_geometry import describe_contact, edge_points, surface_contact
from .physics.controls import ControlSurface, check_overlap, fold_followers, strip_gains
from .physics.flight import FreeFlight, PointDrag, Propulsor, TrimSettings
from .physics.geometry import ArcSegment, StraightSegment, discretise_axis
from .physics.model import (AttachmentSpec, MemberSpec, ModelSpec, PointForceSpec, PointMassSpec, PrescribedRootSpec,
                            RigidBodySpec, attachment_node, build_model, check_attachment_cycles)
from .physics.laminate import (Laminate, OrthotropicMaterial, check_lamination_parameters,
                               rotated_lamination_parameters)
from .physics.sections import Section
from .physics.thin_walled import NonstructuralMass, thin_walled_section
from .schema.aero import MAX_LAGS
from .schema.case_meta import LIMITS, check_file_name
from .schema.flight import TRIM_FIELDS

UNSTEADY_KINDS = ("fit", "jones", "peters", "quasi_steady")


def _planform_tables(t, where):
    """(chord, reference-axis) [[s, value], ...] tables of an [aero] or [aero.surfaces.<name>] table."""
    chord = (_constant_table(t["chord"]) if t["chord_table"] is None
             else _pair_table(t["chord_table"], f"{where}.chord_table", low=0.0))
    ref = (_constant_table(t["reference_axis_chord"]) if t["reference_axis_table"] is None
           else _pair_table(t["reference_axis_table"], f"{where}.reference_axis_table", low=-1e-12, high=1.0))
    return chord, ref


# ---------------------------------------------------------------------------------- specs
@dataclass
class AeroSpec:
    """Aerodynamics of one lifting member: member name; chord (m) and reference-axis chord
    fraction as [[s, value], ...] tables along the arc length (k, 2) (constant: one value at
    s = 0 and at infinity); density (kg/m^3); flow_direction (3,) in G; mirror_plane None or
    'xz'; strip: StripSettings; vlm: VLMSettings."""

    member: str
    chord_table: np.ndarray
    reference_axis_table: np.ndarray
    density: float
    flow_direction: tuple
    mirror_plane: Optional[str]
    strip: StripSettings
    vlm: VLMSettings
    section_polar: Optional[SectionPolar] = None

    surfaces: tuple = ()    # SurfaceSpec of the further lifting surfaces ([aero.surfaces.<name>])

    def distribution(self, s):
        """Chord (m) and reference-axis chord fraction at arc lengths s (n,) of the member."""
        s = np.asarray(s, dtype=float)
        return (np.interp(s, self.chord_table[:, 0], self.chord_table[:, 1]),
                np.interp(s, self.reference_axis_table[:, 0], self.reference_axis_table[:, 1]))


@dataclass
class SurfaceSpec:
    """A further lifting surface ([aero.surfaces.<name>]): name, member, chord and reference-axis
    tables as AeroSpec's, strip: its StripSettings, downwash_gradient: d(epsilon)/d(alpha) of the
    main surface's angle of attack at it."""

    name: str
    member: str
    chord_table: np.ndarray
    reference_axis_table: np.ndarray
    strip: StripSettings
    downwash_gradient: float = 0.0

    distribution = AeroSpec.distribution


@dataclass
class FlightCondition:
    """One flight condition: name, speed (m/s, TAS or EAS as the FlightSpec says), altitude (m),
    density (kg/m^3 or None: ISA), point_masses (name -> kg overrides), flight_path_deg, mach
    (None: TAS / ISA speed of sound)."""

    name: str
    speed: float
    altitude: float = 0.0
    density: Optional[float] = None
    point_masses: dict = field(default_factory=dict)
    flight_path_deg: float = 0.0
    mach: Optional[float] = None


@dataclass
class FlightSpec:
    """Free flight: gravity (m/s^2), speed_kind 'tas' or 'eas', vlm_airfoil_corrections,
    conditions (FlightCondition list), propulsors, drag points, trim (TrimSettings: the control
    surfaces' initial deflections and bounds under their names; the controls: Case.control_surfaces)."""

    gravity: float
    speed_kind: str
    vlm_airfoil_corrections: bool
    conditions: list
    propulsors: list
    drag_points: list
    trim: TrimSettings

    def condition(self, name, where):
        """The condition called name (InputError naming `where` if there is none)."""
        for c in self.conditions:
            if c.name == name:
                return c
        raise InputError(where, f"unknown condition {name!r}; conditions: {', '.join(c.name for c in self.conditions)}")

    def flow(self, condition):
        """(TAS m/s, density kg/m^3) of a condition."""
        _, _, rho, _ = isa(condition.altitude)
        rho = condition.density or rho
        V = condition.speed
        if self.speed_kind == "eas":
            V = eas_to_tas(V, condition.altitude)
        return float(V), float(rho)

    def mach(self, condition):
        """Mach number of a condition: its `mach`, else TAS / ISA speed of sound at its altitude."""
        if condition.mach is not None:
            return float(condition.mach)
        V, _ = self.flow(condition)
        return V / isa(condition.altitude)[3]


def _pair_table(value, where, low=None, high=None):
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


def _constant_table(value):
    return np.array([[0.0, value], [np.inf, value]])


@contextmanager
def aero_input(kind, where="aero"):
    """Turn an aero-package input error ('argument: message') into an InputError naming the
    case-file field: <where>.<kind>.<argument> when the argument is a setting of [aero.<kind>],
    else <where>.<kind>."""
    try:
        yield
    except AeroInputError as error:
        argument, _, message = str(error).partition(": ")
        settings = {"strip": StripSettings, "vlm": VLMSettings}.get(kind)
        known = settings is not None and argument in {f.name for f in fields(settings)}
        raise InputError(f"{where}.{kind}.{argument}" if known else f"{where}.{kind}",
                         message if known else str(error)) from None


def check_strip_settings(strip, where="aero"):
    """Check StripSettings by building the state space of one unit strip (cheap; InputError
    naming the field, before any computation)."""
    with aero_input("strip", where):
        stations = np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        theory = StripTheory(stations, np.tile([1.0, 0.0, 0.0], (2, 1)), np.tile([0.0, 0.0, 1.0], (2, 1)), 1.0,
                             0.25, **strip.operator_options())
        theory.state_space(10.0, 1.0)


def strip_settings(table):
    """StripSettings of a validated [aero.strip] table (its zero-lift angle alpha0_deg in radians)."""
    t = dict(table)
    return StripSettings(alpha0=float(np.radians(t.pop("alpha0_deg"))), **t)


def materials_from_data(data):
    """name -> OrthotropicMaterial of the validated [materials] tables."""
    return {name: OrthotropicMaterial(t["E1"], t["E2"], t["G12"], t["nu12"], t["density"], G13=t["G13"],
                                      G23=t["G23"], name=f"materials.{name}")
            for name, t in data.get("materials", {}).items()}


def laminate_from_table(t, where, materials):
    """Laminate of a validated [laminates.<name>] table (materials: name -> OrthotropicMaterial)."""
    if t["type"] == "lamination_parameters":
        V_A, V_D, V_B = t["lamination_parameters_A"], t["lamination_parameters_D"], t["lamination_parameters_B"]
        check_lamination_parameters(V_A, V_D, V_B, where=where)
        V_A, V_D, V_B = (rotated_lamination_parameters(V, t["orientation_deg"]) for V in (V_A, V_D, V_B))
        return Laminate.from_lamination_parameters(materials[t["material"]], t["thickness"], V_A, V_D, V_B,
                                                   name=where)
    angles = np.asarray(t["angles_deg"], dtype=float) + t["orientation_deg"]
    thickness = np.broadcast_to(np.asarray(t["ply_thickness"], dtype=float), angles.shape)
    plies = [materials[m] for m in t["materials"]] if t["materials"] else [materials[t["material"]]] * len(angles)
    if t["symmetric"]:
        angles, thickness, plies = (np.concatenate([angles, angles[::-1]]),
                                    np.concatenate([thickness, thickness[::-1]]), plies + plies[::-1])
    return Laminate.from_plies(plies, angles, thickness, name=where)


def laminates_from_data(data):
    """name -> Laminate of the validated [laminates] tables."""
    materials = materials_from_data(data)
    return {name: laminate_from_table(t, f"laminates.{name}", materials) for name, t in data.get("laminates", {}).items()}


def thin_walled_from_table(t, where, laminates):
    """ThinWalledSection of a validated [sections.<name>] table of type 'thin_walled'."""
    walls = np.array([w["points"] for w in t["walls"]], dtype=int)
    masses = []
    if t["nonstructural_mass"] > 0:
        masses.append(NonstructuralMass(t["nonstructural_mass"], tuple(t["nonstructural_cg_S"]),
                                        t["nonstructural_inertia_x"]))
    return thin_walled_section(t["points"], walls, [laminates[w["laminate"]] for w in t["walls"]], cells=t["cells"],
                               nonstructural_masses=masses, where=where)


def section_from_table(t, where, laminates=None):
    """Section from a validated [sections.<name>] table (errors name `where`.<field>), with its
    damping (matrix plus stiffness-proportional part); laminates: name -> Laminate, needed by a
    thin-walled section."""
    if t.get("type") == "thin_walled":
        section = thin_walled_from_table(t, where, laminates).section(name=where)
    else:
        section = _undamped_section(t, where)
    if t["damping"] is not None:
        section = replace(section, damping=t["damping"])
        if np.any(section.damping[[1, 2], :]) or np.any(section.damping[:, [1, 2]]):
            raise InputError(f"{where}.damping", "the shear rows and columns (2 and 3) must be zero: shear strain "
                             "rates are not damped (see docs/coupled-sections.md)")
    return section.with_proportional_damping(beta=t["damping_beta"], loss_factor=t["loss_factor"],
                                             frequency_rad_s=t["loss_factor_frequency"], where=where)


def _undamped_section(t, where):
    constants = {k: t[k] for k in ("GJ", "EI_flat", "EI_chord")}
    if t["stiffness"] is not None:
        given = [k for k in ("EA", "GA_chord", "GA_flat", "GJ", "EI_flat", "EI_chord") if t[k] is not None]
        if t["bend_twist_coupling"]:
            given.append("bend_twist_coupling")
        if given:
            raise InputError(f"{where}.stiffness", f"give either the full stiffness or the constants, not both "
                             f"(also given: {', '.join(given)})")
        inertia_x = t["inertia_flat"] + t["inertia_chord"] if t["inertia_x"] is None else t["inertia_x"]
        return Section(stiffness=t["stiffness"], mass_per_length=t["mass_per_length"],
                       inertia=np.diag([inertia_x, t["inertia_flat"], t["inertia_chord"]]),
                       cg_offset=t["cg_offset_S"], name=where)
    for k, v in constants.items():
        if v is None:
            raise InputError(f"{where}.{k}", "missing required field (or give the full `stiffness`)")
    section = Section.from_constants(**constants, EA=t["EA"], GA_chord=t["GA_chord"], GA_flat=t["GA_flat"],
                                  mass_per_length=t["mass_per_length"], inertia_x=t["inertia_x"],
                                  inertia_flat=t["inertia_flat"], inertia_chord=t["inertia_chord"],
                                  cg_offset=t["cg_offset_S"], name=where)
    c = t["bend_twist_coupling"]
    if c:
        K = section.stiffness.copy()
        K[3, 4] = K[4, 3] = c * np.sqrt(K[3, 3] * K[4, 4])
        section = replace(section, stiffness=K)
    return section


def stiffened(section, factor):
    """Section with its whole stiffness (axial, shear, torsion, bending and their couplings)
    multiplied by factor (rigid-aircraft comparison): the ratios of its stiffnesses, and so the
    conditioning of the beam, stay those of the section."""
    return replace(section, stiffness=section.stiffness * factor)


# ---------------------------------------------------------------------------------- the case
@dataclass
class Case:
    """A validated case: name (results file stem), path (file read or None) and the validated
    tables (`data`, read only by this module). Analyses get their own settings from `analyses`
    and everything else through the methods below."""

    name: str
    path: Optional[Path]
    data: dict
    analysis_types: dict = field(default=None, repr=False)   # name -> AnalysisType the case was validated with

    @classmethod
    def from_document(cls, data, name=None, path=None, analysis_types=None):
        """Case of a validated document (schema.validate_document), with the checks that need the
        physics: the case name a plain file name, sections (positive-definite stiffness,
        inertia), the mesh within case.limits.max_elements, the members' reference axes, arc
        lengths within their members, chord tables, strip data, closed-form references."""
        laminates = laminates_from_data(data)
        for sname, t in data["sections"].items():
            section_from_table(t, f"sections.{sname}", laminates)
        case = cls(name=data["case"]["name"] or name or "case", path=path, data=data, analysis_types=analysis_types)
        check_file_name(case.name, "case.name", "case name")
        case.check_elements()
        case.check_arc_lengths()
        case.check_controls()
        case.check_attachments()
        case.check_surfaces()
        case.check_half_model_surfaces()
        if case.has_aero:
            check_strip_settings(case.aero_spec().strip)
        case.check_closed_form_references()
        check_symmetric_half(data)
        if data["root"].get("full_span") and data["root"].get("symmetric_half"):
            case.data = full_span_data(data)
            case.check_elements()
            case.check_controls()
        return case

    def for_analysis(self, settings):
        """The case an analysis runs on: this one, or with the analysis' `full_span` the full-span
        aircraft mirrored from this half model (built once)."""
        if not settings.get("full_span") or self.data["root"].get("full_span"):
            return self
        # kept with the data it mirrors: a copy of this case with other data (with_strip_unsteady) rebuilds it
        cached = getattr(self, "_full_span_case", None)
        if cached is None or cached[0] is not self.data:
            other = copy.copy(self)
            other.data = full_span_data(self.data)
            other.check_elements()
            other.check_controls()
            self._full_span_case = cached = (self.data, other)
        return cached[1]

    @property
    def is_full_span(self):
        """True for a full-span aircraft mirrored from a half model ([root] full_span)."""
        return bool(self.data["root"].get("full_span"))

    def mirror_image(self, member):
        """Name of the member that is the mirror image of `member` in a full-span aircraft mirrored
        from a half model (built from its tip inward), or None."""
        name = member + LEFT
        return name if self.is_full_span and name in self.data["members"] else None

    # ------------------------------------------------------------------ load-time checks
    def limit(self, key):
        """Value of [case] limits.<key> (its default when the data has no limits table)."""
        limits = self.data.get("case", {}).get("limits") or {}
        return limits.get(key, next(f.default for f in LIMITS.fields if f.name == key))

    def check_limit(self, key, size, where, what):
        """InputError naming `where` when size exceeds [case] limits.<key>; `what` describes the
        size, e.g. '1e+12 time steps (t_end 1 s / step_size 1e-12 s)'."""
        limit = self.limit(key)
        if size > limit:
            raise InputError(where, f"{what} exceed{'s' if what.startswith('a ') else ''} case.limits.{key} = "
                             f"{limit}; raise the limit in [case] limits if you mean it")

    def free_coordinates(self, elements=None, member=None):
        """Upper bound of the unconstrained structural coordinates of the mesh model_spec(elements=,
        member=) builds: six per node, less the six of a clamped root."""
        nodes = sum(n + 1 for n in self.mesh(elements, member).values())
        return 6 * nodes - (6 if self.data["root"]["type"] == "clamped" else 0)

    def check_elements(self, elements=None, member=None, where=None):
        """The mesh model_spec(elements=, member=) builds has at most case.limits.max_elements
        beam elements in all; where: the field asking for it (default: the largest segment of the
        case's own mesh)."""
        mesh = self.mesh(elements, member)
        total = sum(mesh.values())
        if total <= self.limit("max_elements"):
            return
        if where is None:
            where = max(((f"members.{m}.segments[{i}].elements", seg["elements"])
                         for m, t in self.data["members"].items() for i, seg in enumerate(t["segments"])),
                        key=lambda item: item[1])[0]
        n = 6 * sum(k + 1 for k in mesh.values())
        split = f"{', '.join(f'{m} {k}' for m, k in mesh.items())}; " if len(mesh) > 1 else ""
        self.check_limit("max_elements", total, where, f"{total} beam elements in total ({split}about {n} "
                         f"coordinates: dense matrices of {n} x {n}, {8 * n * n / 1e9:.2g} GB each)")

    def member_axes(self):
        """member -> AxisDiscretisation of the case's mesh (reference-axis geometry only; its errors
        name the member's fields)."""
        return {name: discretise_axis(spec.start_G, spec.segments, spec.chord_direction_G, name=f"members.{name}")
                for name, spec in ((m, self._member_spec(m, None, None)) for m in self.data["members"])}

    def check_arc_lengths(self):
        """Every arc length given (root, point masses, loads, propulsors, drag points) lies within
        its member; drag points at nodes (control surfaces: check_controls)."""
        axes = self.member_axes()

        def within(member, s, where):
            total = axes[member].s[-1]
            if not s <= total * (1 + 1e-9):
                raise InputError(where, f"arc length {s:g} m is beyond the end of member {member!r} "
                                 f"(length {total:g} m)")

        d = self.data
        within(d["root"]["member"], d["root"]["s"], "root.s")
        for i, p in enumerate(d["point_masses"]):
            within(p["member"], p["s"], f"point_masses[{i}].s")
        for name, load in d["loads"].items():
            within(load["member"], load["s"], f"loads.{name}.s")
        flight, aero = d.get("flight"), d.get("aero")
        if not flight:
            return
        for key in ("propulsors", "drag_points"):
            for i, item in enumerate(flight[key]):
                within(item["member"], item["s"], f"flight.{key}[{i}].s")
        if not aero:
            return
        for i, pd in enumerate(flight["drag_points"]):
            s = axes[pd["member"]].s
            nearest = s[np.argmin(np.abs(s - pd["s"]))]
            if abs(nearest - pd["s"]) > 1e-6 * max(s[-1], 1.0):
                raise InputError(f"flight.drag_points[{i}].s", f"must be at a node of {pd['member']!r} (nearest "
                                 f"{nearest:.6g} m)")

    def check_attachments(self):
        """Joined members ([members.<name>] attach): the member attached to exists and is not the
        member itself, no cycles, the [root] member is not attached too, 'body' needs a free body,
        s lies on a node of the member attached to and that node coincides with this member's
        start_G, `rigid` needs `attach`."""
        d = self.data
        members = d["members"]
        parents = {}
        for name, m in members.items():
            where = f"members.{name}"
            if m["attach"] is None:
                if m["rigid"]:
                    raise InputError(f"{where}.rigid", "a rigid member must be attached (`attach`)")
                continue
            to = m["attach"]["to"]
            if name == d["root"]["member"]:
                raise InputError(f"{where}.attach", f"member {name!r} carries the [root] condition and cannot be "
                                 "attached too (attach the other members to it)")
            if to == "body":
                if d["root"]["type"] != "free_body":
                    raise InputError(f"{where}.attach.to", "'body' needs a free-floating body ([root] type 'free_body')")
            elif to != "ground":
                if to not in members:
                    raise InputError(f"{where}.attach.to", f"unknown member {to!r}; members: {', '.join(members)}, "
                                     "or 'body' / 'ground'")
                if to == name:
                    raise InputError(f"{where}.attach.to", "a member cannot be attached to itself")
                parents[name] = to
        check_attachment_cycles(parents)
        if not parents and not any(m["attach"] for m in members.values()):
            return
        axes = self.member_axes()
        for name, m in members.items():
            if m["attach"] is None or m["attach"]["to"] in ("body", "ground"):
                continue
            to = m["attach"]["to"]
            attachment_node(axes[to], axes[name], m["attach"]["s"], to, f"members.{name}", m["attach"].get("end", False))

    def check_surfaces(self):
        """The lifting surfaces (the [aero] member and each [aero.surfaces.<name>]) neither cross
        nor overlap each other in the undeformed lattice, nor meet at a station with their chords
        the other way; with mirror_plane 'xz' not their mirror images either
        (aero_geometry.surface_contact: sharing a station line at a junction is allowed).
        InputError naming the later surface's table (aero.member for the [aero] member and its
        image)."""
        aero = self.data.get("aero")
        if not aero or (not aero["surfaces"] and aero["mirror_plane"] != "xz"):
            return
        spec = self.aero_spec()
        axes = self.member_axes()
        surfaces = [("aero.member", f"the [aero] surface (member {spec.member!r})", spec)] + [
            (f"aero.surfaces.{sf.name}", f"surface {sf.name!r} (member {sf.member!r})", sf) for sf in spec.surfaces]
        le, te = [], []
        for _, _, surface in surfaces:
            axis = axes[surface.member]
            chord, ref = surface.distribution(axis.s)
            edges = edge_points(SectionFrames.from_rotations(axis.r_G, axis.C_GS, chord, ref))
            le.append(edges[0])
            te.append(edges[1])
        contact = surface_contact(le, te, aero["mirror_plane"] if aero["mirror_plane"] == "xz" else None)
        if contact is not None:
            k, line = describe_contact(contact, [label for _, label, _ in surfaces])
            raise InputError(surfaces[k][0], line)

    def vlm_panels(self, elements=None, n_chordwise=None, wake_length_chords=None):
        """(bound, wake, spanwise, chordwise wake) panel counts of the VLM of the aero member at
        the mesh refined to `elements` (the wake panels are the aerodynamic states)."""
        aero = self.aero_spec()
        M = n_chordwise or aero.vlm.n_chordwise
        length = wake_length_chords or aero.vlm.wake_length_chords
        spanwise = self.mesh(elements, aero.member)[aero.member] * aero.vlm.spanwise_subdivisions
        K = wake_edges(length, 1.0 / M, WakeSettings.growth).size - 1     # lengths in chords
        return spanwise * M, spanwise * K, spanwise, K

    def check_vlm_panels(self, where, elements=None, n_chordwise=None, wake_length_chords=None):
        """The VLM built with these settings has at most case.limits.max_panels panels."""
        bound, wake, spanwise, K = self.vlm_panels(elements, n_chordwise, wake_length_chords)
        M = n_chordwise or self.aero_spec().vlm.n_chordwise
        self.check_limit("max_panels", bound + wake, where, f"a vortex lattice of {bound + wake} panels "
                         f"({spanwise} spanwise x ({M} chordwise + {K} wake))")

    def check_closed_form_references(self):
        """[[references]] compute = ...: the closed form applies to the analysis it names (checked
        here so it does not fail after the analysis was computed)."""
        for i, r in enumerate(self.references):
            if r["compute"] is None:
                continue
            where = f"references[{i}].compute"
            analysis = r["quantity"].split(".")[0]
            settings = self.analyses[analysis]
            member = self.report_member(settings)
            segs = self.data["members"][member]["segments"]
            if any(seg["type"] != "straight" for seg in segs) or len({seg["section"] for seg in segs}) != 1:
                raise InputError(where, f"{r['compute']!r} needs member {member!r} of analyses.{analysis} to be "
                                 "straight with one section")
            if r["compute"] == "inextensible_elastica_tip":
                loads = settings.get("loads") or {}
                if settings["type"] != "static" or len(loads) != 1:
                    raise InputError(where, f"{r['compute']!r} needs a static analysis with exactly one tip load; "
                                     f"analyses.{analysis} is {settings['type']!r} with loads "
                                     f"{', '.join(loads) or 'none'}")
                (lname, factor), = loads.items()
                force, moment = self.load_vector(lname)
                if factor == 0 or not np.any(force) or np.any(moment):
                    raise InputError(where, f"{r['compute']!r} needs a non-zero tip force without moment "
                                     f"(loads.{lname} at factor {factor:g})")
            elif r["compute"] == "euler_bernoulli_clamped_modes":
                if settings["type"] != "modes":
                    raise InputError(where, f"{r['compute']!r} needs a modes analysis; analyses.{analysis} is "
                                     f"{settings['type']!r}")

    # ------------------------------------------------------------------ metadata
    def fingerprint(self, analysis, settings, version):
        """Hash (16 hex digits) of everything an analysis' results depend on: the model, aero and
        flight tables (not the metadata or references), its effective settings and the package
        version. An unchanged fingerprint means a rerun would compute the same results."""
        import hashlib
        import json

        def plain(value):
            if isinstance(value, dict):
                return {str(k): plain(v) for k, v in sorted(value.items())}
            if isinstance(value, (list, tuple)):
                return [plain(v) for v in value]
            if isinstance(value, np.ndarray):
                return plain(value.tolist())
            if isinstance(value, (np.floating, np.integer)):
                return value.item()
            if callable(value):
                return {"expression": getattr(value, "text", repr(value))}
            return value

        inputs = {k: v for k, v in self.data.items() if k not in ("case", "analyses", "references")}
        text = json.dumps({"inputs": plain(inputs), "analysis": analysis, "settings": plain(settings),
                           "version": version}, sort_keys=True, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def title(self):
        return self.data["case"]["title"]

    @property
    def data_source(self):
        """The case's `[case] source` text on one line ('' when it gives none)."""
        return " ".join(str(self.data["case"].get("source") or "").split())

    @property
    def analyses(self):
        """name -> validated settings of each [analyses.<name>] (its `type` included)."""
        return self.data["analyses"]

    @property
    def references(self):
        return self.data["references"]

    @property
    def root_type(self):
        """'clamped' or 'free_body' ([root] type)."""
        return self.data["root"]["type"]

    @property
    def root_member(self):
        return self.data["root"]["member"]

    @property
    def member_names(self):
        return list(self.data["members"])

    @property
    def point_mass_names(self):
        return [p["name"] for p in self.data["point_masses"]]

    @property
    def has_aero(self):
        return self.data.get("aero") is not None

    def report_member(self, settings):
        """Member an analysis reports (its `member` setting, default the first member)."""
        return settings.get("member") or next(iter(self.data["members"]))

    def sections(self):
        """name -> Section of the case."""
        laminates = laminates_from_data(self.data)
        sections = {name: section_from_table(t, f"sections.{name}", laminates)
                    for name, t in self.data["sections"].items()}
        if self.is_full_span:   # the left half's sections: the mirror images of the right half's
            sections.update({name + MIRRORED: mirrored_section(sec) for name, sec in sections.items()})
        return sections

    def thin_walled_sections(self):
        """name -> ThinWalledSection (stiffness, shear and tension centres, mass) of the case's
        thin-walled sections."""
        laminates = laminates_from_data(self.data)
        return {name: thin_walled_from_table(t, f"sections.{name}", laminates)
                for name, t in self.data["sections"].items() if t.get("type") == "thin_walled"}

    def member_elements(self, member):
        """Total number of elements of a member in the case."""
        return sum(seg["elements"] for seg in self.data["members"][member]["segments"])

    def mesh(self, elements=None, member=None):
        """member -> element count of the mesh that model_spec(elements=, member=) builds."""
        return {name: sum(seg.n_elements for seg in spec.segments)
                for name, spec in ((m, self._member_spec(m, elements, member)) for m in self.data["members"])}

    def load_is_follower(self, name):
        """True when [loads.<name>] is a follower load (given in the section frame: force_S / moment_S)."""
        load = self.data["loads"][name]
        return load["force_S"] is not None or load["moment_S"] is not None

    def load_vector(self, name):
        """(force (3,) N, moment (3,) N m) of [loads.<name>] at unit factor, in G for a dead load and in
        the section frame for a follower load (load_is_follower)."""
        load = self.data["loads"][name]
        frame = "S" if self.load_is_follower(name) else "G"
        return tuple(np.zeros(3) if load[f"{k}_{frame}"] is None else np.array(load[f"{k}_{frame}"], float)
                     for k in ("force", "moment"))

    def load_placement(self, name):
        """(follower, offset_S (3,) m, member, s m) of [loads.<name>]."""
        load = self.data["loads"][name]
        return self.load_is_follower(name), np.array(load["offset_S"]), load["member"], load["s"]

    def member_length(self, member):
        """Arc length (m) of a member's reference axis: its straight segments' lengths and its arcs'
        radius x swept angle."""
        return float(sum(s["length"] if s["type"] == "straight" else np.radians(s["angle_deg"]) * s["radius"]
                         for s in self.data["members"][member]["segments"]))

    def straight_member(self, member):
        """(length m, Section) of a member made of straight segments of one section (closed forms);
        InputError otherwise."""
        segs = self.data["members"][member]["segments"]
        if any(s["type"] != "straight" for s in segs) or len({s["section"] for s in segs}) != 1:
            raise InputError(f"members.{member}.segments", "closed-form references need one straight section")
        return sum(s["length"] for s in segs), self.sections()[segs[0]["section"]]

    # ------------------------------------------------------------------ structure
    def _member_spec(self, name, elements, refined_member):
        m = self.data["members"][name]
        factor = 1.0
        if elements is not None:
            refined_member = refined_member or next(iter(self.data["members"]))
            factor = elements / self.member_elements(refined_member)
        segments = []
        for seg in m["segments"]:
            n = seg["elements"] if elements is None else max(1, int(round(seg["elements"] * factor)))
            twist = tuple(seg["twist_deg"])
            if seg["type"] == "straight":
                segments.append(StraightSegment(seg["length"], tuple(seg["direction_G"]), n, seg["section"], twist))
            else:
                tangent = None if seg["start_tangent_G"] is None else tuple(seg["start_tangent_G"])
                segments.append(ArcSegment(seg["radius"], seg["angle_deg"], tuple(seg["center_direction_G"]), n,
                                           seg["section"], twist, tangent))
        # `end` (the end point attached) is set by the full-span mirroring only (full_span.py)
        attach = None if m["attach"] is None else AttachmentSpec(m["attach"]["to"], m["attach"]["s"],
                                                                 m["attach"].get("end", False))
        return MemberSpec(name, tuple(m["start_G"]), segments, tuple(m["chord_direction_G"]), attach=attach,
                          rigid=m["rigid"])

    def model_spec(self, static_loads=None, dynamic_loads=None, elements=None, member=None, prescribed_root=None,
                   point_masses=None, stiffness_factor=None, gravity=True):
        """ModelSpec of the case.

        static_loads: load name -> factor (constant loads). dynamic_loads: load name -> f(t)
        (in static solves they act at factor 1, so pass them only for time integration).
        elements: element count of `member` (default the first member); every member is refined
        by the same factor (segments in proportion). prescribed_root: six functions of t and a
        method, (functions, method), replacing the clamp. point_masses: name -> mass overrides.
        stiffness_factor: sections stiffened (rigid-aircraft comparison). gravity: False leaves
        out [environment] gravity."""
        d = self.data
        members = [self._member_spec(name, elements, member) for name in d["members"]]
        root = d["root"]
        clamped, body, prescribed = [], None, None
        if prescribed_root is not None:
            functions, method = prescribed_root
            prescribed = PrescribedRootSpec(root["member"], tuple(functions), method)
        elif root["type"] == "clamped":
            clamped = [(root["member"], root["s"])]
        else:
            body = RigidBodySpec(root["member"], root["s"], root["mass"], tuple(root["cg_G"]), root["inertia_G"],
                                 root["symmetric_half"])
        overrides = point_masses or {}
        # a mirrored left copy (name + LEFT) takes the override of its right original
        masses = [PointMassSpec(p["member"], p["s"], overrides.get(p["name"].removesuffix(LEFT), p["mass"]),
                                tuple(p["offset_S"]), p["inertia_S"], p["name"]) for p in d["point_masses"]]
        forces = [self._force_spec(name, factor, None) for name, factor in (static_loads or {}).items()]
        forces += [self._force_spec(name, 1.0, f, f"{name}:dynamic") for name, f in (dynamic_loads or {}).items()]
        sections = self.sections()
        if stiffness_factor:
            sections = {k: stiffened(sec, stiffness_factor) for k, sec in sections.items()}
        g = d["environment"]["gravity_G"]
        return ModelSpec(members=members, sections=sections, clamped=clamped, body=body,
                         prescribed_root=prescribed, point_masses=masses, point_forces=forces,
                         gravity_G=tuple(g) if gravity and np.any(g) else None)

    def _force_spec(self, name, factor, function, label=None):
        load = self.data["loads"][name]
        force, moment = self.load_vector(name)
        return PointForceSpec(load["member"], load["s"], force=tuple(factor * force), moment=tuple(factor * moment),
                              follower=self.load_is_follower(name), offset_S=tuple(load["offset_S"]),
                              time_function=function, name=label or name)

    # ------------------------------------------------------------------ aerodynamics
    def aero_spec(self, where="aero"):
        """AeroSpec of the [aero] table (InputError naming `where` if the case has none)."""
        aero = self.data.get("aero")
        if not aero:
            raise InputError(where, "this analysis needs an [aero] table")
        chord, ref = _planform_tables(aero, "aero")
        mirror = aero["mirror_plane"] if aero["mirror_plane"] != "none" else None
        strip = strip_settings(aero["strip"])
        surfaces = []
        for name, t in aero["surfaces"].items():
            s_chord, s_ref = _planform_tables(t, f"aero.surfaces.{name}")
            surfaces.append(SurfaceSpec(name, t["member"], s_chord, s_ref,
                                        strip if t["strip"] is None else strip_settings(t["strip"]),
                                        t["downwash_gradient"]))
        return AeroSpec(member=aero["member"], chord_table=chord, reference_axis_table=ref, density=aero["density"],
                        flow_direction=tuple(aero["flow_direction_G"]), mirror_plane=mirror,
                        strip=strip, vlm=VLMSettings(**aero["vlm"]),
                        section_polar=section_polar(aero["section_polar"]), surfaces=tuple(surfaces))

    def coupling(self, kind, elements=None, root_angle_deg=0.0, speed=None, vlm_overrides=None, where="aero"):
        """AeroCoupling of the case's clamped/prescribed model (refined to `elements` of the aero
        member, root pitched by root_angle_deg) with `kind` ('strip' or 'vlm') aerodynamics;
        'strip_polar' / 'vlm_polar': the same with the [aero.section_polar] viscous section lift
        on its steady loads."""
        aero = self.aero_spec(where)
        kind, polar = _polar_kind(kind, aero, where)
        spec = self.model_spec(elements=elements, member=aero.member)
        if root_angle_deg:
            spec.members = [replace(m, segments=[replace(s, twist_deg=tuple(np.asarray(s.twist_deg) + root_angle_deg))
                                                 for s in m.segments]) for m in spec.members]
        if aero.surfaces and polar:
            raise InputError("aero.surfaces", f"the section polar ({kind}_polar) holds the [aero] member only: "
                             "further lifting surfaces need the model 'strip' or 'vlm'")
        model = build_model(spec)
        chord, ref = aero.distribution(model.members[aero.member].axis.s)
        if aero.surfaces:
            return self._surfaces_coupling(model, aero, chord, ref, speed, kind, vlm_overrides)
        if kind == "strip":
            if aero.strip.compressibility != "none":
                raise InputError("aero.strip.compressibility", "compressibility needs a Mach number: it applies to "
                                 "free-flight conditions ([[flight.conditions]]) only; set it to 'none' here")
            with aero_input("strip"):
                operator = make_operator(model, aero.member, "strip", chord, ref, **aero.strip.operator_options())
        else:
            vlm = replace(aero.vlm, **(vlm_overrides or {}))
            with aero_input("vlm"):
                operator = make_operator(model, aero.member, "vlm", chord, ref, mirror_plane=aero.mirror_plane,
                                         **vlm.operator_options())
        flow = FlowCondition(speed or 10.0, aero.density, direction_G=aero.flow_direction)
        coupling = AeroCoupling(model, aero.member, flow, operator, chord=0.5 * (chord[:-1] + chord[1:]))
        if polar:
            coupling.section_polar = aero.section_polar
        return coupling

    def lifting_surfaces(self, model, aero):
        """(member, chord (n,), reference-axis fraction (n,), StripSettings, downwash_gradient, table)
        of every lifting surface on the nodes of a built model: the [aero] member first, then the
        [aero.surfaces.<name>] in their order (table: the case-file table naming its fields)."""
        chord, ref = aero.distribution(model.members[aero.member].axis.s)
        surfaces = [(aero.member, chord, ref, aero.strip, 0.0, "aero")]
        for sf in aero.surfaces:
            s_chord, s_ref = sf.distribution(model.members[sf.member].axis.s)
            surfaces.append((sf.member, s_chord, s_ref, sf.strip, sf.downwash_gradient, f"aero.surfaces.{sf.name}"))
        return surfaces

    def _surfaces_coupling(self, model, aero, chord, ref, speed, kind, vlm_overrides=None):
        """AeroCoupling over the [aero] member and the further surfaces (_surfaces_operator) of a
        clamped or prescribed-root model at the [aero] flow."""
        surfaces = self.lifting_surfaces(model, aero)
        for *_, strip, _, table in surfaces:
            if strip.compressibility != "none":
                raise InputError(f"{table}.strip.compressibility", "compressibility needs a Mach number: it applies "
                                 "to free-flight conditions only; set it to 'none' here")
        flow = FlowCondition(speed or 10.0, aero.density, direction_G=aero.flow_direction)
        operator, _, strip_chords = self._surfaces_operator(model, aero, surfaces, kind,
                                                            replace(aero.vlm, **(vlm_overrides or {})))
        return AeroCoupling(model, [m for m, *_ in surfaces], flow, operator, chord=strip_chords)

    def _surfaces_operator(self, model, aero, surfaces, kind, vlm, strip_of=None):
        """(operator, strip providers, strip chords (N,)) of the lifting surfaces of
        lifting_surfaces. Strip theory: one strip operator per surface (section data
        strip_of(StripSettings) of each surface's, default its own), side by side
        (aero_models.stacked_operator), with each surface's quasi-steady downwash from the [aero]
        member's angle of attack; VLM (settings vlm): all surfaces in one lattice (the wing's wake
        reaches the tail; providers empty)."""
        members = [m for m, *_ in surfaces]
        strip_chords = np.concatenate([0.5 * (c[:-1] + c[1:]) for _, c, *_ in surfaces])
        if kind == "vlm":
            for _, _, _, _, gradient, table in surfaces:
                if gradient:
                    raise InputError(f"{table}.downwash_gradient", "the VLM computes the downwash of the wing at "
                                     "the tail itself (one lattice): leave it 0")
            with aero_input("vlm"):
                operator = make_operator(model, members, "vlm", [c for _, c, *_ in surfaces],
                                         [r for _, _, r, *_ in surfaces], mirror_plane=aero.mirror_plane,
                                         **vlm.operator_options())
            return operator, [], strip_chords
        providers, n_strips = [], []
        for member, c, r, strip, _, table in surfaces:
            with aero_input("strip", table):
                options = (strip if strip_of is None else strip_of(strip)).operator_options()
                providers.append(make_operator(model, member, "strip", c, r, **options))
            n_strips.append(len(model.members[member].elements))
        mixing = downwash_mixing(n_strips, model.members[aero.member].axis.element_lengths,
                                 [g for *_, g, _ in surfaces])
        return stacked_operator(providers, n_strips, input_mixing=mixing), providers, strip_chords

    def with_strip_unsteady(self, variant, where):
        """A copy of the case whose [aero.strip] unsteady model is `variant`: 'fit', 'fit:n',
        'jones', 'peters:n' or 'quasi_steady' (InputError naming `where` otherwise)."""
        kind, _, count = variant.partition(":")
        if kind not in UNSTEADY_KINDS or (count and not count.isdigit()) \
                or (kind == "peters" and not count) or (count and kind in ("jones", "quasi_steady")):
            raise InputError(where, f"unknown unsteady variant {variant!r}: use 'fit', 'fit:n', 'jones', 'peters:n' "
                                    "(n inflow states) or 'quasi_steady'")
        other = copy.copy(self)
        other.data = dict(self.data)
        other.data["aero"] = dict(self.data["aero"])
        strip = dict(self.data["aero"]["strip"], unsteady=kind)
        if count:
            if int(count) < 2:
                raise InputError(where, f"unsteady variant {variant!r}: at least 2 states")
            if int(count) > MAX_LAGS:
                raise InputError(where, f"unsteady variant {variant!r}: at most {MAX_LAGS} states")
            strip["n_lags"] = int(count)
        other.data["aero"]["strip"] = strip
        return other

    # ------------------------------------------------------------------ free flight
    def flight_spec(self, where="flight"):
        """FlightSpec of the [flight] table (InputError naming `where` if the case has none)."""
        f = self.data.get("flight")
        if not f or not self.data.get("aero"):
            raise InputError(where, "free-flight analyses need [flight] and [aero] tables")
        self.check_antisymmetric_controls()
        t = f["trim"]
        # angles (alpha, flap) in degrees in the case, radians in TrimSettings; thrust in N
        to_si = {"alpha": np.radians, "thrust": float, "flap": np.radians}
        trim = TrimSettings(variables=tuple(t["variables"]),
                            initial={k: float(to_si[k](t[TRIM_FIELDS[k][0]])) for k in to_si},
                            bounds={k: tuple(float(to_si[k](x)) for x in t[TRIM_FIELDS[k][1]]) for k in to_si},
                            tolerance=t["tolerance"], static=replace(TrimSettings().static, n_steps=t["static_steps"]))
        for c in self.control_surfaces():
            trim.initial[c.name], trim.bounds[c.name] = c.deflection, c.bounds
        conditions = [FlightCondition(name=c["name"], speed=c["speed"], altitude=c["altitude"], density=c["density"],
                                      point_masses=dict(c["point_masses"] or {}),
                                      flight_path_deg=c["flight_path_deg"], mach=c["mach"]) for c in f["conditions"]]
        props = [Propulsor(p["member"], p["s"], tuple(p["direction_S"]), tuple(p["offset_S"]), p["share"])
                 for p in f["propulsors"]]
        drags = [PointDrag(d["member"], d["s"], d["area"], d["cd"], tuple(d["offset_S"]), d["share"],
                           d.get("strip_before_node", False)) for d in f["drag_points"]]
        return FlightSpec(gravity=f["gravity"], speed_kind=f["speed_kind"],
                          vlm_airfoil_corrections=f["vlm_airfoil_corrections"],
                          conditions=conditions, propulsors=props, drag_points=drags, trim=trim)

    def free_flight(self, condition, stiffness_factor=None, kind="strip", elements=None):
        """FreeFlight of the case's aircraft at a FlightCondition (payload overrides applied);
        elements: element count of the [aero] member, every member refined by the same factor
        (model_spec; default the case's mesh)."""
        flight = self.flight_spec()
        aero = self.aero_spec()
        names = {p["name"] for p in self.data["point_masses"]}
        for name in condition.point_masses:
            if name not in names:
                raise InputError(f"flight.conditions.{condition.name}.point_masses.{name}",
                                 f"unknown point mass; point masses: {', '.join(sorted(names)) or 'none'}")
        # gravity acts through FreeFlight, turned with the attitude ([environment] gravity is zero here)
        model = build_model(self.model_spec(point_masses=condition.point_masses, stiffness_factor=stiffness_factor,
                                            gravity=False, elements=elements, member=aero.member))
        surfaces = self.lifting_surfaces(model, aero)
        members = [m for m, *_ in surfaces]
        lifting = aero.member if len(surfaces) == 1 else members    # one member: the single-surface operators
        chord, ref = surfaces[0][1], surfaces[0][2]
        controls = self.control_surfaces()
        gains = self.coupling_gains(self.control_gains(model), controls, model, members)
        strips = {member: strip for member, _, _, strip, _, _ in surfaces}
        if kind == "strip":
            for *_, strip, _, table in surfaces[1:]:
                if strip.compressibility != aero.strip.compressibility:
                    raise InputError(f"{table}.strip.compressibility", f"must be the [aero.strip] one "
                                     f"({aero.strip.compressibility!r}) in free flight: the Mach number is the "
                                     "aircraft's")
                if strip.added_mass != aero.strip.added_mass:
                    raise InputError(f"{table}.strip.added_mass", f"must be the [aero.strip] one "
                                     f"({aero.strip.added_mass}) in free flight (the steady pitch damping of the "
                                     "nonlinear loads is one model)")
            if len(surfaces) == 1:
                with aero_input("strip"):
                    provider = make_operator(model, aero.member, "strip", chord, ref,
                                             **strip_options(aero.strip, flight, condition).operator_options())
                steady_strips, downwash = provider, None
            else:
                provider, providers, _ = self._surfaces_operator(
                    model, aero, surfaces, "strip", aero.vlm, lambda strip: strip_options(strip, flight, condition))
                steady_strips = JoinedStrips(providers)
                downwash = downwash_model([len(model.members[m].elements) for m in members],
                                          model.members[aero.member].axis.element_lengths,
                                          [g for *_, g, _ in surfaces])
            control_section_data(steady_strips, controls, gains, strips, flight, condition)
            compressible_at = None
            if aero.strip.compressibility == "prandtl_glauert":
                mach = flight.mach(condition)
                compressible_at = (mach, flight.flow(condition)[0] / mach) if mach > 0 else None
            steady = nonlinear_strip_model(steady_strips, compressible_at, downwash)
        else:
            vlm = aero.vlm
            if len(surfaces) == 1:
                with aero_input("vlm"):
                    provider = make_operator(model, aero.member, "vlm", chord, ref,
                                             mirror_plane=aero.mirror_plane, **vlm.operator_options())
            else:
                provider, _, _ = self._surfaces_operator(model, aero, surfaces, "vlm", vlm)
            airfoil = None
            if flight.vlm_airfoil_corrections:
                incompressible = [make_operator(model, member, "strip", c, r, **strip_options(
                    strip, flight, condition, compressible=False).operator_options())
                    for member, c, r, strip, _, table in surfaces]
                airfoil = incompressible[0] if len(surfaces) == 1 else JoinedStrips(incompressible)
                control_section_data(airfoil, controls, gains, strips, flight, condition, compressible=False)
            cd0 = np.concatenate([np.full(len(model.members[m].elements), strip.cd0)
                                  for m, _, _, strip, _, _ in surfaces])
            steady = nonlinear_vlm_model(model, lifting,
                                         chord if len(surfaces) == 1 else [c for _, c, *_ in surfaces],
                                         ref if len(surfaces) == 1 else [r for _, _, r, *_ in surfaces],
                                         n_chordwise=vlm.n_chordwise, mirror_plane=aero.mirror_plane,
                                         cd0=aero.strip.cd0 if len(surfaces) == 1 else cd0,
                                         controls=[(c.hinge_chord, gains[c.name]) for c in controls
                                                   if c.name in gains],
                                         wake_length_chords=vlm.steady_wake_length_chords,
                                         chord_spacing=vlm.chord_spacing, airfoil=airfoil,
                                         induced_drag=vlm.induced_drag, tip_inset=vlm.tip_inset,
                                         spanwise_subdivisions=vlm.spanwise_subdivisions)
        V, rho = flight.flow(condition)
        strip_chords = np.concatenate([0.5 * (c[:-1] + c[1:]) for _, c, *_ in surfaces])
        # the reference length of flight-mode shares: the [aero] member's mean chord
        cp = AeroCoupling(model, lifting, FlowCondition(V, rho), provider, steady_model=steady,
                          chord=strip_chords, reference_length=float(np.mean(chord)))
        return FreeFlight(cp, flight.propulsors, flight_path_deg=condition.flight_path_deg,
                          gravity=flight.gravity, drags=flight.drag_points, controls=gains)

    def coupling_gains(self, gains, controls, model, members):
        """name -> (N,) gains over the strips of a coupling of `members` (in that order) from the
        per-member gains of control_gains (zero on the other members' strips), a following
        control's folded into its leader's (physics.controls.fold_followers)."""
        n = {m: len(model.members[m].elements) for m in members}
        member_of = {c.name: c.member for c in controls}
        return fold_followers({name: np.concatenate([gain if member_of[name] == m else np.zeros(n[m]) for m in members])
                               for name, gain in gains.items()}, controls)

    # ------------------------------------------------------------------ control surfaces
    def control_surfaces(self):
        """ControlSurface list of the case: the [controls.<name>] tables in their order or, in a
        free-flight case without them, the single [flight] flap as the control 'flap' (flap_range,
        default the whole [aero] member; flap_hinge_chord; [flight.trim] flap_deg, flap_bounds_deg)."""
        d = self.data
        if d["controls"]:
            return [ControlSurface(name, c["member"], tuple(c["s_range"]), c["kind"], c["hinge_chord"], c["gearing"],
                                   c["antisymmetric"], c["effectiveness"], c["cm_per_rad"],
                                   float(np.radians(c["deflection_deg"])),
                                   tuple(float(np.radians(x)) for x in c["bounds_deg"]), c["mirrored"],
                                   c.get("follows"))
                    for name, c in d["controls"].items()]
        flight, aero = d.get("flight"), d.get("aero")
        if not flight or not aero:
            return []
        t = flight["trim"]
        s_range = (0.0, np.inf) if flight["flap_range"] is None else tuple(flight["flap_range"])
        return [ControlSurface("flap", aero["member"], s_range, "flap", flight["flap_hinge_chord"],
                               deflection=float(np.radians(t["flap_deg"])),
                               bounds=tuple(float(np.radians(x)) for x in t["flap_bounds_deg"]))]

    def _control_field(self, name):
        """The case-file table of a control: controls.<name>, or [flight] for the single flap."""
        return f"controls.{name}" if self.data["controls"] else "flight"

    def lifting_members(self):
        """Members carrying aerodynamic strips: the [aero] member and those of [aero.surfaces]."""
        if not self.has_aero:
            return []
        aero = self.data["aero"]
        return [aero["member"]] + [t["member"] for t in (aero.get("surfaces") or {}).values()]

    def _gains(self, axes, controls=None):
        """name -> (N,) strip gains of the controls (default: all of the case's) on member axes
        (AxisDiscretisation per member): strip centres at the element midpoints, the symmetry plane
        through the [root] point."""
        root = axes[self.root_member]
        y_plane = float(np.interp(self.data["root"]["s"], root.s, root.r_G[:, 1]))
        gains = {}
        for c in self.control_surfaces() if controls is None else controls:
            axis = axes[c.member]
            gains[c.name] = strip_gains(c, 0.5 * (axis.s[:-1] + axis.s[1:]), 0.5 * (axis.r_G[:-1] + axis.r_G[1:]),
                                        y_plane, self._control_field(c.name))
        return gains

    def control_gains(self, model):
        """name -> (N,) surface deflection per unit control deflection of each strip of its member in
        a built model (its mesh: refined models too), physics.controls.strip_gains."""
        return self._gains({name: h.axis for name, h in model.members.items()})

    def half_model_field(self):
        """The field that makes the case a half model ('root.symmetric_half' or "aero.mirror_plane
        'xz'"), or None for a full-span case: such a model has no antisymmetric motion."""
        root, aero = self.data["root"], self.data.get("aero")
        if root["type"] == "free_body" and bool(root.get("symmetric_half")):
            return "root.symmetric_half"
        if aero and aero["mirror_plane"] == "xz":
            return "aero.mirror_plane 'xz'"
        return None

    def check_antisymmetric_controls(self):
        """InputError naming controls.<name>.antisymmetric when this case is a half model
        (half_model_field) with an antisymmetric control: a half model has no antisymmetric motion.
        Checked where the controls are flown (flight_spec: the free-flight analyses' checks when the
        case is read, on case.for_analysis, which with the analysis' `full_span = true` is the
        mirrored full-span aircraft), so a half case may hold ailerons for its full-span analyses."""
        half = self.half_model_field()
        if not half:
            return
        for c in self.control_surfaces():
            if c.antisymmetric:
                raise InputError(f"{self._control_field(c.name)}.antisymmetric", f"a half model ({half}) has no "
                                 "antisymmetric motion: an antisymmetric control needs a full-span model (the "
                                 "analysis' full_span = true or [root] full_span = true)")

    def check_half_model_surfaces(self):
        """In a half model (half_model_field) no lifting surface lies in the symmetry plane (a fin
        on the plane: its mirror image is itself, and the half model's loads would be those of two
        fins and its sideslip none): InputError naming the surface's member field."""
        half = self.half_model_field()
        if not half or not self.has_aero:
            return
        axes = self.member_axes()
        root = axes[self.root_member]
        y_plane = float(np.interp(self.data["root"]["s"], root.s, root.r_G[:, 1]))
        aero = self.data["aero"]
        tables = [("aero.member", aero["member"])] + [(f"aero.surfaces.{name}.member", t["member"])
                                                        for name, t in aero["surfaces"].items()]
        for where, member in tables:
            r = axes[member].r_G
            if np.all(np.abs(r[:, 1] - y_plane) <= 1e-6 * max(float(axes[member].s[-1]), 1.0)):
                raise InputError(where, f"member {member!r} lies in the symmetry plane y_G = {y_plane:g} m of a half "
                                 f"model ({half}): a fin cannot be represented there; model the full span")

    def check_controls(self):
        """Each control surface on a lifting member, its s_range within the member and covering a
        strip centre, antisymmetric ones with mirror-image strips, no strip carrying two controls.
        On a half model (half_model_field) the antisymmetric ones are checked on the full-span
        aircraft mirrored from it (for_analysis), and refused where the half model flies them
        (check_antisymmetric_controls)."""
        controls = self.control_surfaces()
        if not controls:
            return
        if self.data["controls"] and not self.has_aero:
            raise InputError("controls", "control surfaces need an [aero] table (the lifting member)")
        axes = self.member_axes()
        lifting = self.lifting_members()
        half = self.half_model_field()
        for c in controls:
            table = self._control_field(c.name)
            where = f"{table}.s_range" if self.data["controls"] else "flight.flap_range"
            if c.member not in lifting:
                raise InputError(f"{table}.member", f"{c.member!r} is not a lifting member; lifting members: "
                                 f"{', '.join(lifting)}")
            s = axes[c.member].s
            lo, hi = c.s_range
            for value in (lo, hi):
                if np.isfinite(value) and not value <= s[-1] * (1 + 1e-9):
                    raise InputError(where, f"arc length {value:g} m is beyond the end of member {c.member!r} "
                                     f"(length {s[-1]:g} m)")
            s_mid = 0.5 * (s[:-1] + s[1:])
            if not np.any((s_mid >= lo) & (s_mid <= hi)):
                nearest = s_mid[np.argmin(np.abs(s_mid - 0.5 * (lo + hi)))]
                raise InputError(where, f"[{lo:g}, {hi:g}] m contains no strip centre of {c.member!r} (the nearest "
                                 f"is at {nearest:.6g} m)")
        if half:    # the half model's strips have no mirror images: its antisymmetric controls fly mirrored
            controls = [c for c in controls if not c.antisymmetric]
        gains = self._gains(axes, controls)
        for member in {c.member for c in controls}:
            check_overlap({c.name: gains[c.name] for c in controls if c.member == member}, "controls")


def control_section_data(provider, controls, gains, strip, flight, condition, compressible=True):
    """Put each control's own strip-theory flap derivatives (effectiveness, cm_per_rad; None keeps
    the strip settings' values) on its strips of a strip provider of make_operator (or
    JoinedStrips), with the compressibility of strip_options. strip: the StripSettings of the
    strips, or member -> StripSettings of each lifting surface's; gains: name -> (N,) over the
    provider's strips."""
    theory = provider.model
    for c in controls:
        if c.effectiveness is None and c.cm_per_rad is None:
            continue
        own = strip[c.member] if isinstance(strip, dict) else strip
        local = strip_options(replace(own, flap_effectiveness=own.flap_effectiveness if c.effectiveness is None
                                      else c.effectiveness, flap_cm=own.flap_cm if c.cm_per_rad is None
                                      else c.cm_per_rad), flight, condition, compressible)
        on = gains[c.name] != 0.0
        theory.flap_effectiveness[on] = local.flap_effectiveness
        theory.flap_cm[on] = local.flap_cm


def section_polar(table):
    """SectionPolar of an [aero.section_polar] table (None without one; InputError naming the field)."""
    if table is None:
        return None
    where = "aero.section_polar"
    try:
        cl = np.asarray(table["cl"], dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}.cl", "must be a list of rows of numbers (one row per Reynolds number, all of "
                                        "the length of alpha_deg)") from None
    try:
        return SectionPolar(np.asarray(table["alpha_deg"], float), np.asarray(table["reynolds"], float), cl,
                            table["inviscid_lift_slope"], table["kinematic_viscosity"], table["source"])
    except AeroInputError as error:
        argument, _, message = str(error).partition(": ")
        raise InputError(f"aero.{argument}", message) from None


def _polar_kind(kind, aero, where):
    """('strip' | 'vlm', polar?) of a coupling kind, the polar kinds needing [aero.section_polar]."""
    base, _, suffix = kind.partition("_")
    if base not in ("strip", "vlm") or suffix not in ("", "polar"):
        raise InputError(where, f"unknown aerodynamic model {kind!r}: 'strip', 'vlm', 'strip_polar' or 'vlm_polar'")
    if suffix and aero.section_polar is None:
        raise InputError(where, f"the model {kind!r} needs an [aero.section_polar] table (the viscous section lift)")
    return base, bool(suffix)


def strip_options(strip: StripSettings, flight: FlightSpec, condition: FlightCondition, compressible=True):
    """StripSettings at a flight condition: with compressibility 'prandtl_glauert' the circulatory
    lift slope, cm0 and flap cm are scaled by 1/sqrt(1 - M^2) (the flap lift follows the lift
    slope: flap_effectiveness is relative to it). compressible=False: the incompressible data
    (the VLM's section corrections: the lattice is incompressible)."""
    if strip.compressibility != "prandtl_glauert" or not compressible:
        return strip
    M = flight.mach(condition)
    if M >= 1.0:
        raise InputError(f"flight.conditions.{condition.name}.mach",
                         f"Prandtl-Glauert needs a subsonic Mach number, got {M:.3f}")
    f = prandtl_glauert_factor(M)
    return replace(strip, lift_slope=strip.lift_slope * f, cm0=strip.cm0 * f, flap_cm=strip.flap_cm * f)
