"""The geometry the aerodynamics is built on, and its kinematics: the strips of the lifting
members on a given state of their model (StripGeometry: frames, air velocities, the strip inputs
u = [w_ref, w_slope] and their Jacobians), the span stations (section frames) of a member for a
lattice (MemberGeometry), how far two such geometries lie apart, and whether a deformed one
still gives a valid lattice.

Strips. Every beam element of a lifting member is one strip; its point is the element midpoint on
the reference axis and its frame the deformed section frame there (n = z_S the section normal,
c = -y_S the chord direction from leading to trailing edge, e_p = n x c the nose-up pitch axis).
In a flow (FlowCondition: onset velocity V, optional gust field) the strip inputs are
    w_ref_j   = (V_air(r_j) - v_j) . n_j      normalwash at the reference axis, m/s
    w_slope_j = omega_j . e_p_j               chordwise normalwash gradient (pitch rate), 1/s
so that w(xi) = w_ref + xi w_slope at xi aft of the reference axis. The flow is an argument of
every function here, never state.

A lattice's panel corners are linear interpolations of the stations' leading- and trailing-edge
points (aero.lattice), so the largest panel-corner displacement between two geometries is the
largest leading- or trailing-edge displacement of a station; it is measured in mean chords.
"""
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import exudyn as exu

from aero.interface import SectionFrames

from ..errors import InputError, SolverError

OVT = exu.OutputVariableType
CFG = exu.ConfigurationType
GEOMETRIES = ("reference", "deformed")


class LatticeFoldError(SolverError):
    """The deformed wing folds the lattice (panels crossing or turned over): no valid aerodynamic
    geometry exists at this state."""


@dataclass(frozen=True)
class GeometryRule:
    """Which geometry the aerodynamic operator is built on. geometry: 'reference' (the undeformed
    member, once) or 'deformed' (the member's current shape, rebuilt when a static solution, trim
    or linearisation point has moved by more than `tolerance` from the shape the operator was built
    on); tolerance: largest panel-corner displacement in mean chords (> 0); time_tolerance: the
    same for the rebuilds during time runs (lattice_tracking), mean chords (> 0)."""

    geometry: str = "deformed"
    tolerance: float = 0.01
    time_tolerance: float = 0.02

    def validate(self, where="aero.vlm"):
        if self.geometry not in GEOMETRIES:
            raise InputError(f"{where}.geometry", f"must be one of {', '.join(GEOMETRIES)}, got {self.geometry!r}")
        if not (np.isfinite(self.tolerance) and self.tolerance > 0):
            raise InputError(f"{where}.geometry_tolerance", f"must be > 0, got {self.tolerance!r}")
        if not (np.isfinite(self.time_tolerance) and self.time_tolerance > 0):
            raise InputError(f"{where}.time_domain_tolerance", f"must be > 0, got {self.time_tolerance!r}")


def cross(a, b):
    """Row-wise cross product of (..., 3) arrays (np.cross's axis handling costs more than the
    product for the few strips of a time step)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def remember(cache, key, value, size=4):
    """Keep value in a small dict cache of the last `size` keys (time integrators alternate
    between the start and end states of a step)."""
    if len(cache) >= size:
        del cache[next(iter(cache))]
    cache[key] = value


@dataclass
class StripFrames:
    """Deformed strip state at the element midpoints: r_G (N, 3), C_GS (N, 3, 3), v_G (N, 3),
    omega_G (N, 3)."""

    r_G: np.ndarray
    C_GS: np.ndarray
    v_G: np.ndarray
    omega_G: np.ndarray

    @property
    def normal_G(self):
        return self.C_GS[:, :, 2]

    @property
    def chord_G(self):
        return -self.C_GS[:, :, 1]

    @cached_property
    def pitch_axis_G(self):
        return cross(self.normal_G, self.chord_G)


@dataclass
class StripPoints:
    """Points with unit vectors fixed in the section frames of strips (gust points and their
    normals move with the deformed wing): strip (P,) the strip of each point, r_S (P, 3) its
    position from the strip point and n_S (P, 3) its vector, both in the strip's section frame."""

    strip: np.ndarray
    r_S: np.ndarray
    n_S: np.ndarray

    @classmethod
    def placed(cls, strip, r_G, n_G, frames: StripFrames):
        """Points at r_G (P, 3) with vectors n_G (P, 3), G, fixed to the strips `strip` (P,) of
        `frames` (the shape they were placed on)."""
        strip = np.asarray(strip, int)
        C = frames.C_GS[strip]
        return cls(strip, np.einsum("pji,pj->pi", C, r_G - frames.r_G[strip]), np.einsum("pji,pj->pi", C, n_G))

    @classmethod
    def along_chords(cls, offsets):
        """Points on the chord lines, offsets (n, N) aft of each strip's point (m), with the section
        normals: point k = i N + j is offset i of strip j."""
        n, N = offsets.shape
        r_S = np.zeros((n * N, 3))
        r_S[:, 1] = -offsets.ravel()   # the chord direction is -y_S
        n_S = np.zeros((n * N, 3))
        n_S[:, 2] = 1.0
        return cls(np.tile(np.arange(N), n), r_S, n_S)

    def on(self, frames: StripFrames):
        """(r_G (P, 3), n_G (P, 3)) of the points and vectors on the strips of `frames`."""
        C = frames.C_GS[self.strip]
        return frames.r_G[self.strip] + np.einsum("pij,pj->pi", C, self.r_S), np.einsum("pij,pj->pi", C, self.n_S)


