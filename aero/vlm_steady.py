"""Steady vortex-lattice solver on a frozen, flat wake.

Flow tangency at the collocation points, sum_j AIC_ij Gamma_j = -w_i with the normalwash
w_i = v_onset(x_i) . n_i (onset = air velocity relative to the surface: free stream + body
rotation + structural velocity + gust, m/s). The wake of every trailing-edge ring column is a
straight ring of the TE ring's circulation from the trailing vortex row to ``wake_length``
along ``wake_direction_G``. Loads: 3D Kutta-Joukowski F = rho Gamma_seg (v_local x dl) on each
bound segment (net circulation), v_local = onset + induced velocity of all rings and wake at
the segment midpoint (spanwise bound segments exactly; chordwise bound segments use the mean
induced velocity of the neighbouring spanwise-segment midpoints). Induced drag also from the
Trefftz plane. Units SI.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import scipy.linalg as sla

from ._blas import limited
from .biot_savart import ring_grid_induced_velocity_gemm, ring_grid_normalwash
from .errors import AeroInputError
from .lattice import Lattice


@dataclass
class StripLoads:
    """Loads per strip about each strip reference point, frame G.

    force_G (S,3) N; moment_G (S,3) N m (about strip_ref_G of the lattice/strip model).
    """
    force_G: np.ndarray
    moment_G: np.ndarray

    def normal_force(self, e_normal_G):
        """F_n (S,) along the strip normals (N)."""
        return np.einsum("si,si->s", self.force_G, e_normal_G)

    def pitch_moment(self, e_span_G):
        """Moment (S,) about the strip spanwise axes, positive nose-up (N m)."""
        return np.einsum("si,si->s", self.moment_G, e_span_G)


# --------------------------------------------------------------------------------------
# influence matrices


def _image_grid(grid_G):
    g = grid_G.copy()
    g[..., 1] *= -1.0
    return g


def aic_bound(lattice: Lattice, points_G, normals_G):
    """Normalwash influence (Q, P) of the bound rings (with mirror images) at points."""
    Q = points_G.shape[0]
    A = np.empty((Q, lattice.n_panels))
    single = len(lattice.surfaces) == 1
    for s in lattice.surfaces:
        # one surface: the kernels write into A itself (no copy of a Q x P block)
        blk = A.reshape(Q, s.n_chordwise, s.n_spanwise) if single else None
        blk = ring_grid_normalwash(points_G, normals_G, s.ring_grid_G, out=blk)
        if lattice.mirror_plane == "xz":
            ring_grid_normalwash(points_G, normals_G, _image_grid(s.ring_grid_G), out=blk, subtract=True)
        if not single:
            A[:, s.panel_slice] = blk.reshape(Q, -1)
    return A


def aic_wake_grids(lattice: Lattice, points_G, normals_G, wake_grids):
    """Normalwash influence of unit wake rings, list per surface of (Q, K, Ns) arrays."""
    out = []
    for s, wg in zip(lattice.surfaces, wake_grids):
        blk = ring_grid_normalwash(points_G, normals_G, wg)
        if lattice.mirror_plane == "xz":
            ring_grid_normalwash(points_G, normals_G, _image_grid(wg), out=blk, subtract=True)
        out.append(blk)
    return out


def te_panel_indices(surface):
    """Global panel indices (Ns,) of the trailing-edge row of a surface."""
    M, Ns = surface.n_chordwise, surface.n_spanwise
    return surface.panel_offset + (M - 1) * Ns + np.arange(Ns)


# --------------------------------------------------------------------------------------
# bound segments (for Kutta-Joukowski loads)


@dataclass
class BoundSegments:
    """Bound vortex segments of a lattice (G segments), flattened over surfaces.

    mid_G, dl_G (G,3); plus/minus (G,) panel index whose circulation enters the net segment
    circulation with +1 / -1 (or -1 for none); strip (G,2) and strip_w (G,2) strip indices and
    weights (chordwise segments between two strips are shared half/half); panel (G,2),
    panel_w (G,2) likewise; spanwise (G,) bool; surf (G,) surface index; kj (G,2) grid indices;
    joined (J,2) the pairs of chordwise segments that are one vortex line where two surfaces are
    joined (bound_segments).
    """
    mid_G: np.ndarray
    dl_G: np.ndarray
    plus: np.ndarray
    minus: np.ndarray
    strip: np.ndarray
    strip_w: np.ndarray
    panel: np.ndarray
    panel_w: np.ndarray
    spanwise: np.ndarray
    surf: np.ndarray
    kj: np.ndarray
    joined: np.ndarray = None   # (J, 2) pairs of coinciding chordwise segments of joined surfaces

    def net_gamma(self, gamma):
        g = np.zeros(self.plus.shape[0])
        ok = self.plus >= 0
        g[ok] += gamma[self.plus[ok]]
        ok = self.minus >= 0
        g[ok] -= gamma[self.minus[ok]]
        return g


def joined_edges(lattice: Lattice):
    """Groups of surface ends joined to each other: lists of (surface, end) (end 0 the first ring
    column in +e_span order, 1 the last) whose ring columns coincide point by point (within 1e-6
    of the lattice's size), i.e. surfaces meeting at a shared station with the same chordwise
    panels (a wing split into members, a fin under a T-tail's two halves)."""
    columns = [(si, end, s.ring_grid_G[:, -end]) for si, s in enumerate(lattice.surfaces) for end in (0, 1)]
    scale = max([1.0] + [float(np.abs(s.ring_grid_G).max()) for s in lattice.surfaces])
    groups, grouped = [], set()
    for a, (sa, ea, ca) in enumerate(columns):
        if a in grouped:
            continue
        members = [b for b, (sb, _, cb) in enumerate(columns) if b > a and b not in grouped and sb != sa
                   and cb.shape == ca.shape and np.abs(cb - ca).max() <= 1e-6 * scale]
        if members:
            grouped.update(members)
            groups.append([(sa, ea)] + [columns[b][:2] for b in members])
    return groups


def _junction_pairs(lattice, groups, end_strip):
    """Disjoint pairs of joined ends that continue each other: the two ends of a group of two;
    in a larger group (a T junction: a fin under the two halves of a tail plane) greedily the
    pairs whose end strips' normals are the most nearly (anti)parallel, the rest unpaired."""
    pairs = []
    for group in groups:
        n = [lattice.strip_e_normal_G[end_strip[e]] for e in group]
        ranked = sorted(((-abs(float(n[i] @ n[j])), i, j) for i in range(len(group))
                         for j in range(i + 1, len(group))))
        used = set()
        for _, i, j in ranked:
            if i not in used and j not in used:
                used.update((i, j))
                pairs.append((group[i], group[j]))
    return pairs


def bound_segments(lattice: Lattice) -> BoundSegments:
    """Spanwise (rows 0..M-1) and chordwise bound segments of every surface. A chordwise segment
    between two strips is shared half / half between them; where surfaces are joined
    (joined_edges) their coinciding end segments are one vortex line whose force is shared
    half / half by the two end strips (and panels), as the segment between two strips of
    one surface is (a split wing's loads are the one-surface wing's; _junction_pairs)."""
    mids, dls, plus, minus, strip, sw, panel, pw, span, surf, kj = ([] for _ in range(11))
    end_legs = {}    # (surface, end) -> (segment indices (M,), end strip, end panels (M,))
    n_seg = 0
    for si, s in enumerate(lattice.surfaces):
        M, Ns, off = s.n_chordwise, s.n_spanwise, s.panel_offset
        g = s.ring_grid_G
        col_strip = s.span_to_strip
        idx = off + np.arange(M * Ns).reshape(M, Ns)
        # spanwise: (k,j)->(k,j+1), k = 0..M-1
        a, b = g[:-1, :-1], g[:-1, 1:]
        mids.append((0.5 * (a + b)).reshape(-1, 3))
        dls.append((b - a).reshape(-1, 3))
        plus.append(idx.reshape(-1))
        mi = np.full((M, Ns), -1)
        mi[1:] = idx[:-1]
        minus.append(mi.reshape(-1))
        st = np.broadcast_to(col_strip[None, :], (M, Ns)).reshape(-1)
        strip.append(np.stack([st, st], 1))
        sw.append(np.tile([1.0, 0.0], (M * Ns, 1)))
        panel.append(np.stack([idx.reshape(-1)] * 2, 1))
        pw.append(np.tile([1.0, 0.0], (M * Ns, 1)))
        span.append(np.ones(M * Ns, bool))
        surf.append(np.full(M * Ns, si))
        kk, jj = np.meshgrid(np.arange(M), np.arange(Ns), indexing="ij")
        kj.append(np.stack([kk.reshape(-1), jj.reshape(-1)], 1))
        # chordwise: (k,j)->(k+1,j), k = 0..M-1, j = 0..Ns; net = Gamma(k,j-1) - Gamma(k,j)
        a, b = g[:-1, :], g[1:, :]
        mids.append((0.5 * (a + b)).reshape(-1, 3))
        dls.append((b - a).reshape(-1, 3))
        pl = np.full((M, Ns + 1), -1)
        pl[:, 1:] = idx
        mn = np.full((M, Ns + 1), -1)
        mn[:, :-1] = idx
        plus.append(pl.reshape(-1))
        minus.append(mn.reshape(-1))
        left = np.concatenate([[col_strip[0]], col_strip])      # strip of column j-1 (or j)
        right = np.concatenate([col_strip, [col_strip[-1]]])    # strip of column j (or j-1)
        wl = np.full(Ns + 1, 0.5)
        wl[0] = 0.0
        wr = np.full(Ns + 1, 0.5)
        wr[-1] = 0.0
        wl[0], wr[0] = 0.0, 1.0
        wl[-1], wr[-1] = 1.0, 0.0
        if Ns == 1:
            wl[:] = [0.0, 1.0]
            wr[:] = [1.0, 0.0]
        strip.append(np.stack([np.tile(left, M), np.tile(right, M)], 1))
        sw.append(np.stack([np.tile(wl, M), np.tile(wr, M)], 1))
        pleft = np.concatenate([[0], np.arange(Ns)])
        pright = np.concatenate([np.arange(Ns), [Ns - 1]])
        pan_l = (off + np.arange(M)[:, None] * Ns + pleft[None]).reshape(-1)
        pan_r = (off + np.arange(M)[:, None] * Ns + pright[None]).reshape(-1)
        panel.append(np.stack([pan_l, pan_r], 1))
        pw.append(np.stack([np.tile(wl, M), np.tile(wr, M)], 1))
        span.append(np.zeros(M * (Ns + 1), bool))
        surf.append(np.full(M * (Ns + 1), si))
        kk, jj = np.meshgrid(np.arange(M), np.arange(Ns + 1), indexing="ij")
        kj.append(np.stack([kk.reshape(-1), jj.reshape(-1)], 1))
        legs = n_seg + M * Ns + np.arange(M) * (Ns + 1)
        end_legs[si, 0] = (legs, col_strip[0], off + np.arange(M) * Ns)
        end_legs[si, 1] = (legs + Ns, col_strip[-1], off + np.arange(M) * Ns + Ns - 1)
        n_seg += M * Ns + M * (Ns + 1)
    cat = np.concatenate
    plus_a, minus_a, mid_a = cat(plus), cat(minus), np.vstack(mids)
    seg_strip, seg_strip_w, seg_panel, seg_panel_w = np.vstack(strip), np.vstack(sw), np.vstack(panel), np.vstack(pw)
    joined = []
    for a, b in _junction_pairs(lattice, joined_edges(lattice), {e: v[1] for e, v in end_legs.items()}):
        (legs_a, end_strip_a, panels_a), (legs_b, end_strip_b, panels_b) = end_legs[a], end_legs[b]
        joined.append(np.column_stack([legs_a, legs_b]))
        for legs in (legs_a, legs_b):
            seg_strip[legs] = (end_strip_a, end_strip_b)
            seg_strip_w[legs] = 0.5
            seg_panel[legs] = np.column_stack([panels_a, panels_b])
            seg_panel_w[legs] = 0.5
    if lattice.mirror_plane == "xz":
        # chordwise segments in the symmetry plane cancel with their images (zero net
        # circulation): no bound force on them
        dl_a = np.vstack(dls)
        span_a = cat(span)
        scale = 1e-9 * max(1.0, float(np.abs(mid_a).max()))
        onplane = (~span_a) & (np.abs(mid_a[:, 1]) < scale) & (np.abs(dl_a[:, 1]) < scale)
        plus_a[onplane] = -1
        minus_a[onplane] = -1
    return BoundSegments(mid_G=mid_a, dl_G=np.vstack(dls), plus=plus_a,
                         minus=minus_a, strip=seg_strip, strip_w=seg_strip_w,
                         panel=seg_panel, panel_w=seg_panel_w, spanwise=cat(span),
                         surf=cat(surf), kj=np.vstack(kj),
                         joined=np.vstack(joined) if joined else np.zeros((0, 2), int))


def aggregate_strip_loads(lattice: Lattice, seg: BoundSegments, seg_force_G):
    """Strip forces/moments (S,3) about the strip reference points from segment forces (G,3)
    applied at the segment midpoints."""
    S = lattice.n_strips
    F = np.zeros((S, 3))
    Mo = np.zeros((S, 3))
    for c in range(2):
        w = seg.strip_w[:, c]
        st = seg.strip[:, c]
        f = seg_force_G * w[:, None]
        np.add.at(F, st, f)
        arm = seg.mid_G - lattice.strip_ref_G[st]
        np.add.at(Mo, st, np.cross(arm, f))
    return StripLoads(F, Mo)


# --------------------------------------------------------------------------------------
# solver


def _onset_at(v_onset, points_G):
    if callable(v_onset):
        v = np.asarray(v_onset(points_G), float)
    else:
        v = np.asarray(v_onset, float)
        if v.shape == (3,):
            v = np.broadcast_to(v, points_G.shape)
    if v.shape != points_G.shape:
        raise AeroInputError(f"v_onset: expected shape (3,), {points_G.shape} or a callable")
    if not np.all(np.isfinite(v)):
        raise AeroInputError("v_onset: contains NaN or infinite values")
    return v


@dataclass
class SteadyResult:
    """Steady VLM solution. gamma (P,) ring circulations (m^2/s), normalwash (P,) m/s,
    segment forces (G,3) N, panel_force_G (P,3) N, total_force_G (3,) N,
    total_moment_G (3,) N m about ``moment_point_G``, strip loads via :meth:`strip_loads`,
    induced drag (Trefftz plane) ``induced_drag_trefftz`` N (modelled surfaces only) and its
    distribution over the strips ``induced_drag_trefftz_strips`` (S,) N (by trailing-edge panel)."""
    lattice: Lattice
    gamma: np.ndarray
    normalwash: np.ndarray
    segments: BoundSegments
    segment_force_G: np.ndarray
    panel_force_G: np.ndarray
    total_force_G: np.ndarray
    total_moment_G: np.ndarray
    moment_point_G: np.ndarray
    rho: float
    v_ref_G: np.ndarray
    induced_drag_trefftz: float
    induced_drag_trefftz_strips: np.ndarray = None

    def strip_loads(self) -> StripLoads:
        """Forces and moments (S,3) per strip about the strip reference points."""
        return aggregate_strip_loads(self.lattice, self.segments, self.segment_force_G)

    def coefficients(self, S_ref=None, c_ref=None, up_G=(0.0, 0.0, 1.0),
                     pitch_axis_G=(0.0, 1.0, 0.0)):
        """Dict with CL, CD_i (force integration), CD_i_trefftz, CMy, span efficiency inputs.

        Lift direction: component of ``up_G`` normal to the reference velocity; CMy about
        ``pitch_axis_G`` through ``moment_point_G``. S_ref default: modelled panel area.
        """
        S = self.lattice.reference_area if S_ref is None else S_ref
        c = self.lattice.mean_chord if c_ref is None else c_ref
        V = np.linalg.norm(self.v_ref_G)
        ev = self.v_ref_G / V
        up = np.asarray(up_G, float)
        el = up - np.dot(up, ev) * ev
        el /= np.linalg.norm(el)
        q = 0.5 * self.rho * V ** 2
        return dict(CL=float(self.total_force_G @ el / (q * S)),
                    CDi=float(self.total_force_G @ ev / (q * S)),
                    CDi_trefftz=float(self.induced_drag_trefftz / (q * S)),
                    CMy=float(self.total_moment_G @ np.asarray(pitch_axis_G, float) / (q * S * c)))


class SteadyVLM:
    """Steady VLM operator for a frozen geometry: AIC assembled and LU-factorised once, then
    :meth:`solve` may be called repeatedly with new onset velocities (fast path for Newton
    iterations and finite differences).

    lattice: :class:`Lattice`; wake_direction_G (3,) (normalised internally); wake_length (m,
    default 1000 mean chords); deflections: {control name: rad}.
    precision: 'double' (float64 LU), 'mixed' (float32 LU + float64 iterative refinement to a
    relative residual <= 1e-13, falling back to float64 LU if refinement stalls; about twice
    as fast to factorise, the AIC being well conditioned), or 'auto' (mixed for P >= 1000).
    """

    @limited
    def __init__(self, lattice: Lattice, wake_direction_G, wake_length=None, deflections=None,
                 precision="auto"):
        if not isinstance(lattice, Lattice):
            raise AeroInputError("lattice: must be an aero.lattice.Lattice")
        d = np.asarray(wake_direction_G, float)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise AeroInputError("wake_direction_G: must be a finite non-zero 3-vector")
        self.lattice = lattice
        self.wake_direction_G = d / np.linalg.norm(d)
        self.wake_length = 1000.0 * lattice.mean_chord if wake_length is None else float(wake_length)
        if not self.wake_length > 0:
            raise AeroInputError("wake_length: must be > 0")
        self.deflections = deflections or {}
        self.normals_G = lattice.normals_G(self.deflections)
        self.wake_grids = lattice.wake_grids(self.wake_direction_G, [0.0, self.wake_length])
        X, N = lattice.colloc_G, self.normals_G
        A = aic_bound(lattice, X, N)
        for s, wb in zip(lattice.surfaces, aic_wake_grids(lattice, X, N, self.wake_grids)):
            A[:, te_panel_indices(s)] += wb[:, 0, :]
        self.aic = A
        if precision not in ("auto", "double", "mixed"):
            raise AeroInputError("precision: must be 'auto', 'double' or 'mixed'")
        self.mixed = precision == "mixed" or (precision == "auto" and A.shape[0] >= 1000)
        self.lu = None
        self.lu32 = None
        if self.mixed:
            self.lu32 = sla.lu_factor(A.astype(np.float32), check_finite=False)
        else:
            self.lu = sla.lu_factor(A, check_finite=False)
        self.segments = bound_segments(lattice)

    @limited
    def circulation(self, normalwash):
        """Ring circulations (P,) (m^2/s) for the normalwash (P,) or (P, nrhs) (m/s)."""
        b = -np.asarray(normalwash, float)
        if not self.mixed:
            return sla.lu_solve(self.lu, b, check_finite=False)
        x = sla.lu_solve(self.lu32, b.astype(np.float32), check_finite=False).astype(float)
        scale = np.max(np.abs(b)) + 1e-300
        for _ in range(10):
            r = b - self.aic @ x
            if np.max(np.abs(r)) <= 1e-13 * scale:
                return x
            x += sla.lu_solve(self.lu32, r.astype(np.float32), check_finite=False)
        if self.lu is None:                          # refinement stalled: exact fallback
            self.lu = sla.lu_factor(self.aic, check_finite=False)
        return sla.lu_solve(self.lu, b, check_finite=False)

    def induced_velocity_at_segments(self, gamma):
        """Induced velocity (G,3) of rings + wake (+ images) at the bound segment midpoints."""
        lat, seg = self.lattice, self.segments
        G = seg.mid_G.shape[0]
        v = np.zeros((G, 3))
        # evaluation points: spanwise midpoints of rows 0..M (per surface)
        pts, self_idx, owners = [], [], []
        for si, s in enumerate(lat.surfaces):
            g = s.ring_grid_G
            pts.append((0.5 * (g[:, :-1] + g[:, 1:])).reshape(-1, 3))
            kk, jj = np.meshgrid(np.arange(s.n_chordwise + 1), np.arange(s.n_spanwise), indexing="ij")
            self_idx.append(np.stack([kk.reshape(-1), jj.reshape(-1)], 1))
            owners.append(np.full(kk.size, si))
        pts_all = np.vstack(pts)
        vel = np.zeros_like(pts_all)
        for si, (s, wg) in enumerate(zip(lat.surfaces, self.wake_grids)):
            M, Ns = s.n_chordwise, s.n_spanwise
            gam = np.empty((M + 1, Ns))
            gam[:M] = gamma[s.panel_slice].reshape(M, Ns)
            gam[M] = gam[M - 1]
            grid = np.concatenate([s.ring_grid_G, wg[1:]], axis=0)
            ss = -np.ones((pts_all.shape[0], 2), int)
            own = np.concatenate(owners) == si
            ss[own] = np.vstack(self_idx)[own]
            vel += ring_grid_induced_velocity_gemm(pts_all, grid, gam, self_span=ss)
            if lat.mirror_plane == "xz":
                vel -= ring_grid_induced_velocity_gemm(pts_all, _image_grid(grid), gam)
        # distribute to segments
        start = 0
        for si, s in enumerate(lat.surfaces):
            M, Ns = s.n_chordwise, s.n_spanwise
            vs = vel[start:start + (M + 1) * Ns].reshape(M + 1, Ns, 3)
            start += (M + 1) * Ns
            sel = seg.surf == si
            kj = seg.kj[sel]
            sp = seg.spanwise[sel]
            out = np.empty((kj.shape[0], 3))
            out[sp] = vs[kj[sp, 0], kj[sp, 1]]
            # chordwise segment (k, line j): mean of spanwise mids (k|k+1, j-1|j) that exist
            k = kj[~sp, 0]
            j = kj[~sp, 1]
            acc = np.zeros((k.size, 3))
            cnt = np.zeros(k.size)
            for dk in (0, 1):
                for dj in (-1, 0):
                    jj = j + dj
                    ok = (jj >= 0) & (jj < Ns)
                    acc[ok] += vs[k[ok] + dk, jj[ok]]
                    cnt[ok] += 1
            out[~sp] = acc / cnt[:, None]
            v[np.nonzero(sel)[0]] = out
        # a joined pair is one vortex line: the mean over the spanwise mids on both sides
        v[seg.joined] = v[seg.joined].mean(axis=1, keepdims=True)
        return v

    @limited
    def solve(self, v_onset, rho, moment_point_G=None, v_ref_G=None,
              deflections_linear=None) -> SteadyResult:
        """Solve for onset velocity ``v_onset`` ((3,) uniform, (P,3) at collocation points, or a
        callable r_G (Q,3) -> (Q,3)) at density ``rho`` (kg/m^3).

        deflections_linear: {control name: delta (rad)} applied as a normalwash increment
        w += (v_onset . dn/ddelta) delta on the frozen AIC (linearisation about the deflections
        of the operator; exact derivative d(loads)/d(delta) at delta -> 0)."""
        lat = self.lattice
        if not (np.isfinite(rho) and rho > 0):
            raise AeroInputError("rho: must be > 0")
        v_c = _onset_at(v_onset, lat.colloc_G)
        w = np.einsum("pi,pi->p", v_c, self.normals_G)
        for name, d in (deflections_linear or {}).items():
            if name not in lat.control_masks:
                raise AeroInputError(f"deflections_linear: unknown control surface {name!r}")
            dn = lat.dnormal_ddeflection(name, self.deflections.get(name, 0.0))
            w = w + d * np.einsum("pi,pi->p", v_c, dn)
        gamma = self.circulation(w)
        seg = self.segments
        # onset at segment midpoints
        arr = not callable(v_onset) and np.asarray(v_onset).shape != (3,)
        if arr:
            v_seg = 0.5 * (v_c[seg.panel[:, 0]] * 2 * seg.panel_w[:, 0, None]
                           + v_c[seg.panel[:, 1]] * 2 * seg.panel_w[:, 1, None])
            v_seg[seg.spanwise] = v_c[seg.plus[seg.spanwise]]
        else:
            v_seg = _onset_at(v_onset, seg.mid_G)
        v_loc = v_seg + self.induced_velocity_at_segments(gamma)
        gseg = seg.net_gamma(gamma)
        f_seg = rho * gseg[:, None] * np.cross(v_loc, seg.dl_G)
        P = lat.n_panels
        f_pan = np.zeros((P, 3))
        for c in range(2):
            np.add.at(f_pan, seg.panel[:, c], f_seg * seg.panel_w[:, c, None])
        mp = lat.colloc_G.mean(axis=0) if moment_point_G is None else np.asarray(moment_point_G, float)
        F = f_seg.sum(axis=0)
        Mo = np.cross(seg.mid_G - mp, f_seg).sum(axis=0)
        v_ref = mean_onset(lat, v_c) if v_ref_G is None else np.asarray(v_ref_G, float)
        di_strips = self._trefftz_drag(gamma, rho, v_ref)
        return SteadyResult(lattice=lat, gamma=gamma, normalwash=w, segments=seg,
                            segment_force_G=f_seg, panel_force_G=f_pan, total_force_G=F,
                            total_moment_G=Mo, moment_point_G=mp, rho=float(rho),
                            v_ref_G=v_ref, induced_drag_trefftz=float(di_strips.sum()),
                            induced_drag_trefftz_strips=di_strips)

    def _trefftz_drag(self, gamma, rho, v_ref_G):
        """Induced drag (S,) N of the strips of the modelled surfaces in the Trefftz plane
        normal to v_ref (trefftz_strip_drag of the trailing-edge circulations)."""
        return trefftz_strip_drag(self.lattice, gamma, rho, v_ref_G)


def mean_onset(lattice: Lattice, v_c):
    """(3,) mean of the onset velocities v_c (P, 3) at the collocation points; with the images of a
    mirror plane 'xz' the mean over the panels and their images (no y component): the Trefftz
    plane and the wake of a half model with its image are then those of the whole aircraft."""
    v = np.asarray(v_c, dtype=float).mean(axis=0)
    if lattice.mirror_plane == "xz":
        v[1] = 0.0
    return v


def trefftz_strip_drag(lattice: Lattice, gamma, rho, v_ref_G):
    """Induced drag (S,) N of the strips of ``lattice`` in the Trefftz plane normal to v_ref_G
    from the panel ring circulations gamma (P,): trefftz_induced_drag of the trailing-edge rows'
    circulations, each trailing-edge segment's drag added to its strip."""
    te_points, te_gamma, te_strip = [], [], []
    for s in lattice.surfaces:
        te_panels = np.arange(s.panel_slice.start, s.panel_slice.stop).reshape(s.n_chordwise, s.n_spanwise)[-1]
        te_points.append(s.te_ring_G)
        te_gamma.append(gamma[te_panels])
        te_strip.append(lattice.panel_strip[te_panels])
    D_segments = trefftz_induced_drag(te_points, te_gamma, rho, v_ref_G, lattice.mirror_plane)
    D = np.zeros(lattice.n_strips)
    np.add.at(D, np.concatenate(te_strip), D_segments)
    return D


def trefftz_induced_drag(te_points_G, te_gamma, rho, v_ref_G, mirror_plane=None):
    """Induced drag (sum K_s,) N of the trailing-edge segments of lifting surfaces in the Trefftz
    plane normal to v_ref_G: -rho/2 Gamma (v_induced . n) ds of each segment, the trailing vortices
    (of strengths the circulation jumps at the segment ends, the surface's free ends shed the
    end circulations) projected on that plane, with the images at y -> -y for mirror_plane 'xz'.

    te_points_G: per surface (K_s+1, 3) trailing-edge points, m; te_gamma: per surface (K_s,)
    circulations of the segments between them, m^2/s. Quadratic in the circulations."""
    ev = np.asarray(v_ref_G, dtype=float) / np.linalg.norm(v_ref_G)
    pts, strengths, segs = [], [], []
    for te, g_te in zip(te_points_G, te_gamma):
        te = np.asarray(te, dtype=float)
        g_te = np.asarray(g_te, dtype=float)
        tp = te - np.outer(te @ ev, ev)               # projection on the Trefftz plane
        gl = np.concatenate([[0.0], g_te])
        gr = np.concatenate([g_te, [0.0]])
        pts.append(tp)
        strengths.append(gl - gr)                      # downstream-directed trailing strength
        segs.append((tp[:-1], tp[1:], g_te))
    P = np.vstack(pts)
    Gm = np.concatenate(strengths)
    if mirror_plane == "xz":
        Pm = P.copy()
        Pm[:, 1] *= -1
        Pm = Pm - np.outer(Pm @ ev, ev)
        P = np.vstack([P, Pm])
        Gm = np.concatenate([Gm, -Gm])
    D = []
    for a, b, g in segs:
        mid = 0.5 * (a + b)
        r = mid[:, None, :] - P[None]
        r2 = np.einsum("qsi,qsi->qs", r, r)
        v = np.einsum("qs,qsi->qi", Gm[None] / (2 * np.pi * np.maximum(r2, 1e-300)),
                      np.cross(ev[None, None, :], r))
        nrm = np.cross(ev[None, :], b - a)             # (segment normal) x |dl|
        D.append(-0.5 * rho * g * np.einsum("qi,qi->q", v, nrm))
    return np.concatenate(D)


def solve_steady(lattice: Lattice, v_onset, rho, wake_direction=None, wake_length=None,
                 deflections=None, moment_point_G=None) -> SteadyResult:
    """One-shot steady solve (see :class:`SteadyVLM`). ``wake_direction`` defaults to the mean
    onset velocity direction at the collocation points."""
    if wake_direction is None:
        wake_direction = mean_onset(lattice, _onset_at(v_onset, lattice.colloc_G))
    op = SteadyVLM(lattice, wake_direction, wake_length, deflections)
    return op.solve(v_onset, rho, moment_point_G=moment_point_G)
