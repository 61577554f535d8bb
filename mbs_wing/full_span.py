"""Full-span aircraft from a symmetric half model (build layer: reads the validated case data).

A half model ([root] symmetric_half = true, [aero] mirror_plane = 'xz') holds its members on the
right of the symmetry plane (the xz plane of G, y_G = 0), the body at the start (s = 0) of the
[root] member, on the plane; items on the plane enter with half their value. `full_span_data`
keeps every member as it is (the right half) and adds each one's mirror image as a member of its
own (name + LEFT), built from its tip inward and joined rigidly by its end point where the
original's start is joined: the [root] member's image to its plane node (the body node). Each
half keeps its own section frames up to the plane, so a kink there (a swept centre) stays as sharp
as in the half model. Every item of a member is copied onto its image; an item at the plane node
and its image both sit on the plane (a mass or thrust share of half the full value there gives
the full value).

Mirror image M = diag(1, -1, 1) in G (a reflection, det -1). A left member is traversed from its
tip toward the plane, so its axis tangent is -M t of the right half's t; its chord keeps pointing
to the leading edge (M y_S) and z_S = x_S x y_S becomes M z_S (up stays up). Left and right section
frames are related by

    C_GS(left) = M C_GS(right) D,     D = diag(-1, 1, 1)  (a proper rotation: det M det D = 1).

So in section components a polar vector v (offset, force, thrust direction) of the right half is D v
on the left, an axial vector w (moment) is -D w = diag(1, -1, -1) w. The beam strains follow from
Gamma = C^T r' - e1 and K = C^T C' with the arc length running the other way (d/ds -> -d/ds):

    Gamma(left) = diag(1, -1, -1) Gamma(right),   kappa(left) = D kappa(right),

so the generalised strains [axial, shear y, shear z, twist, flatwise, chordwise curvature] map by
T = diag(1, -1, -1, -1, 1, 1); the section stiffness and damping of the left half are T K T (the
bend-twist, extension-twist and extension-shear couplings change sign, the diagonal does not), its
inertia D J D (the products J_xy, J_xz change sign), its centre of mass [y_S, z_S] is unchanged. A
twist (nose up about x_S) keeps its sign. The same maps hold at the plane node: the left member's
end frame there is M C0 D of the right member's start frame C0. A lateral force, a roll or yaw
moment or a lateral thrust at the plane, a sideslip or lateral gravity is an antisymmetric input a
half model cannot represent (check_symmetric_half: InputError naming the field)."""
import copy

import numpy as np

from .errors import InputError
from .physics.geometry import StraightSegment, discretise_axis

MIRROR_G = np.diag([1.0, -1.0, 1.0])
#: polar vectors in section components, right half -> left half
POLAR_S = np.diag([-1.0, 1.0, 1.0])
#: axial vectors (moments) in section components
AXIAL_S = np.diag([1.0, -1.0, -1.0])
#: generalised strains / section forces [axial, shear y, shear z, twist, flatwise, chordwise]
STRAIN_T = np.diag([1.0, -1.0, -1.0, -1.0, 1.0, 1.0])
#: suffix of the section names of the mirrored (left) half
MIRRORED = "~mirrored"
#: suffix of the names of the mirrored (left) half's members, surfaces, controls, loads and point masses
LEFT = "~left"


def mirrored_section(section):
    """The Section of the left half of a section of the right half (module docstring)."""
    from dataclasses import replace
    T, D = STRAIN_T, POLAR_S
    return replace(section, stiffness=T @ section.stiffness @ T, damping=T @ section.damping @ T,
                   inertia=D @ section.inertia @ D, name=section.name + MIRRORED)


def _tolerance(length):
    return 1e-4 * max(length, 1.0)


def _on_plane(vector_G, where, tol, what):
    v = np.array(vector_G, float)
    if abs(v[1]) > tol:
        raise InputError(where, f"{what} of a half model must lie in its symmetry plane (y_G = 0), got y_G = "
                                f"{v[1]:.6g}: an antisymmetric input the half model cannot represent")
    v[1] = 0.0
    return v