def air_velocity(frames: StripFrames, flow, t=0.0):
    """(N, 3) air velocity at the strip points in `flow` (onset velocity plus its gust field at
    time t), G, m/s."""
    V = np.broadcast_to(flow.velocity_G, frames.r_G.shape).copy()
    if flow.gust is not None:
        V += np.asarray(flow.gust(t, frames.r_G), dtype=float)
    return V


def relative_air_velocity(frames: StripFrames, flow, t=0.0):
    """(N, 3) air velocity relative to the moving strip points, V_air - v, G, m/s."""
    return air_velocity(frames, flow, t) - frames.v_G


def strip_inputs(frames: StripFrames, flow, t=0.0):
    """Strip inputs u = [w_ref (N), w_slope (N)] of the strips in `frames` in `flow`."""
    w_ref = np.einsum("ij,ij->i", relative_air_velocity(frames, flow, t), frames.normal_G)
    w_slope = np.einsum("ij,ij->i", frames.omega_G, frames.pitch_axis_G)
    return np.concatenate([w_ref, w_slope])


def strip_input_rates(frames: StripFrames, flow, t=0.0):
    """Velocity part of du/dt (the acceleration part is the added-mass matrix):
    d/dt w_ref = (V_air - v) . (omega x n) - a . n,  d/dt w_slope = omega_dot . e_p."""
    V_rel = relative_air_velocity(frames, flow, t)
    w_ref_t = np.einsum("ij,ij->i", V_rel, cross(frames.omega_G, frames.normal_G))
    return np.concatenate([w_ref_t, np.zeros(frames.r_G.shape[0])])


def check_member(model, member):
    """InputError naming the members unless `member` is one of the model's."""
    if member not in model.members:
        raise InputError("aero.member", f"unknown member {member!r}; members are {sorted(model.members)}")


def perturbation_directions(free, n_ode2):
    """(n_ode2, n) perturbation directions of the coordinates a Jacobian is taken in: `free` is
    either indices into the ODE2 vector (unit directions) or a matrix (n_ode2, n) of directions,
    such as LinearStructure.T (q = T q_free: a joined node moves with its master), so that the
    Jacobian columns are derivatives with respect to the reduced coordinates."""
    free = np.asarray(free)
    if free.ndim == 2:
        return free
    directions = np.zeros((n_ode2, free.size))
    directions[free, np.arange(free.size)] = 1.0
    return directions


def coordinate_derivative(model, free, q0, n_rows, evaluate, h, coordinates=None):
    """d evaluate()/dq (n_rows, n_free) at coordinates q0 by central differences along the
    coordinates `free` (perturbation_directions; those not moving any of the set `coordinates`,
    when given, get zero columns), the model's current coordinates set to each perturbed shape
    while evaluate() runs and restored to q0 after."""
    sd = model.mbs.systemData
    q0 = np.array(q0, dtype=float)
    directions = perturbation_directions(free, q0.size)
    out = np.zeros((n_rows, directions.shape[1]))
    watched = None if coordinates is None else np.array(sorted(coordinates), dtype=int)
    try:
        for k in range(directions.shape[1]):
            if watched is not None and not np.any(directions[watched, k]):
                continue
            values = []
            for sign in (1.0, -1.0):
                sd.SetODE2Coordinates(q0 + sign * h * directions[:, k], CFG.Current)
                values.append(evaluate())
            out[:, k] = (values[0] - values[1]) / (2 * h)
    finally:
        sd.SetODE2Coordinates(q0, CFG.Current)
    return out


