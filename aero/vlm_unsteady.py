"""Continuous-time state-space unsteady vortex-lattice model (linearised about a flat, frozen
wake and a steady onset flow).

Formulation (equivalent to Werter, De Breuker & Abdalla, IFASD 2015, thesis eqs. 5.7-5.8):
the states are the wake-ring circulations Gamma_w. Each wake ring column is a transport line
dGamma/dt + V dGamma/ds = 0 along the wake coordinate s (flat wake along the free stream,
convected at the free-stream speed V), semi-discretised with a finite-difference scheme on
the ring nodes (transport_matrices; default third order, non-uniform/stretched
spacing allowed) with the inflow value Gamma(0) = Gamma_TE, the circulation of the
trailing-edge bound ring (Kutta condition). The bound circulation is algebraic:
AIC_bb Gamma_b + AIC_bw Gamma_w = -w. Hence (K8/K9 of the thesis)  dGamma_w/dt = A Gamma_w + B w.

Loads (linear): circulatory Kutta-Joukowski force rho Gamma_seg (V_inf x dl) on the bound
segments plus the unsteady (added-mass) pressure term rho dGamma_p/dt A_p n_p on each ring's
part of the wing surface (Katz & Plotkin 2001, eq. 13.37); dGamma_b/dt follows from
dw/dt and dGamma_w/dt, so  y = C x + D u + E du/dt.

The effective trailing edge (docs/unsteady-lattice.md has the derivation and the
measurements). With uniform chordwise panels of length Delta the ring lattice (bound segments
on the panels' 1/4 lines, collocation on the 3/4 lines) is the midpoint discretisation of a
vortex sheet in cells of length Delta centred on the bound segments: the cells of the wing
end at the 3/4 line of the trailing-edge panel, Delta/4 ahead of the geometric trailing edge,
and there the wake begins: the first wake cell runs from that line to Delta behind it, its
vorticity lumped on the trailing-edge ring's rear segment. Wake ring k carries Gamma_TE
delayed by (k + 1) Delta / V, the circulation convected from that line to where ring k's
cells meet (the node convention of transport_matrices). Kelvin's theorem applied to the
lattice therefore sheds the wake at the 3/4 line, and the unsteady pressure term
rho d/dt int Phi dx (Phi the potential jump, the ring circulation) belongs on the wing up to
that line: each trailing-edge ring's wing part ends halfway between its bound and its
trailing segment. Integrating to the geometric trailing edge instead adds
rho (Delta/4) dGamma_TE/dt per unit span, a first-order lead of the lift (k / (2M) rad).
The second ingredient is the transport's accuracy next to the trailing edge: the first
ring's shed circulation Gamma_TE - Gamma_w0 = O(Delta) must have an O(Delta^3) error, which a
first-order start of the upwind scheme (order 2 has only the boundary upstream of the first
node) does not give; the third-order scheme on four nodes from the boundary on (the first
two nodes take one or two downstream nodes, the others three upstream) does. With both, the
2-D limit converges to Theodorsen and Sears at second order in M (tests/test_aero_unsteady.py, benchmarks/unsteady_lattice_2d.py:
largest error over plunge and pitch lift and moment and Sears, k = 0.05 ... 1: 2.9 / 0.66 /
0.15 % at M = 4 / 8 / 16, observed order 2.1); with either ingredient off, first order.
A, B and every steady result are independent of the effective trailing edge; it changes C,
D and E. Non-uniform (cosine) chordwise spacing has no such cell structure and stays first
order (about 1.4 - 2 % at M = 16).

Inputs: 'normalwash' (P values at the collocation points, m/s) or 'kinematics'
(u = [w_ref (S), w_slope (S)], see Lattice.kinematics_to_normalwash). Outputs: 'section'
(y = [F_n (S) N, M_ref (S) N m nose-up about e_span]) or 'full' (y = [F_G (3S, strip-major),
M_G (3S)] about the strip reference points, frame G).

Gusts: UnsteadyVLM.gust_state_space / gust_input_matrix / gust_normalwash take the gust
normalwash at every collocation point (exact gust penetration at panel level; fields in
aero.gust).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np
import scipy.linalg as sla

from ._blas import limited
from .errors import AeroInputError
from .lattice import Lattice
from .vlm_steady import aic_bound, aic_wake_grids, bound_segments, te_panel_indices


# --------------------------------------------------------------------------------------
# generic state space


@dataclass
class StateSpace:
    """Linear descriptor-free state space dx/dt = A x + B u, y = C x + D u + E du/dt.

    A (n,n), B (n,m), C (p,n), D (p,m), E (p,m); n may be 0 (quasi-steady). input_kind /
    output_kind describe u and y (see the producing model's docstring).
    """
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    E: np.ndarray
    input_kind: str = ""
    output_kind: str = ""

    @property
    def n_states(self):
        return self.A.shape[0]

    @property
    def n_inputs(self):
        return self.B.shape[1] if self.B.ndim == 2 else self.D.shape[1]

    def rhs(self, x, u):
        """dx/dt for state x (n,) and input u (m,)."""
        return self.A @ x + self.B @ u

    def output(self, x, u, du_dt):
        """y for state x, input u and its time derivative du_dt."""
        return self.C @ x + self.D @ u + self.E @ du_dt

    def steady_gain(self):
        """Static gain D - C A^-1 B (y for constant u after the transients)."""
        if self.n_states == 0:
            return self.D.copy()
        return self.D - self.C @ np.linalg.solve(self.A, self.B)

    def frequency_response(self, s):
        """Transfer matrix G(s) = C (sI - A)^-1 B + D + s E (p, m) at complex s (1/s)."""
        G = self.D + s * self.E
        if self.n_states:
            G = G + self.C @ np.linalg.solve(s * np.eye(self.n_states) - self.A, self.B)
        return G

    def at_flow(self, speed, density):
        """This state space of a model at unit speed and density (V = 1 m/s, rho = 1 kg/m^3) at
        `speed` (m/s) and `density` (kg/m^3): A and B scale with V, C and D with rho V, E with rho
        (the unsteady VLM's exact scaling with the flow of one direction)."""
        V, rho = float(speed), float(density)
        return StateSpace(V * self.A, V * self.B, rho * V * self.C, rho * V * self.D, rho * self.E,
                          self.input_kind, self.output_kind)

    def with_input_map(self, W, input_kind=""):
        """State space for the input u' with u = W u' (B W, D W, E W)."""
        return StateSpace(self.A, self.B @ W, self.C, self.D @ W, self.E @ W,
                          input_kind or self.input_kind, self.output_kind)

    def simulate(self, t, u, du_dt=None):
        """Crank-Nicolson time response from x(0) = 0 for inputs sampled at t (nt,), u (nt, m);
        du_dt (nt, m) defaults to finite differences of u. Returns (x (nt, n), y (nt, p))."""
        t = np.asarray(t, float)
        u = np.asarray(u, float)
        if du_dt is None:
            du_dt = np.gradient(u, t, axis=0)
        n = self.n_states
        x = np.zeros((t.size, n))
        if n:
            dt = np.diff(t)
            if not np.allclose(dt, dt[0]):
                raise AeroInputError("t: uniform time steps required")
            h = dt[0]
            lu = sla.lu_factor(np.eye(n) - 0.5 * h * self.A)
            Ap = np.eye(n) + 0.5 * h * self.A
            Bu = u @ self.B.T
            for i in range(t.size - 1):
                x[i + 1] = sla.lu_solve(lu, Ap @ x[i] + 0.5 * h * (Bu[i] + Bu[i + 1]))
        y = x @ self.C.T + u @ self.D.T + du_dt @ self.E.T
        return x, y


# --------------------------------------------------------------------------------------
# wake discretisation


@dataclass
class WakeSettings:
    """Wake discretisation of the unsteady VLM.

    length_chords: wake length in mean chords (default None: max(30, 5 x span / mean chord),
        span = extent of the lattice normal to the free stream, doubled with a mirror plane).
    first_panel_chords: length of the first wake panel in mean chords (default: the
        trailing-edge bound panel, 1/M for uniform chordwise spacing).
    growth: ratio of consecutive wake panel lengths (>= 1; default 1.05, geometric stretching).
    n_panels: number of wake panels; if given, overrides ``growth`` (solved so that the panels
        reach ``length_chords``; uniform if n_panels * first_panel >= length).
    convection_order: 1, 2 or 3 (default), order of the finite-difference transport scheme
        (transport_matrices: 1 and 2 upwind, 3 third order up to the trailing edge).
    panels: alias of ``n_panels`` (so that a keyword ``wake_panels`` maps onto it).
    effective_trailing_edge: integrate the unsteady pressure over each ring's part of the wing
        up to the lattice's effective trailing edge, the 3/4 line of the trailing-edge panels
        where the lattice's wake is shed (module docstring; default True). False integrates up
        to the geometric trailing edge (the plain lattice, first order in the chordwise count).
    trailing_edge_correction: former name of ``effective_trailing_edge`` (accepted; if both
        are given they must agree).
    """
    length_chords: Optional[float] = None
    first_panel_chords: Optional[float] = None
    growth: float = 1.05
    n_panels: Optional[int] = None
    convection_order: int = 3
    panels: Optional[int] = None
    effective_trailing_edge: bool = True
    trailing_edge_correction: Optional[bool] = None

    def __post_init__(self):
        if self.panels is not None:
            if self.n_panels is not None and self.n_panels != self.panels:
                raise AeroInputError("wake panels: n_panels and panels disagree")
            self.n_panels = self.panels
        if self.trailing_edge_correction is not None:
            self.effective_trailing_edge = self.trailing_edge_correction
            self.trailing_edge_correction = None


def wake_edges(length, first, growth=1.0, n_panels=None):
    """Panel edges (K+1,) from 0 to ``length`` (m) with first panel ``first`` (m)."""
    if not (length > 0 and first > 0):
        raise AeroInputError("wake length and first panel length must be > 0")
    if n_panels is not None:
        if n_panels < 1:
            raise AeroInputError("wake n_panels: must be >= 1")
        if n_panels * first >= length:
            return np.linspace(0.0, length, n_panels + 1)
        lo, hi = 1.0 + 1e-12, 10.0
        for _ in range(200):
            r = 0.5 * (lo + hi)
            tot = first * (r ** n_panels - 1) / (r - 1)
            lo, hi = (r, hi) if tot < length else (lo, r)
        d = first * r ** np.arange(n_panels)
    else:
        if growth < 1.0:
            raise AeroInputError("wake growth: must be >= 1")
        if growth == 1.0:
            K = max(1, int(np.ceil(length / first - 1e-9)))
            return np.linspace(0.0, length, K + 1)
        K = max(1, int(np.ceil(np.log(1 + length * (growth - 1) / first) / np.log(growth))))
        d = first * growth ** np.arange(K)
    e = np.concatenate([[0.0], np.cumsum(d)])
    return e * (length / e[-1])


def _fd_weights(xt, xs):
    """Weights w with f'(xt) ~ sum w_i f(xs_i) (exact for polynomials of degree len(xs)-1)."""
    xs = np.asarray(xs, float)
    n = xs.size
    V = np.vander(xs - xt, n, increasing=True).T      # V[p, i] = (x_i - xt)^p
    rhs = np.zeros(n)
    rhs[1] = 1.0
    return np.linalg.solve(V, rhs)


def _chordwise_panel_lengths(lattice):
    """(trailing-edge, mean) chordwise panel length (m) of a lattice, each the mean over the
    surfaces of the mean over their strips."""
    te = np.mean([np.linalg.norm(s.panel_grid_G[-1] - s.panel_grid_G[-2], axis=-1).mean() for s in lattice.surfaces])
    mean = np.mean([np.linalg.norm(s.panel_grid_G[-1] - s.panel_grid_G[0], axis=-1).mean() / s.n_chordwise
                    for s in lattice.surfaces])
    return float(te), float(mean)


def transport_matrices(edges, order=3, shift=None):
    """Semi-discretisation of dG/ds for the rings of a wake with ``edges`` (m).

    Ring k is represented at node s_k = (e_k + e_k+1)/2 + shift (default shift: half the
    first panel); the boundary value G_TE sits at s = 0.
    order 1 and 2: upwind finite differences on the node and the 1 or 2 nodes upstream (at
    the first node only the boundary is upstream, so order 2 is first order there).
    order 3 (default): third-order differences on four nodes, as far upstream as there are
    nodes: the node and three upstream, except at the first two nodes, which take the
    boundary and the first three nodes (one or two of them downstream). The scheme is thus
    third order up to the boundary: the shed circulation of the first wake ring,
    G_TE - G_0 = O(panel length), has a second-order relative error, which a first-order start
    would not give (module docstring).
    Returns (Wd (K,K), w0 (K,)) with dG/ds(s_k) ~ Wd @ G + w0 * G_TE.
    """
    e = np.asarray(edges, float)
    if order not in (1, 2, 3):
        raise AeroInputError("convection_order: must be 1, 2 or 3")
    # node of ring k: its centre shifted by half the first panel, so that for a uniform wake
    # ring k carries Gamma_TE delayed by (k+1) panel transit times: measured from the
    # lattice's effective trailing edge (the 3/4 point of the trailing-edge panel, module
    # docstring), the node is the point where ring k's vorticity cells meet.
    c = 0.5 * (e[:-1] + e[1:]) + (0.5 * (e[1] - e[0]) if shift is None else shift)
    K = c.size
    nodes = np.concatenate([[0.0], c])                 # index 0: boundary (Gamma_TE)
    Wd = np.zeros((K, K))
    w0 = np.zeros(K)
    for k in range(K):
        i = k + 1
        lo = max(0, i - order)
        hi = min(K, lo + 3) if order == 3 else i      # order 3: four nodes from the boundary on
        w = _fd_weights(nodes[i], nodes[lo:hi + 1])
        for m, wi in zip(range(lo, hi + 1), w):
            if m == 0:
                w0[k] += wi
            else:
                Wd[k, m - 1] += wi
    return Wd, w0


# --------------------------------------------------------------------------------------
# unsteady VLM


class UnsteadyVLM:
    """Continuous-time unsteady VLM of ``lattice`` in the onset flow ``V_inf_G`` (3,) m/s
    (air velocity relative to the undisturbed wing; a scalar speed means a stream along the
    mean strip chord direction) at density ``rho`` (kg/m^3).

    wake: :class:`WakeSettings`; convenience keywords ``wake_length_chords``, ``wake_panels``,
    ``wake_first_panel_chords``, ``wake_growth``, ``convection_order`` override its fields.
    deflections: reference control deflections {name: rad} (normals rotated).
    effective_trailing_edge (``trailing_edge_correction``, its former name): overrides the
    field of ``wake`` (default True, module docstring).
    """

    def __init__(self, lattice: Lattice, V_inf_G, rho, wake: Optional[WakeSettings] = None,
                 wake_length_chords=None, wake_panels=None, wake_first_panel_chords=None,
                 wake_growth=None, convection_order=None, deflections=None, effective_trailing_edge=None,
                 trailing_edge_correction=None):
        if not isinstance(lattice, Lattice):
            raise AeroInputError("lattice: must be an aero.lattice.Lattice")
        V = np.asarray(V_inf_G, float)
        if V.ndim == 0:                        # speed only: stream along the mean chord
            e_c = lattice.strip_e_chord_G.mean(axis=0)
            V = float(V) * e_c / np.linalg.norm(e_c)
        if V.shape != (3,) or not np.all(np.isfinite(V)) or np.linalg.norm(V) <= 0:
            raise AeroInputError("V_inf_G: must be a finite non-zero 3-vector (m/s)")
        if not (np.isfinite(rho) and rho > 0):
            raise AeroInputError("rho: must be > 0")
        ws = WakeSettings() if wake is None else WakeSettings(**vars(wake))
        for k, v in dict(length_chords=wake_length_chords, n_panels=wake_panels,
                         first_panel_chords=wake_first_panel_chords, growth=wake_growth,
                         convection_order=convection_order).items():
            if v is not None:
                setattr(ws, k, v)
        if effective_trailing_edge is not None and trailing_edge_correction is not None \
                and effective_trailing_edge != trailing_edge_correction:
            raise AeroInputError("effective_trailing_edge: trailing_edge_correction (its former name) disagrees")
        for v in (trailing_edge_correction, effective_trailing_edge):
            if v is not None:
                ws.effective_trailing_edge = v
        if ws.convection_order not in (1, 2, 3):
            raise AeroInputError("convection_order: must be 1, 2 or 3")
        if not isinstance(ws.effective_trailing_edge, (bool, np.bool_)):
            raise AeroInputError("effective_trailing_edge: must be true or false")
        self.lattice = lattice
        self.V_inf_G = V
        self.V = float(np.linalg.norm(V))
        self.e_V = V / self.V
        self.rho = float(rho)
        self.wake = ws
        cbar = lattice.mean_chord
        Mbar = np.mean([s.n_chordwise for s in lattice.surfaces])
        if ws.first_panel_chords is not None:
            first = ws.first_panel_chords * cbar
        else:
            # the first wake panel must be the trailing-edge panel (the delay convention of the
            # lumped-vortex lattice): the mean bound panel scaled by the ratio of the trailing-edge
            # panel to the mean chordwise panel (1 for uniform spacing; with cosine spacing the
            # mean bound panel made the unsteady lift diverge with the chordwise count)
            te, mean = _chordwise_panel_lengths(lattice)
            first = cbar / Mbar * te / mean
        if ws.length_chords is None:
            X = lattice.colloc_G - np.outer(lattice.colloc_G @ self.e_V, self.e_V)
            span = float(np.max(np.ptp(X, axis=0)))
            if lattice.mirror_plane == "xz":
                span = max(span, 2.0 * float(np.max(np.abs(lattice.colloc_G[:, 1]))))
            ws.length_chords = max(30.0, 5.0 * span / cbar)
        self.edges = wake_edges(ws.length_chords * cbar, first, ws.growth, ws.n_panels)
        self.K = self.edges.size - 1
        self.wake_grids = lattice.wake_grids(self.e_V, self.edges)
        self.normals_G = lattice.normals_G(deflections or {})
        self._assemble()

    # ---------------------------------------------------------------- assembly
    @limited
    def _assemble(self):
        self._assemble_circulation()
        lat, K, V = self.lattice, self.K, self.V
        nx = self.aic_bw.shape[1]
        # delay shift: half the trailing-edge bound panel length (mean over the surfaces)
        te_len = _chordwise_panel_lengths(lat)[0]
        self.Wd, self.w0 = transport_matrices(self.edges, self.wake.convection_order, 0.5 * te_len)
        # transport
        A_T = np.zeros((nx, nx))
        T0 = np.zeros((nx, self.te_idx.size))
        col = 0
        for s, xo in zip(lat.surfaces, self.x_offsets):
            Ns = s.n_spanwise
            A_T[xo:xo + K * Ns, xo:xo + K * Ns] = -V * np.kron(self.Wd, np.eye(Ns))
            rows = xo + np.arange(K)[:, None] * Ns + np.arange(Ns)[None, :]
            T0[rows, col + np.arange(Ns)[None, :]] = -V * self.w0[:, None]
            col += Ns
        self.A_T = A_T
        self.T0 = T0
        self.A = A_T + T0 @ self.Pb[self.te_idx]
        self.B = T0 @ self.Qb[self.te_idx]

    def _assemble_circulation(self):
        """The lattice's part of the model (the wake transport aside): influence coefficients,
        bound circulation Gamma_b = Pb x + Qb w, trailing-edge panels te_idx, the surfaces' state
        offsets and the section-load matrices G_circ, G_rate."""
        lat, K = self.lattice, self.K
        X, N = lat.colloc_G, self.normals_G
        P = lat.n_panels
        self.aic_bb = aic_bound(lat, X, N)
        self.aic_bw_blocks = aic_wake_grids(lat, X, N, self.wake_grids)   # (P, K, Ns) each
        self.aic_bw = np.hstack([b.reshape(P, -1) for b in self.aic_bw_blocks])
        self.lu_bb = sla.lu_factor(self.aic_bb)
        inv = sla.lu_solve(self.lu_bb, np.eye(P))
        self.Qb = -inv                                   # Gamma_b = Pb x + Qb w
        self.Pb = -inv @ self.aic_bw
        te_idx, x_off = [], []
        off = 0
        for s in lat.surfaces:
            te_idx.append(te_panel_indices(s))
            x_off.append(off)
            off += K * s.n_spanwise
        self.te_idx = np.concatenate(te_idx)
        self.x_offsets = x_off
        self.G_circ, self.G_rate = self._output_matrices("section")

    def _wing_part_geometry(self):
        """Area (P,) and centroid (P,3) of each ring's part of the wing surface: the ring itself,
        the trailing-edge rings cut at the effective trailing edge (the 3/4 line of the
        trailing-edge panels, halfway between the ring's bound and trailing segments) or, with
        effective_trailing_edge=False, at the geometric trailing edge."""
        areas, cents = [], []
        for s in self.lattice.surfaces:
            R = s.ring_grid_G.copy()
            R[-1] = 0.5 * (R[-2] + R[-1]) if self.wake.effective_trailing_edge else s.panel_grid_G[-1]
            A, B, C, D = R[:-1, :-1], R[:-1, 1:], R[1:, 1:], R[1:, :-1]
            areas.append((0.5 * np.linalg.norm(np.cross(C - A, B - D), axis=-1)).reshape(-1))
            cents.append((0.25 * (A + B + C + D)).reshape(-1, 3))
        return np.concatenate(areas), np.vstack(cents)

    def _output_matrices(self, outputs):
        """(G_circ, G_rate): y = G_circ Gamma_b + G_rate dGamma_b/dt."""
        lat, rho = self.lattice, self.rho
        S, P = lat.n_strips, lat.n_panels
        seg = bound_segments(lat)
        f = rho * np.cross(self.V_inf_G[None, :], seg.dl_G)        # force per unit Gamma_seg
        area, cent = self._wing_part_geometry()
        fr = rho * area[:, None] * self.normals_G                    # force per unit dGamma/dt
        ps = lat.panel_strip
        ny = 2 * S if outputs == "section" else 6 * S
        Gc = np.zeros((ny, P))
        Gr = np.zeros((ny, P))

        def rows_vals(strips, vec, arm):
            """rows (n, r) and values (n, r) of force vector ``vec`` at arm for strips."""
            if outputs == "section":
                Fn = np.einsum("ni,ni->n", vec, lat.strip_e_normal_G[strips])
                Mp = np.einsum("ni,ni->n", np.cross(arm, vec), lat.strip_e_span_G[strips])
                return np.stack([strips, S + strips], 1), np.stack([Fn, Mp], 1)
            Mv = np.cross(arm, vec)
            rows = np.concatenate([3 * strips[:, None] + np.arange(3)[None],
                                   3 * S + 3 * strips[:, None] + np.arange(3)[None]], 1)
            return rows, np.concatenate([vec, Mv], 1)

        for c in range(2):
            st = seg.strip[:, c]
            w = seg.strip_w[:, c]
            rows, vals = rows_vals(st, f * w[:, None], seg.mid_G - lat.strip_ref_G[st])
            for sign, idx in ((1.0, seg.plus), (-1.0, seg.minus)):
                ok = idx >= 0
                r = rows[ok]
                v = sign * vals[ok]
                np.add.at(Gc, (r, np.repeat(idx[ok][:, None], r.shape[1], 1)), v)
        rows, vals = rows_vals(ps, fr, cent - lat.strip_ref_G[ps])
        np.add.at(Gr, (rows, np.repeat(np.arange(P)[:, None], rows.shape[1], 1)), vals)
        return Gc, Gr

    # ---------------------------------------------------------------- public
    @limited
    def state_space(self, inputs="normalwash", outputs="section") -> StateSpace:
        """Matrices of the model (see module docstring for ``inputs``/``outputs``)."""
        if outputs == "section":
            Gc, Gr = self.G_circ, self.G_rate
        elif outputs == "full":
            Gc, Gr = self._output_matrices("full")
        else:
            raise AeroInputError("outputs: must be 'section' or 'full'")
        GrPb = Gr @ self.Pb
        C = Gc @ self.Pb + GrPb @ self.A
        D = Gc @ self.Qb + GrPb @ self.B
        E = Gr @ self.Qb
        ss = StateSpace(self.A, self.B, C, D, E, "normalwash", outputs)
        if inputs == "normalwash":
            return ss
        if inputs == "kinematics":
            return ss.with_input_map(self.lattice.kinematics_to_normalwash(), "kinematics")
        raise AeroInputError("inputs: must be 'normalwash' or 'kinematics'")

    def kinematics_map(self):
        """W (P, 2S) from section kinematics [w_ref (S), w_slope (S)] to normalwash."""
        return self.lattice.kinematics_to_normalwash()

    def normalwash_per_deflection(self, name):
        """(w_delta (P,), w_delta_rate (P,)): normalwash per rad of control deflection and per
        rad/s of deflection rate (rotation of the flap panels about the hinge line)."""
        lat = self.lattice
        dn = lat.dnormal_ddeflection(name)
        w_d = dn @ self.V_inf_G
        mask = lat.control_masks[name]
        cs = next(c for c in lat.control_surfaces if c.name == name)
        s = lat.panel_strip
        xi = np.einsum("pi,pi->p", lat.colloc_G - lat.strip_ref_G[s], lat.strip_e_chord_G[s])
        xh = (cs.hinge_fraction - lat.strip_ref_fraction[s]) * lat.strip_chord[s]
        w_r = np.where(mask, xi - xh, 0.0)
        return w_d, w_r

    def state_matrix_structure(self):
        """A as aero.model_reduction.SparsePlusLowRank: the wake's transport A_T (sparse) plus the
        feedback of the trailing-edge bound circulation, T0 Pb[te] (rank: the trailing-edge panels)."""
        import scipy.sparse as sp
        from .model_reduction import SparsePlusLowRank
        return SparsePlusLowRank(sp.csc_matrix(self.A_T), self.T0, self.Pb[self.te_idx])

    def mirror_permutations(self, rtol=1e-9):
        """(p_x, p_u, p_y) index permutations of the states, the collocation normalwash inputs and
        the section outputs onto their mirror images in the plane y = 0 (state i of the mirrored
        flow is state p_x[i] of this one), or None when the lattice, the flow or the model is not
        mirror-symmetric there to rtol (relative to the lattice's size and each matrix's largest
        entry) or has images already (a half lattice). The wake states of a spanwise column
        follow its trailing-edge panel."""
        lat = self.lattice
        if lat.mirror_plane is not None or abs(self.e_V[1]) > rtol:
            return None
        size = float(np.max(np.ptp(lat.colloc_G, axis=0))) or 1.0

        def matching(points):
            mirrored = points * np.array([1.0, -1.0, 1.0])
            d = np.linalg.norm(points[None, :, :] - mirrored[:, None, :], axis=-1)
            j = np.argmin(d, axis=1)
            ok = d[np.arange(len(points)), j].max() <= rtol * size and np.array_equal(np.sort(j), np.arange(len(j)))
            return j if ok else None

        p_u = matching(lat.colloc_G)
        p_s = matching(lat.strip_ref_G)
        if p_u is None or p_s is None:
            return None
        # wake column of each trailing-edge panel, in state order: state xo + k Ns + j
        column_panel = self.te_idx
        column_of_panel = {int(q): c for c, q in enumerate(column_panel)}
        if any(int(p_u[q]) not in column_of_panel for q in column_panel):
            return None
        p_col = np.array([column_of_panel[int(p_u[q])] for q in column_panel])
        starts = np.concatenate([[xo] * s.n_spanwise for s, xo in zip(lat.surfaces, self.x_offsets)])
        local = np.concatenate([np.arange(s.n_spanwise) for s in lat.surfaces])
        widths = np.concatenate([[s.n_spanwise] * s.n_spanwise for s in lat.surfaces])
        k = np.arange(self.K)[:, None]
        index = starts[None, :] + k * widths[None, :] + local[None, :]          # (K, columns)
        p_x = np.empty(self.A.shape[0], dtype=int)
        p_x[index.reshape(-1)] = index[:, p_col].reshape(-1)
        n_out = self.G_circ.shape[0]
        if n_out % lat.n_strips:
            return None
        p_y = np.concatenate([b * lat.n_strips + p_s for b in range(n_out // lat.n_strips)])

        def symmetric(M, rows, cols):
            scale = float(np.max(np.abs(M))) or 1.0
            return float(np.max(np.abs(M[np.ix_(rows, cols)] - M))) <= rtol * scale

        if not (symmetric(self.A, p_x, p_x) and symmetric(self.B, p_x, p_u)
                and symmetric(self.G_circ @ self.Pb, p_y, p_x)):
            return None
        return p_x, p_u, p_y

    def rhs(self, x, w):
        """dx/dt for wake state x and collocation normalwash w, using the sparse structure
        (cheaper than the dense A for large wakes)."""
        gb = self.Pb @ x + self.Qb @ w
        lat = self.lattice
        out = self.T0 @ gb[self.te_idx]
        for s, xo in zip(lat.surfaces, self.x_offsets):
            Ns = s.n_spanwise
            X = x[xo:xo + self.K * Ns].reshape(self.K, Ns)
            out[xo:xo + self.K * Ns] += (-self.V * (self.Wd @ X)).reshape(-1)
        return out

    def output(self, x, w, dw_dt, outputs="section"):
        """y for wake state x, normalwash w and its rate dw_dt using the structure
        (y = G_circ Gamma_b + G_rate dGamma_b/dt, dGamma_b/dt = Pb dx/dt + Qb dw/dt)."""
        if outputs == "section":
            Gc, Gr = self.G_circ, self.G_rate
        else:
            Gc, Gr = self._output_matrices("full")
        gb = self.Pb @ x + self.Qb @ w
        gbd = self.Pb @ self.rhs(x, w) + self.Qb @ dw_dt
        return Gc @ gb + Gr @ gbd

    def bound_circulation(self, x, w):
        """Bound ring circulations (P,) for wake state x and normalwash w."""
        return self.Pb @ x + self.Qb @ w

    @limited
    def frequency_response(self, s_values, inputs="normalwash", outputs="section", u=None):
        """Transfer matrices (ns, p, m) at complex s (1/s) via the column structure of the wake
        (one P x P solve per frequency); equals StateSpace.frequency_response. If ``u`` (m,)
        is given returns (ns, p) responses to that input vector."""
        lat = self.lattice
        P = lat.n_panels
        if outputs == "section":
            Gc, Gr = self.G_circ, self.G_rate
        else:
            Gc, Gr = self._output_matrices("full")
        Win = np.eye(P) if inputs == "normalwash" else lat.kinematics_to_normalwash()
        rhs = Win if u is None else (Win @ u)[:, None]
        out = []
        for s in np.atleast_1d(s_values):
            h = np.linalg.solve(s * np.eye(self.K) + self.V * self.Wd, -self.V * self.w0)
            A_eff = self.aic_bb.astype(complex)
            for sf, blk in zip(lat.surfaces, self.aic_bw_blocks):
                A_eff[:, te_panel_indices(sf)] += np.einsum("pkj,k->pj", blk, h)
            gb = -np.linalg.solve(A_eff, rhs)
            y = (Gc + s * Gr) @ gb
            out.append(y[:, 0] if u is not None else y)
        return np.array(out)

    # ---------------------------------------------------------------- gusts
    def gust_points(self):
        """(colloc_G (P,3) m, normals_G (P,3)): where the gust normalwash inputs are sampled
        (every bound panel's collocation point, so gust penetration is exact at panel level)."""
        return self.lattice.colloc_G, self.normals_G

    def gust_input_matrix(self):
        """N_g (P, 3P): gust normalwash w_g = N_g v_g at the collocation points from the gust
        air-velocity vectors v_g (P,3) flattened point-major (m/s); w_g = v_g . n_p enters the
        model exactly like the kinematic normalwash (u of state_space(inputs='normalwash'))."""
        P = self.lattice.n_panels
        Ng = np.zeros((P, 3 * P))
        Ng[np.arange(P)[:, None], 3 * np.arange(P)[:, None] + np.arange(3)[None]] = self.normals_G
        return Ng

    def gust_state_space(self, outputs="section", with_kinematics=True) -> StateSpace:
        """State space with the gust normalwash w_g (P) at the collocation points as input
        (and dw_g/dt through E); with_kinematics: u = [w_ref (S), w_slope (S), w_g (P)], the
        section kinematics and the gust sharing the wake states."""
        ss = self.state_space("normalwash", outputs)
        if not with_kinematics:
            return StateSpace(ss.A, ss.B, ss.C, ss.D, ss.E, "gust normalwash", outputs)
        W = np.hstack([self.lattice.kinematics_to_normalwash(), np.eye(self.lattice.n_panels)])
        return ss.with_input_map(W, "kinematics+gust normalwash")

    def gust_normalwash(self, gust, t):
        """(w_g (nt, P), dw_g/dt (nt, P)) m/s, m/s^2 of a gust field (aero.gust) at the
        collocation points for times t (nt,) s, convected with this model's V_inf_G."""
        r, n = self.gust_points()
        return gust.normalwash_history(t, r, n, self.V_inf_G)
