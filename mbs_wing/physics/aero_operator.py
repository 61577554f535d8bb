"""The aerodynamic operator of a member: per flow condition (FlowCondition) a StateSpace
(u = [w_ref, w_slope], y = [F_n, M_p] per strip), its steady gain and the loads of its outputs
on the strips; on a geometry it knows (GeometricOperator).

`GeometricOperator(geometry, build, rule)` calls `build(sections)` (an aero provider, e.g.
aero.interface.vlm_operator) on the reference stations and, under the 'deformed' rule, again on a
deformed state's stations whenever they lie more than `rule.tolerance` mean chords (largest
panel-corner displacement) from the ones it was built on (`follow`). Everything else (lattice,
steady_gain, normalwash_state_space, gust_points, reduction, model...) is the current provider's.

`OperatorCache(operator, n_strips).at(flow)` gives the FlowOperator of a flow condition: the
operator's matrices at that flow (steady gain at once, the state space and the gust state space
when first used) and the strip loads of its outputs. It is kept for the last two conditions (a
state space of a full wake is large) under the key (geometry, speed, density, flow direction): `geometry` is the operator's rebuild count (0
for an operator that does not depend on the geometry), so a rebuilt lattice never meets the
matrices of the old one; the gust field of a condition does not enter them.
"""
from dataclasses import dataclass
from functools import cached_property
from typing import Callable, Optional

import numpy as np

from .aero_geometry import GeometryRule, MemberGeometry, StripFrames, cross, remember
from ..errors import InputError


@dataclass(frozen=True)
class FlowCondition:
    """Uniform onset flow: speed (m/s, true airspeed), density (kg/m^3), direction_G (3,) unit
    vector of the air velocity relative to the ground-fixed model frame, gust: optional
    f(t, r_G (N, 3)) -> (N, 3) extra air velocity in G (m/s). A value: a new condition is made
    with dataclasses.replace."""

    speed: float
    density: float
    direction_G: tuple = (1.0, 0.0, 0.0)
    gust: Optional[Callable] = None

    def validate(self, where="flow"):
        if not (np.isfinite(self.speed) and self.speed > 0):
            raise InputError(f"{where}.speed", f"must be > 0, got {self.speed!r}")
        if not (np.isfinite(self.density) and self.density > 0):
            raise InputError(f"{where}.density", f"must be > 0, got {self.density!r}")

    @cached_property
    def velocity_G(self):
        """(3,) onset air velocity in G, m/s."""
        d = np.asarray(self.direction_G, dtype=float)
        v = self.speed * d / np.linalg.norm(d)
        v.flags.writeable = False
        return v


def _checked_square(matrix, n_strips, what="D"):
    if matrix.shape != (2 * n_strips, 2 * n_strips):
        raise InputError("aero.operator", f"{what} must be {2 * n_strips} square for {n_strips} strips, "
                                          f"got {matrix.shape}")
    return matrix