class StripGeometry:
    """The strips of the lifting members of a BeamModel on its states (module docstring): the
    elements of each member of `members` (in that order, each root to tip) are strips
    0..n_strips-1; `member_strips[name]` is the slice of a member's. A coupling holds one member
    today; the strips of several concatenate.

    frames(configuration) reads the strip frames from Exudyn (kept for the last few current
    coordinates: loads and aerodynamic-state rhs share them); the Jacobians below perturb the
    model's current coordinates and restore them."""

    def __init__(self, model, members):
        members = (members,) if isinstance(members, str) else tuple(members)
        for member in members:
            check_member(model, member)
        self.model = model
        self.members = members
        handles = [model.members[m] for m in members]
        self.elements = [e for h in handles for e in h.elements]
        self.nodes = [n for h in handles for n in h.nodes]
        self.n_strips = len(self.elements)
        ends = np.cumsum([0] + [len(h.elements) for h in handles])
        self.member_strips = {m: slice(int(a), int(b)) for m, a, b in zip(members, ends[:-1], ends[1:])}
        self.widths = np.concatenate([h.axis.element_lengths for h in handles])
        self._frames_cache = {}
        self._jacobian_cache = {}   # state, flow direction, coordinates -> strip-input Jacobians per unit speed

    def frames(self, configuration=CFG.Current):
        """StripFrames of the strips in `configuration` (at rest in the reference configuration)."""
        mbs = self.model.mbs
        key = None
        if configuration == CFG.Current:
            sd = mbs.systemData
            key = (sd.GetODE2Coordinates().tobytes(), sd.GetODE2Coordinates_t().tobytes())
            frames = self._frames_cache.get(key)
            if frames is not None:
                return frames
        r, C, v, w = [], [], [], []
        moving = configuration != CFG.Reference   # the reference configuration has no velocities
        for elem in self.elements:
            r.append(mbs.GetObjectOutputBody(elem, OVT.Position, [0.0, 0.0, 0.0], configuration))
            C.append(np.reshape(mbs.GetObjectOutputBody(elem, OVT.RotationMatrix, [0.0, 0.0, 0.0], configuration), (3, 3)))
            if moving:
                v.append(mbs.GetObjectOutputBody(elem, OVT.Velocity, [0.0, 0.0, 0.0], configuration))
                w.append(mbs.GetObjectOutputBody(elem, OVT.AngularVelocity, [0.0, 0.0, 0.0], configuration))
        r, C = np.array(r), np.array(C)
        frames = StripFrames(r, C, np.array(v) if moving else np.zeros_like(r), np.array(w) if moving else np.zeros_like(r))
        if key is not None:
            remember(self._frames_cache, key, frames)
        return frames

    def rotation(self, j, configuration=CFG.Current):
        """C_GS (3, 3) of strip j alone (a per-strip load evaluates it cheaply)."""
        return np.reshape(self.model.mbs.GetObjectOutputBody(self.elements[j], OVT.RotationMatrix,
                                                             [0.0, 0.0, 0.0], configuration), (3, 3))

    def coordinate_indices(self):
        """ODE2 coordinate indices of the strips' nodes."""
        return np.concatenate([self.model.node_coordinate_indices(n) for n in self.nodes])

    def forget_jacobians(self):
        self._jacobian_cache = {}

    def input_jacobians(self, free, q0, flow, h=1e-7):
        """T_q (2N, n) and T_v (2N, n) of the strip inputs in `flow` with respect to the coordinates
        `free` (indices into the ODE2 vector or directions: perturbation_directions) and the inputs
        u0 (2N,), at coordinates q0 at rest, by
        central differences in q, exact in q_t.

        Without gust, u is linear in the air speed for a given state: the result is cached per
        state, flow direction and coordinates (the last key only) and scaled with the speed."""
        sd = self.model.mbs.systemData
        CUR = CFG.Current
        q0 = np.array(q0, dtype=float)
        N = self.n_strips
        key = None
        if flow.gust is None:
            key = (q0.tobytes(), np.asarray(flow.direction_G, dtype=float).tobytes(), np.asarray(free).tobytes(),
                   np.asarray(free).shape)
            if key in self._jacobian_cache:
                T_q1, T_v, u1 = self._jacobian_cache[key]
                V = flow.speed
                T_q = T_q1 * V
                u0 = u1.copy()
                u0[:N] *= V
                return T_q, T_v, u0
        v0 = np.zeros_like(q0)
        directions = perturbation_directions(free, q0.size)
        T_q = np.zeros((2 * N, directions.shape[1]))
        T_v = np.zeros((2 * N, directions.shape[1]))

        def inputs():
            return strip_inputs(self.frames(), flow)
        try:
            sd.SetODE2Coordinates_t(v0, CUR)
            sd.SetODE2Coordinates(q0, CUR)
            u0 = inputs()
            for k in range(directions.shape[1]):
                dq = h * directions[:, k]
                sd.SetODE2Coordinates(q0 + dq, CUR)
                up = inputs()
                sd.SetODE2Coordinates(q0 - dq, CUR)
                um = inputs()
                T_q[:, k] = (up - um) / (2 * h)
                sd.SetODE2Coordinates(q0, CUR)
                sd.SetODE2Coordinates_t(directions[:, k], CUR)
                T_v[:, k] = inputs() - u0
                sd.SetODE2Coordinates_t(v0, CUR)
        finally:
            sd.SetODE2Coordinates(q0, CUR)
            sd.SetODE2Coordinates_t(v0, CUR)
        if key is not None:
            V = flow.speed
            u1 = u0.copy()
            u1[:N] /= V
            self._jacobian_cache = {key: (T_q / V, T_v, u1)}
        return T_q, T_v, u0

    def velocity_jacobian(self, free, q0, direction_G=None):
        """T_c (N, n): d(v_j . c_j)/dq_t of the strips' chordwise velocities at coordinates q0
        (exact: linear in q_t); with direction_G (3,) d(v_j . direction_G)/dq_t instead."""
        sd = self.model.mbs.systemData
        q0 = np.array(q0, dtype=float)
        v0 = np.zeros_like(q0)
        directions = perturbation_directions(free, q0.size)
        T_c = np.zeros((self.n_strips, directions.shape[1]))
        try:
            sd.SetODE2Coordinates(q0, CFG.Current)
            for k in range(directions.shape[1]):
                sd.SetODE2Coordinates_t(directions[:, k], CFG.Current)
                f = self.frames()
                T_c[:, k] = np.einsum("ij,ij->i", f.v_G, f.chord_G) if direction_G is None else f.v_G @ direction_G
        finally:
            sd.SetODE2Coordinates(q0, CFG.Current)
            sd.SetODE2Coordinates_t(v0, CFG.Current)
        return T_c

    def chord_component_jacobian(self, free, q0, V_G, h=1e-7):
        """T_Vc (N, n): d(V_G . c_j)/dq of a fixed vector's component along the strips' chords at
        coordinates q0 (at rest), by central differences of the section frames."""
        self.model.mbs.systemData.SetODE2Coordinates_t(np.zeros(len(q0)), CFG.Current)
        return coordinate_derivative(self.model, free, q0, self.n_strips, lambda: self.frames().chord_G @ V_G, h)