def check_symmetric_half(data):
    """A half model (symmetric_half) has no antisymmetric input (InputError naming the field): the
    member root, the body's centre of mass and the flow in the symmetry plane, no lateral gravity,
    and on the plane no lateral force, no roll or yaw moment, no lateral thrust (their mirror
    images would cancel them). An offset mass or drag point at the plane node is half of a
    mirrored pair (the pair is what the half model represents)."""
    root = data["root"]
    if root["type"] != "free_body" or not root.get("symmetric_half"):
        return
    member = root["member"]
    m = data["members"].get(member)
    if m is None or any(seg["type"] != "straight" for seg in m["segments"]):
        return      # arcs: the plane checks below need the straight-segment frames
    axis = _half_axis(m, member)
    tol = _tolerance(axis.s[-1])
    C0 = axis.C_GS[0]
    _on_plane(m["start_G"], f"members.{member}.start_G", tol, "the member root")
    _on_plane(root["cg_G"], "root.cg_G", tol, "the body centre of mass")
    J = np.asarray(root["inertia_G"], float)
    if abs(J[0, 1]) > 1e-9 * np.abs(J).max() or abs(J[1, 2]) > 1e-9 * np.abs(J).max():
        raise InputError("root.inertia_G", "the products of inertia J_xy, J_yz of a half model's body must be zero "
                                           "(an antisymmetric input the half model cannot represent)")
    g = data.get("environment", {}).get("gravity_G")
    if g is not None:
        _on_plane(g, "environment.gravity_G", 1e-12, "gravity")
    if data.get("aero"):
        _on_plane(data["aero"]["flow_direction_G"], "aero.flow_direction_G", 1e-12, "the flow direction (sideslip)")

    def plane(s):
        return abs(s) <= 1e-9 * axis.s[-1]

    for name, load in data["loads"].items():
        if plane(load["s"]):
            _plane_load(load, C0, f"loads.{name}")
    flight = data.get("flight") or {}
    for i, p in enumerate(flight.get("propulsors", [])):
        if plane(p["s"]):
            d = C0 @ np.asarray(p["direction_S"], float)
            _on_plane(d / np.linalg.norm(d), f"flight.propulsors[{i}].direction_S", 1e-6, "a thrust direction")

def _plane_load(load, C0, where):
    """(force_G, moment_G, offset_G, follower) of a load on the plane, checked symmetric."""
    offset = C0 @ np.asarray(load["offset_S"], float)
    follower = load["force_S"] is not None or load["moment_S"] is not None
    frame = "S" if follower else "G"
    out = []
    for k, axial in (("force", False), ("moment", True)):
        v = np.zeros(3) if load[f"{k}_{frame}"] is None else np.asarray(load[f"{k}_{frame}"], float)
        v_G = C0 @ v if follower else v
        scale = max(np.abs(v_G).max(), 1e-300)
        # a symmetric force has no y component, a symmetric moment only a y component
        bad = np.abs(v_G[[0, 2]]).max() if axial else abs(v_G[1])
        if bad > 1e-9 * scale:
            raise InputError(f"{where}.{k}_{frame}", f"a {k} of a half model on its symmetry plane must be "
                             f"{'about y_G only' if axial else 'in the plane (y_G = 0)'}: an antisymmetric input "
                             "the half model cannot represent")
        out.append(v_G)
    return out[0], out[1], offset, follower


def _half_axis(m, member):
    segments = [StraightSegment(seg["length"], tuple(seg["direction_G"]), seg["elements"], seg["section"],
                                tuple(seg["twist_deg"])) for seg in m["segments"]]
    return discretise_axis(m["start_G"], segments, m["chord_direction_G"], name=f"members.{member}")


def _mirrored_table(table, length):
    """[[s, value], ...] along a left member (from its tip) of a table along the right one."""
    return None if table is None else [[length - s, v] for s, v in reversed(table)]


def _image_s(item, lengths):
    """Arc length on the left member of the mirror image of an item at s on a right member."""
    return lengths[item["member"]] - item["s"]