class FlowOperator:
    """The aerodynamic operator at one flow condition (module docstring); replaced, not changed,
    when the flow or the geometry changes.

    D_ss (2N, 2N): the steady gain (the provider's steady_gain(flow) when it has one: a trim sets
    many flows and needs only this, the state space with its balanced wake reduction is the
    expensive part); ss: the state space (built on first use); reduction: its balanced reduction
    info or None. kutta_joukowski: the loads of the outputs are Kutta-Joukowski's with the local
    relative air velocity (operators on the deformed geometry, strip_loads_G)."""

    def __init__(self, operator, flow: FlowCondition, n_strips):
        flow.validate()
        self.operator, self.flow, self.n_strips = operator, flow, n_strips
        self._gust = {}
        steady_gain = getattr(operator, "steady_gain", None)
        self.D_ss = _checked_square(self.ss.steady_gain() if steady_gain is None
                                    else np.asarray(steady_gain(flow), dtype=float), n_strips)

    @cached_property
    def ss(self):
        ss = self.operator(self.flow)
        _checked_square(ss.D, self.n_strips)
        self.reduction = getattr(self.operator, "reduction", None)
        return ss

    def gust_state_space(self, kind, n_chord):
        """Gust state space (B_g, D_g, E_g sharing the lag / wake states of ss): 'vlm' the
        operator's normalwash state space, 'strip' StripTheory.gust_state_space ('chordwise',
        n_chord points per strip)."""
        key = (kind, int(n_chord))
        if key not in self._gust:
            if kind == "vlm":
                gss = self.operator.normalwash_state_space(self.flow)
            else:
                gss = self.operator.model.gust_state_space(self.flow.speed, self.flow.density, int(n_chord),
                                                           model="chordwise")
            if gss.A.shape != self.ss.A.shape or not np.allclose(gss.A, self.ss.A, rtol=1e-12, atol=0.0):
                raise InputError("gust", "the gust state space does not share the lag states of the aerodynamic operator")
            self._gust[key] = gss
        return self._gust[key]

    # ----------------------------------------------------------------- loads of the outputs
    @property
    def kutta_joukowski(self):
        """True when the strip loads are Kutta-Joukowski's with the local relative air velocity
        (operators on the deformed geometry): rho Gamma ((V_air - v) x dl) on a strip's spanwise
        bound segments, whose linear operator output is the normal force rho Gamma (V . c) |dl|.
        The strip force is then F_n / (V . c) ((V_air - v) x e_p): along the normal scaled by
        (V_air - v) . c / (V . c), and a chordwise part -F_n w_ref / (V . c) (leading-edge
        suction), so that the force is perpendicular to the local relative air velocity; the
        moment is scaled like the normal force (the chordwise part acts on the chord line).
        Otherwise (strip theory, the 'reference' rule) the force acts along the deformed normal."""
        rule = getattr(self.operator, "rule", None)
        return rule is not None and rule.geometry == "deformed"

    @property
    def trefftz_drag(self):
        """True when the operator asks for the Trefftz-plane induced drag of its circulation
        ([aero.vlm] induced_drag 'trefftz'), with Kutta-Joukowski loads."""
        return self.kutta_joukowski and getattr(self.operator, "induced_drag", "near_field") == "trefftz"

    def relative_speed_scaled(self, y, frames: StripFrames, V_rel):
        """y (2N,) scaled per strip by (V_air - v) . c / (V . c) with Kutta-Joukowski loads (V_rel
        (N, 3) = V_air - v), else y."""
        if not self.kutta_joukowski:
            return y
        factor = np.einsum("ij,ij->i", V_rel, frames.chord_G) / (frames.chord_G @ self.flow.velocity_G)
        return y * np.concatenate([factor, factor])

    def strip_loads_G(self, y, frames: StripFrames, V_rel, induced_drag=False):
        """(F, M) (N, 3) in G of outputs y (2N,) on the strips of `frames` with relative air
        velocities V_rel (N, 3; used by Kutta-Joukowski loads only): F_n along the normal and M_p about the pitch axis, or with
        Kutta-Joukowski loads the force F_n (V_rel x e_p) / (V . c) and the moment scaled by
        V_rel . c / (V . c), plus with induced_drag each strip's Trefftz-plane induced drag along
        the free stream."""
        N = self.n_strips
        e_p = frames.pitch_axis_G
        if not self.kutta_joukowski:
            return y[:N, None] * frames.normal_G, y[N:, None] * e_p
        V_c = frames.chord_G @ self.flow.velocity_G
        F = (y[:N] / V_c)[:, None] * cross(V_rel, e_p)
        M = (y[N:] * np.einsum("ij,ij->i", V_rel, frames.chord_G) / V_c)[:, None] * e_p
        if induced_drag:
            F = F + self.induced_drag(y, frames)[:, None] * (self.flow.velocity_G / self.flow.speed)[None, :]
        return F, M

    def chordwise_load_part(self, y, u, frames: StripFrames):
        """F_c (N,) the chordwise force (along c) of outputs y (2N,) at strip inputs u (2N,) of a
        strip at rest: -F_n w_ref / (V . c) with Kutta-Joukowski loads (leading-edge suction),
        else zeros."""
        N = self.n_strips
        if not self.kutta_joukowski:
            return np.zeros(N)
        return -y[:N] * u[:N] / (frames.chord_G @ self.flow.velocity_G)

    def induced_drag(self, y, frames: StripFrames, lattice=None):
        """D (N,) N: the Trefftz-plane induced drag (aero.vlm_steady.trefftz_induced_drag, plane
        normal to the free stream) of the strip circulations of outputs y (2N,), shed from the
        trailing edge of the operator's lattice (or `lattice`): quadratic in y. A strip's
        circulation is Gamma = F_n / (rho (V . c) b) (Kutta-Joukowski on its spanwise bound
        segments), b the length of its trailing-edge segments (the panels' span, tip inset included)."""
        from aero.vlm_steady import trefftz_induced_drag
        lattice = self.operator.lattice if lattice is None else lattice
        N = self.n_strips
        flow = self.flow
        te_points, te_strip = [], []
        width = np.zeros(N)
        for s in lattice.surfaces:
            te_panels = np.arange(s.panel_slice.start, s.panel_slice.stop).reshape(s.n_chordwise, s.n_spanwise)[-1]
            strips = lattice.panel_strip[te_panels]
            te_points.append(s.te_ring_G)
            te_strip.append(strips)
            np.add.at(width, strips, np.linalg.norm(np.diff(s.te_ring_G, axis=0), axis=1))
        gamma = y[:N] / (flow.density * (frames.chord_G @ flow.velocity_G) * width)
        te_gamma = [gamma[strips] for strips in te_strip]
        D_segments = trefftz_induced_drag(te_points, te_gamma, flow.density, flow.velocity_G, lattice.mirror_plane)
        D = np.zeros(N)
        np.add.at(D, np.concatenate(te_strip), D_segments)
        return D

    def induced_drag_jacobian(self, y, frames: StripFrames):
        """dD/dF_n (N, N) of induced_drag at outputs y: central differences of the quadratic
        (exact to round-off)."""
        N = self.n_strips
        J = np.zeros((N, N))
        h = max(float(np.abs(y[:N]).max()), 1.0) * 1e-3
        for k in range(N):
            dy = np.zeros_like(y)
            dy[k] = h
            J[:, k] = (self.induced_drag(y + dy, frames) - self.induced_drag(y - dy, frames)) / (2 * h)
        return J