def member_sections(model, member, chord, ref_fraction, configuration=CFG.Initial):
    """aero SectionFrames of member's nodes: positions and frames (chord -y_S, normal +z_S) of
    the given configuration, chord (m) and reference-axis chord fraction, scalars or per node."""
    check_member(model, member)
    n = len(model.members[member].nodes)
    chord = np.broadcast_to(np.asarray(chord, dtype=float), (n,)).copy()
    ref_fraction = np.broadcast_to(np.asarray(ref_fraction, dtype=float), (n,)).copy()
    if np.any(~np.isfinite(chord)) or np.any(chord <= 0):
        raise InputError("aero.chord", f"must be > 0, got {chord.min():g}")
    if np.any((ref_fraction < 0) | (ref_fraction > 1)):
        raise InputError("aero.reference_axis_chord", "must be within [0, 1] (fraction of chord aft of the leading edge)")
    return SectionFrames.from_rotations(model.node_positions(member, configuration),
                                        model.node_rotations(member, configuration), chord, ref_fraction)


def edge_points(sections: SectionFrames):
    """(leading edge (n, 3), trailing edge (n, 3)) of the stations, m (of a list of SectionFrames:
    the surfaces' stations one after the other)."""
    if isinstance(sections, (list, tuple)):
        parts = [edge_points(s) for s in sections]
        return np.vstack([p[0] for p in parts]), np.vstack([p[1] for p in parts])
    le = sections.r_ref_G - (sections.ref_fraction * sections.chord)[:, None] * sections.e_chord_G
    return le, le + sections.chord[:, None] * sections.e_chord_G


class MemberGeometry:
    """Span stations of one member of a BeamModel on a state: `sections(configuration)`; the
    distance between two of them (`displacement`, mean chords) and the fold check of a deformed one
    against the reference (`check_folds`)."""

    def __init__(self, model, member, chord, ref_fraction):
        self.model = model
        self.member = member
        self.reference = member_sections(model, member, chord, ref_fraction, CFG.Reference)
        self.chord, self.ref_fraction = self.reference.chord, self.reference.ref_fraction
        self.mean_chord = float(np.mean(self.chord))

    def sections(self, configuration=CFG.Current):
        return member_sections(self.model, self.member, self.chord, self.ref_fraction, configuration)

    def displacement(self, a: SectionFrames, b: SectionFrames = None):
        """Largest panel-corner (leading- / trailing-edge) displacement from b (default: the
        reference) to a, in mean chords."""
        b = self.reference if b is None else b
        return float(max(np.linalg.norm(p - q, axis=1).max() for p, q in zip(edge_points(a), edge_points(b)))
                     / self.mean_chord)

    def check_folds(self, sections: SectionFrames, where="aero"):
        """LatticeFoldError unless every strip of `sections` is a quadrilateral with the orientation
        of its reference: its leading and trailing edges run along the span in the reference's
        direction, and its panel normal (the diagonals' cross product) agrees with the section normals."""
        def orientation(s):
            le, te = edge_points(s)
            e_span = np.cross(s.e_normal_G, s.e_chord_G)
            e_mid = e_span[:-1] + e_span[1:]
            along = np.stack([np.einsum("ij,ij->i", np.diff(p, axis=0), e_mid) for p in (le, te)])
            normal = np.cross(te[1:] - le[:-1], le[1:] - te[:-1])
            size = np.linalg.norm(normal, axis=1)
            # the strip's normal against each of its two sections' normals (cosines)
            up = np.stack([np.einsum("ij,ij->i", normal, n) for n in (s.e_normal_G[:-1], s.e_normal_G[1:])]) \
                / np.where(size > 0, size, 1.0)
            return along, up

        along0, up0 = orientation(self.reference)
        along, up = orientation(sections)
        crossed = np.flatnonzero(np.any(np.sign(along) != np.sign(along0), axis=0))
        # a strip whose panel normal lies more than 90 deg from a section normal (or that has lost
        # its area) is turned over
        turned = np.flatnonzero(np.any(up * np.sign(up0) <= 1e-6, axis=0))
        if crossed.size or turned.size:
            bad = crossed if crossed.size else turned
            what = "its panels cross those of the neighbouring strip" if crossed.size \
                else "its panels are turned over (normal against the section normal)"
            raise LatticeFoldError(f"{where}: the deformed wing folds the vortex lattice at strip {int(bad[0])} "
                                   f"(of {along.shape[1]}; {bad.size} strips): {what}; no aerodynamic geometry "
                                   f"exists at this deformation")