def full_span_data(data):
    """Validated case data of the full-span aircraft mirrored from the validated data of a half
    model (module docstring): the half model's members as they are, each with its mirror image
    (name + LEFT, sections + MIRRORED: Case.sections adds them) joined at its end, and every item
    of a member copied onto its image: point masses, loads (+ LEFT, added to every analysis that
    names the load), propulsors, drag points, lifting surfaces ([aero.surfaces.<name> + LEFT]) and
    controls (<name> + LEFT, following <name>; an antisymmetric one with the opposite gearing)."""
    root = data["root"]
    if root["type"] != "free_body" or not root.get("symmetric_half"):
        raise InputError("root.full_span", "mirrors a symmetric half model: needs root type 'free_body' with "
                                           "symmetric_half = true")
    aero = data.get("aero")
    if aero and aero["mirror_plane"] != "xz":
        raise InputError("aero.mirror_plane", "a half model mirrored to full span must have mirror_plane 'xz'")
    member = root["member"]
    if root["s"] != 0.0:
        raise InputError("root.s", "a half model mirrored to full span has its body at the member start (s = 0), "
                                   "on the symmetry plane")
    if aero and aero["member"] != member:
        raise InputError("aero.member", f"must be the body's member {member!r} for full-span mirroring")
    axes = {}
    for name, m in data["members"].items():
        for i, seg in enumerate(m["segments"]):
            if seg["type"] != "straight":
                raise InputError(f"members.{name}.segments[{i}].type", "full-span mirroring supports straight "
                                                                       "segments only")
        chord_dir = np.asarray(m["chord_direction_G"], float)
        if abs(chord_dir[1]) > 1e-12 * np.linalg.norm(chord_dir):
            raise InputError(f"members.{name}.chord_direction_G", "full-span mirroring needs a chord direction in "
                                                                  "the symmetry plane (y_G = 0)")
        axes[name] = _half_axis(m, name)
        if np.all(np.abs(axes[name].r_G[:, 1]) <= _tolerance(axes[name].s[-1])):
            raise InputError(f"members.{name}", "lies in the symmetry plane: its mirror image is itself (a fuselage "
                             "or fin of a half model); model the full span")
    for name, t in ((aero or {}).get("surfaces") or {}).items():
        if t["downwash_gradient"]:
            raise InputError(f"aero.surfaces.{name}.downwash_gradient", "a half model mirrored to full span takes "
                             "no downwash gradient (the downwash would follow the right half wing alone)")
    check_symmetric_half(data)
    lengths = {name: float(axis.s[-1]) for name, axis in axes.items()}
    M, D = MIRROR_G, POLAR_S
    out = copy.deepcopy(data)

    # ---- members: each and its mirror image, from the image's tip inward to where the original starts
    members = {}
    for name, m in data["members"].items():
        members[name] = copy.deepcopy(m)
    for name, m in data["members"].items():
        parent = m["attach"]
        if name == member:
            attach = {"to": member, "s": 0.0}                   # the plane node, the body's
        elif parent["to"] in ("body", "ground"):
            attach = dict(parent)
        else:
            attach = dict(parent, to=parent["to"] + LEFT, s=lengths[parent["to"]] - parent["s"])
        left = [dict(seg, direction_G=list(-M @ np.asarray(seg["direction_G"], float)),
                     twist_deg=list(seg["twist_deg"])[::-1], section=seg["section"] + MIRRORED)
                for seg in reversed(m["segments"])]
        members[name + LEFT] = dict(copy.deepcopy(m), start_G=list(M @ axes[name].r_G[-1]), segments=left,
                                    attach=dict(attach, end=True))
    out["members"] = members

    # ---- body: it and its mirror image (in the plane: check_symmetric_half), no symmetry constraints
    J = np.asarray(root["inertia_G"], float)
    out["root"] = dict(root, mass=2.0 * root["mass"], inertia_G=(J + M @ J @ M).tolist(), symmetric_half=False,
                       full_span=True)

    def image(item, **extra):
        """The left copy of an item at (member, s) with an offset_S."""
        return dict(item, member=item["member"] + LEFT, s=_image_s(item, lengths),
                    offset_S=list(D @ np.asarray(item["offset_S"], float)), **extra)

    # ---- point masses (the left copy is named + LEFT: overrides and sweeps of the name act on both)
    masses = []
    for p in data["point_masses"]:
        J = None if p["inertia_S"] is None else (D @ np.asarray(p["inertia_S"], float) @ D).tolist()
        masses += [dict(p), image(p, name=p["name"] + LEFT, inertia_S=J)]
    out["point_masses"] = masses

    # ---- loads (a load at the plane node is symmetric, check_symmetric_half: its image adds the same)
    loads, left_names = {}, {}
    for name, load in data["loads"].items():
        follower = load["force_S"] is not None or load["moment_S"] is not None
        frame = "S" if follower else "G"
        left = image(load)
        for k, T in (("force", D if follower else M), ("moment", AXIAL_S if follower else -M)):
            key = f"{k}_{frame}"
            if load[key] is not None:
                left[key] = list(T @ np.asarray(load[key], float))
        loads[name] = dict(load)
        loads[name + LEFT] = left
        left_names[name] = name + LEFT
    out["loads"] = loads
    for settings in out["analyses"].values():
        if isinstance(settings.get("loads"), dict):
            settings["loads"] = {**settings["loads"], **{left_names[k]: v for k, v in settings["loads"].items()
                                                         if k in left_names}}

    # ---- aerodynamics: the images as further surfaces, one lattice without a mirror plane
    if aero:
        a = out["aero"]
        a["mirror_plane"] = "none"
        surfaces = dict(aero["surfaces"])
        images = {f"{member}{LEFT}": {"member": member + LEFT, "chord": aero["chord"],
                                      "reference_axis_chord": aero["reference_axis_chord"],
                                      "chord_table": _mirrored_table(aero["chord_table"], lengths[member]),
                                      "reference_axis_table": _mirrored_table(aero["reference_axis_table"],
                                                                              lengths[member]),
                                      "strip": None, "downwash_gradient": 0.0}}
        for name, t in surfaces.items():
            L = lengths[t["member"]]
            images[name + LEFT] = dict(t, member=t["member"] + LEFT, chord_table=_mirrored_table(t["chord_table"], L),
                                       reference_axis_table=_mirrored_table(t["reference_axis_table"], L))
        a["surfaces"] = {**surfaces, **images}
    flight = data.get("flight")
    if flight:
        f = out["flight"]
        f["propulsors"] = [q for p in flight["propulsors"]
                           for q in (dict(p), image(p, direction_S=list(D @ np.asarray(p["direction_S"], float))))]
        # the image of a drag point sits on the image of its strip (the one toward the left member's tip)
        f["drag_points"] = [q for p in flight["drag_points"]
                            for q in (dict(p), image(p, strip_before_node=not p.get("strip_before_node", False)))]

    # ---- controls: each and its image following it (antisymmetric: the image deflects opposite)
    controls = dict(data.get("controls") or {})
    if flight and aero and not controls:
        # the single flap as the control 'flap' (Case.control_surfaces), to mirror it like the others
        t = flight["trim"]
        s_range = [0.0, lengths[member]] if flight["flap_range"] is None else list(flight["flap_range"])
        controls["flap"] = {"member": aero["member"], "s_range": s_range, "kind": "flap",
                            "hinge_chord": flight["flap_hinge_chord"], "gearing": 1.0, "antisymmetric": False,
                            "mirrored": False, "effectiveness": None, "cm_per_rad": None, "follows": None,
                            "deflection_deg": t["flap_deg"], "bounds_deg": list(t["flap_bounds_deg"])}
        out["flight"]["flap_range"] = None
    mirrored_controls = {}
    for name, c in controls.items():
        lo, hi = c["s_range"]
        leader = c.get("follows") or name
        sign = -1.0 if controls[leader]["antisymmetric"] else 1.0
        mirrored_controls[name] = dict(c, antisymmetric=False, mirrored=False)
        # the leader's strip data (effectiveness, cm_per_rad) act on the image's strips too
        # (fold_followers: a follower's strips are its leader's)
        mirrored_controls[name + LEFT] = dict(c, member=c["member"] + LEFT, s_range=[lengths[c["member"]] - hi,
                                              lengths[c["member"]] - lo], gearing=sign * c["gearing"],
                                              antisymmetric=False, mirrored=False, follows=leader,
                                              effectiveness=None, cm_per_rad=None)
    if controls:
        out["controls"] = mirrored_controls
    return out
