"""Full-span aircraft from a symmetric half model (build layer: reads the validated case data).

A half model ([root] symmetric_half = true, [aero] mirror_plane = 'xz') holds one lifting member
from the symmetry plane (the xz plane of G, y_G = 0) to the right tip; items on the plane (s = 0)
enter with half their value. `full_span_data` mirrors it into one member from the left tip
through the plane to the right tip, the free body at the middle node, and every item of the right
half copied onto the left half; an item at the plane node and its mirror image both sit at the
middle node (a mass or thrust share of half the full value there gives the full value).

Mirror image M = diag(1, -1, 1) in G (a reflection, det -1). The left half is traversed from its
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
twist (nose up about x_S) keeps its sign. Items at the plane node are converted through G between
the half model's root frame and the full member's middle-node frame (a kinked centre has a
bisector frame there). A lateral force, a roll or yaw moment or a lateral thrust at the plane, a
sideslip or lateral gravity is an antisymmetric input a half model cannot represent
(check_symmetric_half: InputError naming the field)."""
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
#: suffix of the load names of the mirrored (left) half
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


def full_span_data(data):
    """Validated case data of the full-span aircraft mirrored from the validated data of a half
    model (module docstring); the member keeps its name, the left half's sections are the
    mirrored ones (names + MIRRORED, Case.sections adds them), the left copies of loads are named
    + LEFT (and added to every analysis that names the load)."""
    root = data["root"]
    if root["type"] != "free_body" or not root.get("symmetric_half"):
        raise InputError("root.full_span", "mirrors a symmetric half model: needs root type 'free_body' with "
                                           "symmetric_half = true")
    aero = data.get("aero")
    if aero and aero["mirror_plane"] != "xz":
        raise InputError("aero.mirror_plane", "a half model mirrored to full span must have mirror_plane 'xz'")
    member = root["member"]
    if len(data["members"]) != 1:
        raise InputError("root.full_span", "mirrors a half model of one member (the lifting member from the "
                                           "symmetry plane to the tip)")
    if root["s"] != 0.0:
        raise InputError("root.s", "a half model mirrored to full span has its body at the member start (s = 0), "
                                   "on the symmetry plane")
    if aero and aero["member"] != member:
        raise InputError("aero.member", f"must be the body's member {member!r} for full-span mirroring")
    m = data["members"][member]
    for i, seg in enumerate(m["segments"]):
        if seg["type"] != "straight":
            raise InputError(f"members.{member}.segments[{i}].type", "full-span mirroring supports straight "
                                                                      "segments only")
    chord_dir = np.asarray(m["chord_direction_G"], float)
    if abs(chord_dir[1]) > 1e-12 * np.linalg.norm(chord_dir):
        raise InputError(f"members.{member}.chord_direction_G", "full-span mirroring needs a chord direction in "
                                                                "the symmetry plane (y_G = 0)")
    check_symmetric_half(data)
    half = _half_axis(m, member)
    L = float(half.s[-1])
    C0 = half.C_GS[0]
    M, D = MIRROR_G, POLAR_S
    out = copy.deepcopy(data)

    # ---- member: left tip -> plane -> right tip
    left = [dict(seg, direction_G=list(-M @ np.asarray(seg["direction_G"], float)),
                 twist_deg=list(seg["twist_deg"])[::-1], section=seg["section"] + MIRRORED)
            for seg in reversed(m["segments"])]
    full_m = dict(m, start_G=list(M @ half.r_G[-1]), segments=left + [dict(seg) for seg in m["segments"]])
    out["members"] = {member: full_m}
    full = _half_axis(full_m, member)
    n_left = sum(seg["elements"] for seg in m["segments"])
    C_mid = full.C_GS[n_left]
    assert abs(full.s[n_left] - L) <= 1e-9 * L

    def plane(s):
        return abs(s) <= 1e-9 * L

    def to_mid(v_G):
        return list(C_mid.T @ v_G)

    # ---- body: it and its mirror image (in the plane: check_symmetric_half), no symmetry constraints
    J = np.asarray(root["inertia_G"], float)
    out["root"] = dict(root, s=L, mass=2.0 * root["mass"], inertia_G=(J + M @ J @ M).tolist(),
                       symmetric_half=False, full_span=True)

    def pair(offset_S):
        """Offsets in the middle node's frame of an item at the plane node and of its mirror image."""
        o = C0 @ np.asarray(offset_S, float)
        return to_mid(o), to_mid(M @ o)

    # ---- point masses (the left copy is named + LEFT: overrides and sweeps of the name act on both);
    # an item at the plane node and its mirror image both sit at the middle node
    masses = []
    for p in data["point_masses"]:
        J = np.zeros((3, 3)) if p["inertia_S"] is None else np.asarray(p["inertia_S"], float)
        if plane(p["s"]):
            J_G = C0 @ J @ C0.T
            (o_right, o_left), J_mid = pair(p["offset_S"]), (C_mid.T @ J_G @ C_mid, C_mid.T @ M @ J_G @ M @ C_mid)
            left = dict(p, name=p["name"] + LEFT, s=L, offset_S=o_left, inertia_S=None)
            right = dict(p, s=L, offset_S=o_right, inertia_S=None)
            if p["inertia_S"] is not None:
                right["inertia_S"], left["inertia_S"] = J_mid[0].tolist(), J_mid[1].tolist()
            masses += [left, right]
            continue
        masses.append(dict(p, name=p["name"] + LEFT, s=L - p["s"], offset_S=list(D @ np.asarray(p["offset_S"], float)),
                           inertia_S=None if p["inertia_S"] is None else (D @ J @ D).tolist()))
        masses.append(dict(p, s=L + p["s"]))
    out["point_masses"] = masses

    # ---- loads (a load at the plane node is checked symmetric: its image adds the same)
    loads, left_names = {}, {}
    for name, load in data["loads"].items():
        follower = load["force_S"] is not None or load["moment_S"] is not None
        frame = "S" if follower else "G"
        if plane(load["s"]):
            force, moment, offset, _ = _plane_load(load, C0, f"loads.{name}")
            right = dict(load, s=L, offset_S=to_mid(offset))
            left = dict(load, s=L, offset_S=to_mid(M @ offset))
            for k, v, image in (("force", force, M @ force), ("moment", moment, -M @ moment)):
                if load[f"{k}_{frame}"] is not None:
                    right[f"{k}_{frame}"] = to_mid(v) if follower else list(v)
                    left[f"{k}_{frame}"] = to_mid(image) if follower else list(image)
        else:
            mirror_force, mirror_moment = (D, AXIAL_S) if follower else (M, -M)
            left = dict(load, s=L - load["s"], offset_S=list(D @ np.asarray(load["offset_S"], float)))
            for k, T in (("force", mirror_force), ("moment", mirror_moment)):
                key = f"{k}_{frame}"
                if load[key] is not None:
                    left[key] = list(T @ np.asarray(load[key], float))
            right = dict(load, s=L + load["s"])
        loads[name] = right
        loads[name + LEFT] = left
        left_names[name] = name + LEFT
    out["loads"] = loads

    # ---- analyses: left loads beside their right ones
    for settings in out["analyses"].values():
        if isinstance(settings.get("loads"), dict):
            settings["loads"] = {**settings["loads"], **{left_names[k]: v for k, v in settings["loads"].items()
                                                         if k in left_names}}

    # ---- aerodynamics: one lattice tip to tip, no mirror plane
    if aero:
        a = out["aero"]
        a["mirror_plane"] = "none"
        for key in ("chord_table", "reference_axis_table"):
            if aero[key] is not None:
                t = np.asarray(aero[key], float)
                t = t[t[:, 0] <= L * (1 + 1e-12)]
                rows = [[L - s, v] for s, v in t[::-1]] + [[L + s, v] for s, v in t]
                a[key] = [r for k, r in enumerate(rows) if k == 0 or r[0] > rows[k - 1][0] + 1e-12 * L]
    flight = data.get("flight")
    if flight:
        f = out["flight"]
        props = []
        for p in flight["propulsors"]:
            if plane(p["s"]):
                d = C0 @ np.asarray(p["direction_S"], float)       # in the plane (check_symmetric_half)
                o_right, o_left = pair(p["offset_S"])
                props += [dict(p, s=L, offset_S=o_left, direction_S=to_mid(M @ d)),
                          dict(p, s=L, offset_S=o_right, direction_S=to_mid(d))]
                continue
            props.append(dict(p, s=L - p["s"], offset_S=list(D @ np.asarray(p["offset_S"], float)),
                              direction_S=list(D @ np.asarray(p["direction_S"], float))))
            props.append(dict(p, s=L + p["s"]))
        f["propulsors"] = props
        drags = []
        for pd in flight["drag_points"]:
            if plane(pd["s"]):
                # one on each strip next to the node (the half model's on its root strip and the image
                # on the image strip): a strip carries its drag's moment about the strip point
                o_right, o_left = pair(pd["offset_S"])
                drags += [dict(pd, s=L, offset_S=o_left, strip_before_node=True), dict(pd, s=L, offset_S=o_right)]
                continue
            drags.append(dict(pd, s=L - pd["s"], offset_S=list(D @ np.asarray(pd["offset_S"], float)),
                              strip_before_node=True))
            drags.append(dict(pd, s=L + pd["s"]))
        f["drag_points"] = drags
    controls = dict(data.get("controls") or {})
    if flight and aero and not controls and flight["flap_range"] is not None:
        # the single flap as the control 'flap' (Case.control_surfaces), to mirror it like the others
        t = flight["trim"]
        controls["flap"] = {"member": aero["member"], "s_range": list(flight["flap_range"]), "kind": "flap",
                            "hinge_chord": flight["flap_hinge_chord"], "gearing": 1.0, "antisymmetric": False,
                            "mirrored": False, "effectiveness": None, "cm_per_rad": None,
                            "deflection_deg": t["flap_deg"], "bounds_deg": list(t["flap_bounds_deg"])}
        out["flight"]["flap_range"] = None
    mirrored_controls = {}
    for name, c in controls.items():
        lo, hi = c["s_range"]
        # the right-hand range on the full span; one from the plane covers both halves at once
        across = plane(lo)
        mirrored_controls[name] = dict(c, s_range=[L - hi, L + hi] if across else [L + lo, L + hi],
                                       mirrored=not across)
    if controls:
        out["controls"] = mirrored_controls
    return out