class SurfacesGeometry:
    """Span stations of several members, the lifting surfaces of one lattice (MemberGeometry of
    each): `sections(configuration)` a list of SectionFrames in member order; `displacement` the
    largest of the members' (each in its own mean chords); `check_folds` each member's."""

    def __init__(self, model, members, chords, ref_fractions):
        self.parts = [MemberGeometry(model, m, c, r) for m, c, r in zip(members, chords, ref_fractions)]
        self.model = model
        self.members = tuple(members)
        self.member = self.members[0]
        self.reference = [p.reference for p in self.parts]
        self.mean_chord = float(np.mean(np.concatenate([p.chord for p in self.parts])))
        check_surface_overlap(self.reference, self.members)

    def sections(self, configuration=CFG.Current):
        return [p.sections(configuration) for p in self.parts]

    def displacement(self, a, b=None):
        b = self.reference if b is None else b
        return max(p.displacement(x, y) for p, x, y in zip(self.parts, a, b))

    def check_folds(self, sections, where="aero"):
        for p, s in zip(self.parts, sections):
            p.check_folds(s, where)


# ------------------------------------------------------------------ surfaces meeting in the lattice
def _strip_triangles(le, te):
    """(2(n-1), 3, 3) triangles [P0, P1, P2] of the strips between n stations (leading / trailing
    edges (n, 3)): strip k is [le_k, le_k+1, te_k+1] and [le_k, te_k+1, te_k] (rows 2k, 2k+1);
    and (2(n-1), 3) which of their edges P0P1, P1P2, P2P0 lie on the surface's outline (leading
    and trailing edges, first and last station chords)."""
    a = np.stack([le[:-1], le[1:], te[1:]], axis=1)
    b = np.stack([le[:-1], te[1:], te[:-1]], axis=1)
    n = le.shape[0] - 1
    outline = np.zeros((n, 2, 3), bool)
    outline[:, 0, 0] = True                  # le_k le_k+1
    outline[-1, 0, 1] = True                 # the last station's chord
    outline[:, 1, 1] = True                  # te_k+1 te_k
    outline[0, 1, 2] = True                  # the first station's chord
    return np.stack([a, b], axis=1).reshape(-1, 3, 3), outline.reshape(-1, 3)


def _off_outline(u, v, outline, margin):
    """(K,) True unless the point of barycentric coordinates (u, v) (P = P0 + u P0P1 + v P0P2)
    lies within `margin` of an outline edge of its triangle (outline (K, 3): P0P1, P1P2, P2P0)."""
    return ~((outline[:, 0] & (np.abs(v) <= margin)) | (outline[:, 1] & (np.abs(u + v - 1) <= margin))
             | (outline[:, 2] & (np.abs(u) <= margin)))


def _strip_edges(le, te):
    """(E, 2, 3) edges of the strips' triangles (leading and trailing edges, station chords,
    diagonals) and (E,) the strip of each."""
    n = le.shape[0] - 1
    k = np.arange(n)
    edges = np.concatenate([np.stack([le[:-1], le[1:]], 1), np.stack([te[:-1], te[1:]], 1),
                            np.stack([le[:-1], te[:-1]], 1), np.stack([le[:-1], te[1:]], 1),
                            np.stack([le[-1:], te[-1:]], 1)])
    return edges, np.concatenate([k, k, k, k, [n - 1]])