class OperatorCache:
    """FlowOperators of an operator (callable flow -> StateSpace, optionally with steady_gain,
    rule, follow ...: a GeometricOperator or an aero provider) for `n_strips` strips, kept for the
    last `size` keys (geometry, speed, density, flow direction) (module docstring)."""

    def __init__(self, operator, n_strips, size=2):
        self.operator, self.n_strips, self.size = operator, n_strips, size
        self._cache = {}

    def key(self, flow: FlowCondition):
        return (int(getattr(self.operator, "rebuilds", 0)), float(flow.speed), float(flow.density),
                tuple(np.asarray(flow.direction_G, dtype=float).tolist()))

    def at(self, flow: FlowCondition) -> FlowOperator:
        """The FlowOperator of `flow`'s key (its `flow` the first condition of that key: the
        operator uses the speed, density and direction only)."""
        flow.validate()
        key = self.key(flow)
        cached = self._cache.get(key)
        if cached is None:
            cached = FlowOperator(self.operator, flow, self.n_strips)
            remember(self._cache, key, cached, self.size)
        return cached


class GeometricOperator:
    """Aerodynamic operator of a member built on a geometry (module docstring)."""

    def __init__(self, geometry: MemberGeometry, build, rule: GeometryRule = GeometryRule(), where="aero.vlm"):
        rule.validate(where)
        self.geometry = geometry
        self.rule = rule
        self.where = where
        self._build = build
        self.sections = geometry.reference
        self.built_at = 0.0
        self.rebuilds = 0
        self._provider = build(self.sections)

    def __call__(self, flow):
        return self._provider(flow)

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        return getattr(self._provider, name)

    @property
    def info(self):
        """{aero_geometry: 'reference' | 'deformed' (the geometry of the current operator),
        geometry_rule, rebuild_tolerance (mean chords), built_at_displacement (mean chords: the
        largest panel-corner displacement of its geometry from the reference), rebuilds}."""
        return {"aero_geometry": "deformed" if self.built_at > 0.0 else "reference",
                "geometry_rule": self.rule.geometry, "rebuild_tolerance": float(self.rule.tolerance),
                "built_at_displacement": float(self.built_at), "rebuilds": int(self.rebuilds)}

    def moved(self, sections):
        """Largest panel-corner displacement (mean chords) of `sections` from the operator's geometry."""
        return self.geometry.displacement(sections, self.sections)

    def follow(self, sections, where=None):
        """Rebuild on `sections` if the rule is 'deformed' and they moved by more than the tolerance
        (LatticeFoldError if they fold the lattice). Returns True when rebuilt."""
        if self.rule.geometry != "deformed" or self.moved(sections) <= self.rule.tolerance:
            return False
        self.geometry.check_folds(sections, where or self.where)
        self._provider = self._build(sections)
        self.sections = sections
        self.built_at = self.geometry.displacement(sections)
        self.rebuilds += 1
        return True

    def lattice_on(self, sections):
        """The lattice of the operator built on `sections`, leaving this operator as it is."""
        return self._build(sections).lattice

    def steady_gain_on(self, sections, flow):
        """Steady gain (2N, 2N) of the operator built on `sections` at `flow`, leaving this operator
        as it is (the geometric derivatives of a linearisation)."""
        return np.asarray(self._build(sections).steady_gain(flow), dtype=float)