def _near(boxes_a, boxes_b, tolerance, block=4_000_000):
    """(ia, ib) the pairs of items whose bounding boxes (lo, hi) (A, 2, 3) and (B, 2, 3) come
    within `tolerance` of each other (only these can meet), in blocks of about `block` pairs."""
    rows = max(1, block // max(1, boxes_b.shape[0]))
    ia, ib = [], []
    for start in range(0, boxes_a.shape[0], rows):
        a = boxes_a[start:start + rows]
        near = np.all((a[:, None, 0] <= boxes_b[None, :, 1] + tolerance)
                      & (boxes_b[None, :, 0] <= a[:, None, 1] + tolerance), axis=2)
        i, k = np.nonzero(near)
        ia.append(i + start)
        ib.append(k)
    return np.concatenate(ia), np.concatenate(ib)


def _boxes(items):
    """(n, 2, 3) bounding boxes (lo, hi) of items (n, k, 3)."""
    return np.stack([items.min(axis=1), items.max(axis=1)], axis=1)


def _crossings(triangles, outline, edges, margin):
    """(K,) True where edge k (K, 2, 3) passes through the plane of triangle k (K, 3, 3) strictly
    between its ends (not within `margin`, relative, of either) at a point of the closed triangle
    (within `margin` of its boundary) off the outline of its surface (outline (K, 3):
    _strip_triangles; passing by a surface's edge is no crossing: an end plate on a wing tip);
    edges in the triangle's plane never (_coplanar_overlaps). An edge ending on another surface
    (a junction) does not cross it: _vertex_crossings. Moeller-Trumbore, vectorised."""
    A = triangles[:, 0]
    e1, e2 = triangles[:, 1] - A, triangles[:, 2] - A
    p0, d = edges[:, 0], edges[:, 1] - edges[:, 0]
    pvec = cross(d, e2)
    det = np.einsum("kj,kj->k", e1, pvec)
    size = np.linalg.norm(d, axis=-1) * np.linalg.norm(e1, axis=-1) * np.linalg.norm(e2, axis=-1)
    transverse = np.abs(det) > 1e-9 * size
    det = np.where(transverse, det, 1.0)
    tvec = p0 - A
    u = np.einsum("kj,kj->k", tvec, pvec) / det
    qvec = cross(tvec, e1)
    v = np.einsum("kj,kj->k", d, qvec) / det
    t = np.einsum("kj,kj->k", e2, qvec) / det
    return transverse & (u >= -margin) & (v >= -margin) & (u + v <= 1 + margin) & (t > margin) & (t < 1 - margin) \
        & _off_outline(u, v, outline, margin)


def _station_neighbours(le, te):
    """(2n, 3) station points (le then te) and (2n, 5, 3) the points around each: both points of
    the stations before and after it and its chord partner."""
    n = le.shape[0]
    points = np.vstack([le, te])
    k = np.arange(n)
    up, down = np.minimum(k + 1, n - 1), np.maximum(k - 1, 0)
    around = np.vstack([np.stack([down, up, n + down, n + up, n + k], axis=1),
                        np.stack([down, up, n + down, n + up, k], axis=1)])
    return points, points[around]


def _vertex_crossings(triangles, outline, points, around, tolerance, margin):
    """(K,) True where station point k (K, 3) of a surface lies on the closed triangle k (K, 3, 3)
    of another (within `tolerance`, m, of its plane), off that surface's outline (outline (K, 3)),
    and the surface's points around it (K, 5, 3) reach to both sides of that plane by more than
    `tolerance`: the surface passes through the other there (ending at it, as at a junction, it
    reaches to one side only)."""
    A = triangles[:, 0]
    e1, e2 = triangles[:, 1] - A, triangles[:, 2] - A
    normal = cross(e1, e2)
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    w = points - A
    dist = np.einsum("kj,kj->k", w, normal)
    g11, g12, g22 = (np.einsum("kj,kj->k", a, b) for a, b in ((e1, e1), (e1, e2), (e2, e2)))
    r1, r2 = np.einsum("kj,kj->k", w, e1), np.einsum("kj,kj->k", w, e2)
    det = g11 * g22 - g12 ** 2
    u, v = (g22 * r1 - g12 * r2) / det, (g11 * r2 - g12 * r1) / det
    on = (np.abs(dist) <= tolerance) & (u >= -margin) & (v >= -margin) & (u + v <= 1 + margin) \
        & _off_outline(u, v, outline, margin)
    side = np.einsum("kpj,kj->kp", around - A[:, None], normal)
    return on & (side.max(axis=1) > tolerance) & (side.min(axis=1) < -tolerance)


def _coplanar_overlaps(ta, tb, tolerance):
    """(K,) True where triangles ta[k] and tb[k] (K, 3, 3) lie in one plane (within `tolerance`,
    m) and their interiors overlap by more than `tolerance` (separating axes of their six edges:
    two triangles sharing an edge touch, they do not overlap)."""
    e1, e2 = ta[:, 1] - ta[:, 0], ta[:, 2] - ta[:, 0]
    n = cross(e1, e2)
    n /= np.linalg.norm(n, axis=1)[:, None]
    off = np.einsum("kj,kpj->kp", n, tb - ta[:, :1])
    out = np.all(np.abs(off) <= tolerance, axis=1)
    idx = np.flatnonzero(out)
    if idx.size == 0:
        return out
    # both triangles in plane a's coordinates
    x = e1[idx] / np.linalg.norm(e1[idx], axis=1)[:, None]
    y = cross(n[idx], x)
    origin = ta[idx, :1]
    pa = np.stack([np.einsum("kpj,kj->kp", ta[idx] - origin, b) for b in (x, y)], axis=-1)
    pb = np.stack([np.einsum("kpj,kj->kp", tb[idx] - origin, b) for b in (x, y)], axis=-1)
    separated = np.zeros(idx.size, bool)
    for poly in (pa, pb):
        for k in range(3):
            edge = poly[:, (k + 1) % 3] - poly[:, k]
            axis = np.stack([-edge[:, 1], edge[:, 0]], axis=1)
            axis /= np.linalg.norm(axis, axis=1)[:, None]
            qa, qb = np.einsum("kpj,kj->kp", pa, axis), np.einsum("kpj,kj->kp", pb, axis)
            depth = np.minimum(qa.max(1), qb.max(1)) - np.maximum(qa.min(1), qb.min(1))
            separated |= depth <= tolerance
    out[idx[separated]] = False
    return out


def _reversed_junction(le_a, te_a, le_b, te_b, tolerance):
    """(end of a, end of b) of the first pair of end stations of two surfaces that lie on one
    line and overlap there with their chords pointing opposite ways (the leading edge of one
    against the trailing edge of the other), or None."""
    for i in (0, -1):
        for j in (0, -1):
            p, c = le_a[i], te_a[i] - le_a[i]
            q0, q1 = le_b[j] - p, te_b[j] - p
            cc = float(c @ c)
            off = max(np.linalg.norm(q0 - (q0 @ c) / cc * c), np.linalg.norm(q1 - (q1 @ c) / cc * c))
            t0, t1 = sorted([float(q0 @ c) / cc, float(q1 @ c) / cc])
            common = (min(t1, 1.0) - max(t0, 0.0)) * np.sqrt(cc)
            if off <= tolerance and common > tolerance and float((te_b[j] - le_b[j]) @ c) < 0:
                return i, j
    return None


def mirrored_G(points_G):
    """Points (..., 3) mirrored in the xz plane of G (y -> -y): the images of a half model."""
    p = np.array(points_G, dtype=float)
    p[..., 1] *= -1.0
    return p


def surface_contact(le, te, mirror_plane=None, tolerance=1e-6):
    """The first place where lifting surfaces meet in the lattice other than along a junction:
    le, te lists of (n_k, 3) leading- and trailing-edge points of each surface's stations (the
    panel corners of its lattice lie on the strips between them). Two surfaces may share station
    lines (a wing and its tip member, a fin and a tail plane at the fin's tip chord) and may touch;
    they may not cross (an edge of one passing through the inside of a strip of the other), lie
    over each other (coplanar strips overlapping), or meet at a station line with their chords
    the other way. With mirror_plane 'xz' every surface is also checked against the images of all
    but itself, which may neither have a strip in the symmetry plane nor strips on both sides of
    it (strip centres; a root chord normal to a swept axis may reach over the plane). Two surfaces
    that are each other's mirror image across y = 0 (the halves of a full span mirrored from a half
    model) are checked by the same two rules instead of against each other.
    tolerance: relative to the mean chord.

    Returns None or (a, b, strip_a, strip_b, how): surface a meets surface b (b < 0: the image of
    surface -1 - b) at its strip strip_a and b's strip strip_b (None for a junction or its own
    image), how a phrase ('intersects {other}', 'overlaps {other}', 'meets {other} at a station
    with its chord the other way ...', 'lies in the symmetry plane y = 0', 'crosses the symmetry
    plane y = 0'; describe_contact words it). The strips are triangulated; the lattice's panels
    are bilinear patches between the same corners (a twisted strip's differ from its triangles by
    twist x chord x width). Only parts whose bounding boxes come near each other are compared."""
    le = [np.asarray(x, dtype=float) for x in le]
    te = [np.asarray(x, dtype=float) for x in te]
    chord = float(np.mean(np.concatenate([np.linalg.norm(t - l, axis=1) for l, t in zip(le, te)])))
    tol = tolerance * chord
    others = [(b, le[b], te[b]) for b in range(len(le))]
    if mirror_plane == "xz":
        others += [(-1 - b, mirrored_G(le[b]), mirrored_G(te[b])) for b in range(len(le))]
    for a in range(len(le)):
        if mirror_plane == "xz":
            own = _image_contact(le[a], te[a], tol)
            if own is not None:
                return (a, -1 - a) + own
        for b, le_b, te_b in others:
            if 0 <= b <= a or (b < 0 and -1 - b <= a):
                # each pair once: a with the later surfaces and their images; a's own image by the two
                # rules above (a root chord normal to a swept axis may reach over the plane)
                continue
            if b >= 0 and _mirror_images(le[a], te[a], le_b, te_b, tol):
                # a surface and its mirror image (a full span mirrored from a half model) meet at the plane
                # as a surface and its image do: the same two rules
                own = _image_contact(le[a], te[a], tol)
                if own is not None:
                    return (a, b) + own
                continue
            if b >= 0 and _reversed_junction(le[a], te[a], le_b, te_b, tol) is not None:
                return a, b, None, None, ("meets {other} at a station with its chord the other way "
                                          "(leading edge against trailing edge)")
            hit = _first_meeting((le[a], te[a]), (le_b, te_b), tol)
            if hit is not None:
                return (a, b) + hit
    return None


def _image_contact(le, te, tol):
    """(strip, None, how) where a surface meets its own mirror image across y = 0 other than at the
    plane: a strip in the symmetry plane, or strips on both sides of it (strip centres), else None."""
    corners_y = np.stack([le[:-1, 1], le[1:, 1], te[:-1, 1], te[1:, 1]])
    centre_y = corners_y.mean(axis=0)
    in_plane = np.flatnonzero(np.all(np.abs(corners_y) <= tol, axis=0))
    if in_plane.size:
        return int(in_plane[0]), None, "lies in the symmetry plane y = 0"
    if np.any(centre_y > tol) and np.any(centre_y < -tol):
        return int(np.argmin(centre_y * np.sign(np.median(centre_y)))), None, "crosses the symmetry plane y = 0"
    return None


def _mirror_images(le_a, te_a, le_b, te_b, tol):
    """True when surface b's stations are those of surface a mirrored across y = 0 (in either order)."""
    if le_a.shape != le_b.shape:
        return False
    return any(max(np.abs(mirrored_G(le_a)[order] - le_b).max(), np.abs(mirrored_G(te_a)[order] - te_b).max()) <= tol
               for order in (slice(None), slice(None, None, -1)))


def _first_meeting(surface_a, surface_b, tol, margin=1e-7):
    """(strip of a, strip of b, how) of the first place two surfaces (le, te) cross or overlap
    (surface_contact), or None: only triangles, edges and points whose bounding boxes come within
    `tol` of each other are compared."""
    ((ta, oa), (ea, sa), (pa, na)), ((tb, ob), (eb, sb), (pb, nb)) = (
        (_strip_triangles(*s), _strip_edges(*s), _station_neighbours(*s)) for s in (surface_a, surface_b))
    box_ta, box_tb = _boxes(ta), _boxes(tb)
    for tri, outline, box, edges, strips, swap in ((ta, oa, box_ta, eb, sb, False), (tb, ob, box_tb, ea, sa, True)):
        i, k = _near(box, _boxes(edges), tol)
        hit = np.flatnonzero(_crossings(tri[i], outline[i], edges[k], margin))
        if hit.size:
            own, other = int(i[hit[0]]) // 2, int(strips[k[hit[0]]])
            return (other, own, "intersects {other}") if swap else (own, other, "intersects {other}")
    i, k = _near(box_ta, box_tb, tol)
    hit = np.flatnonzero(_coplanar_overlaps(ta[i], tb[k], tol))
    if hit.size:
        return int(i[hit[0]]) // 2, int(k[hit[0]]) // 2, "overlaps {other}"
    # a surface passing through the other at one of its stations (no edge crosses inside a strip)
    for tri, outline, box, (points, around), swap in ((ta, oa, box_ta, (pb, nb), False),
                                                      (tb, ob, box_tb, (pa, na), True)):
        n = points.shape[0] // 2
        i, k = _near(box, np.stack([points, points], axis=1), tol)
        hit = np.flatnonzero(_vertex_crossings(tri[i], outline[i], points[k], around[k], tol, margin))
        if hit.size:
            own, station = int(i[hit[0]]) // 2, min(int(k[hit[0]]) % n, n - 2)
            return (station, own, "intersects {other}") if swap else (own, station, "intersects {other}")
    return None


def check_surface_overlap(sections, members, where="aero.surfaces", mirror_plane=None):
    """InputError naming `where` when the lifting surfaces on `members` (their stations
    `sections`, a list of SectionFrames) cross, overlap or meet the wrong way in the lattice
    (surface_contact)."""
    edges = [edge_points(s) for s in sections]
    contact = surface_contact([e[0] for e in edges], [e[1] for e in edges], mirror_plane)
    if contact is not None:
        raise InputError(where, describe_contact(contact, [f"the surface on member {m!r}" for m in members])[1])


def describe_contact(contact, labels):
    """(k, line): the surface k a surface_contact result is about (the later one of the two; of a
    surface and an image, the later of the two surfaces) and one line describing it, the
    surfaces called labels[k] (e.g. "the surface on member 'tail'")."""
    a, b, strip_a, strip_b, how = contact
    if b == -1 - a:
        return a, (f"{labels[a]} {how} at its strip {strip_a} in the undeformed lattice (mirror_plane 'xz': "
                   "a half model's surfaces lie on one side of it, their images on the other)")
    where = "" if strip_a is None else f" (its strip {{}}, the other's strip {{}})"
    if b >= 0:    # b is the later surface
        return b, f"{labels[b]} {how.format(other=labels[a])} in the undeformed lattice" + where.format(strip_b, strip_a)
    # a and the image of the later surface -1 - b: the image of that one meets a
    return -1 - b, (f"the mirror image of {labels[-1 - b]} (mirror_plane 'xz') {how.format(other=labels[a])} in "
                    "the undeformed lattice" + where.format(strip_b, strip_a))
