"""Aerodynamic loads on an Exudyn beam member through load user functions.

Strips are the beam elements of a member; each strip's aerodynamic force and moment act at the
element midpoint on the reference axis (a MarkerBodyRigid there), so the load transfer is the
beam's own virtual-work-consistent one and conserves total force and moment (tested).

Kinematics per strip j, from the deformed section frame at the element midpoint
(n = z_S section normal, c = -y_S chord direction leading to trailing edge, e_p = n x c the
nose-up pitch axis):
    w_ref_j   = (V_air(r_j) - v_j) . n_j      normalwash at the reference axis, m/s
    w_slope_j = omega_j . e_p_j               chordwise normalwash gradient (pitch rate), 1/s
so that w(xi) = w_ref + xi w_slope at xi aft of the reference axis. The aerodynamic model is a
linear state space in u = [w_ref (N), w_slope (N)] with outputs y = [F_n (N), M_p (N)]: normal
force along n (N) and nose-up moment about the reference axis (N m) per strip:
    dx/dt = A x + B u,   y = C x + D u + E du/dt.
For an operator on the deformed geometry the strip force is Kutta-Joukowski's, perpendicular to the
strip's relative air velocity V_rel = V_air - v: F = F_n (V_rel x e_p) / (V . c), its normal
part scaled by the chordwise relative air speed and a chordwise part -F_n w_ref / (V . c), the
leading-edge suction (strip_loads_G), plus ([aero.vlm] induced_drag 'trefftz') each strip's
Trefftz-plane induced drag along the free stream (induced_drag); strip theory and the reference
rule apply F_n along n.
Geometric nonlinearity enters through the exact kinematics, the rotation of the loads with
the deformed sections and, for an operator that follows the deformed geometry (the VLM's
GeometricOperator, [aero.vlm] geometry = 'deformed'), the lattice itself: `follow_geometry`
rebuilds the operator on the member's current shape when it moved by more than the operator's
tolerance (static solutions iterate it to their own shape, linearisations use the operator of
their state); `aero_geometry` says which geometry the operator belongs to. Strip theory's
operator does not depend on the geometry. The parts: aero_geometry (the stations of a state),
aero_operator (the operator on a geometry), this module (Exudyn loads and states).
"""
from contextlib import contextmanager
from functools import cached_property
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np
import exudyn as exu
import exudyn.itemInterface as eii

from ..errors import InputError

OVT = exu.OutputVariableType
CFG = exu.ConfigurationType
PYTHON_STATE_MATRIX_ABOVE = 100   # aerodynamic states above which A x is formed in the rhs user function


@dataclass
class FlowCondition:
    """Uniform onset flow: speed (m/s, true airspeed), density (kg/m^3), direction_G (3,) unit
    vector of the air velocity relative to the ground-fixed model frame, gust: optional
    f(t, r_G (N, 3)) -> (N, 3) extra air velocity in G (m/s)."""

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
        """(3,) onset air velocity in G, m/s (a condition is replaced, not changed, so it is kept)."""
        d = np.asarray(self.direction_G, dtype=float)
        v = self.speed * d / np.linalg.norm(d)
        v.flags.writeable = False
        return v


def cross(a, b):
    """Row-wise cross product of (..., 3) arrays (np.cross's axis handling costs more than the
    product for the few strips of a time step)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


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


class AeroCoupling:
    """Aerodynamic loads on one member of a BeamModel.

    model: BeamModel (built). member: member name. flow: FlowCondition. operator: callable
    (flow) -> aero StateSpace (u = [w_ref, w_slope], y = [F_n, M_p]) for the member's strips (the strips are its elements, root to tip).
    chord: (N,) chord of each strip, m (or one number), used for section coefficients and
    reports; reference_length: the length scaling pitch in flight-mode shares (default: the
    width-weighted mean strip chord), m.
    Modes (read-only `mode`, switched with the `aero_mode` context manager): 'steady'
    (y = D_ss u, static and quasi-steady dynamics), 'frozen' (y held at y_frozen, rotating with
    the sections: used for the geometric stiffness of the steady loads), 'off' (no aerodynamic
    load); `enable_unsteady()` makes 'unsteady' (Exudyn aero states) the base mode. In static
    solves the loads are ramped with the load factor, which steps the dynamic pressure.

    steady_model: optional nonlinear steady aerodynamics f(coupling, frames, V_rel (N, 3),
    w_slope (N,)) -> (F_G (N, 3), M_G (N, 3)) about the strip points (dynamic pressure of the
    local flow, lift perpendicular to it, zero-lift angle, cm0, profile drag, flap
    `flap_deflection` (N,) rad): then 'steady' uses it and 'unsteady' adds the linear unsteady
    increment C x + (D - D_ss) u + E du/dt to it; without it the steady loads are D_ss u."""

    def __init__(self, model, member, flow: FlowCondition, operator: Callable, steady_model: Callable = None,
                 chord=1.0, reference_length=None):
        flow.validate()
        if member not in model.members:
            raise InputError("aero.member", f"unknown member {member!r}; members are {sorted(model.members)}")
        self.model = model
        self.member = member
        self.handle = model.members[member]
        self.flow = flow
        self.operator = operator
        self.n_strips = len(self.handle.elements)
        self._mode = "steady"
        self.chord = np.broadcast_to(np.asarray(chord, dtype=float), (self.n_strips,)).copy()
        if not np.all(np.isfinite(self.chord) & (self.chord > 0)):
            raise InputError("aero.chord", f"must be > 0 at every strip, got min {self.chord.min():g}")
        widths = self.handle.axis.element_lengths
        self.reference_length = float(np.sum(self.chord * widths) / np.sum(widths)) if reference_length is None \
            else float(reference_length)
        self.steady_model = steady_model
        self._section_polar = None
        self.section_polar_state = None
        self.flap_deflection = np.zeros(self.n_strips)
        self.flap_schedule = None
        self.y_frozen = np.zeros(2 * self.n_strips)
        self.gust = None
        self.gust_ss = None
        self.gust_kind = None
        self.set_flow(flow)
        self._cache_key = None
        self._cache_loads = None
        self._rhs_cache = {}
        self._frames_cache = {}
        self._zero_loads = (np.zeros((self.n_strips, 3)), np.zeros((self.n_strips, 3)))
        self._jacobian_cache = {}   # state, flow direction, coordinates -> strip-input Jacobians per unit speed
        self.evaluations = 0
        self.ode1_node = None
        self.added_mass_object = None
        self.lattice_tracker = None   # time runs on a lattice that follows the wing (enable_unsteady)
        self.point_drags = (np.zeros(0, int), np.zeros((0, 3)), np.zeros(0))
        self._add_loads()
        model.assemble()

    def invalidate_caches(self):
        """Forget the last loads and aerodynamic-state rhs (the mode, flow, gust or flap changed)."""
        self._cache_key = None
        self._rhs_cache = {}
        self._gust_cache = None

    @property
    def ss(self):
        """The aerodynamic state space (aero StateSpace: u = [w_ref, w_slope], y = [F_n, M_p]) at
        the current flow, from the operator on first use after set_flow."""
        if self._ss is None:
            ss = self.operator(self.flow)
            if ss.D.shape != (2 * self.n_strips, 2 * self.n_strips):
                raise InputError("aero.operator", f"D must be {2 * self.n_strips} square for {self.n_strips} strips, "
                                                  f"got {ss.D.shape}")
            self._ss = ss
            self._ss_reduction = getattr(self.operator, "reduction", None)
        return self._ss

    @property
    def state_reduction(self):
        """The balanced reduction of the aerodynamic states at the current flow (dict: full_states,
        states, method, tolerance, relative_error_bound; see aero.interface.vlm_operator), or None
        when every state is kept."""
        self.ss   # builds the state space (and its reduction) of the current flow
        info = self._ss_reduction
        return None if info is None else {k: (float(v) if isinstance(v, float) else v) for k, v in info.items()}

    @property
    def section_polar(self):
        """Viscous section-lift correction of the steady loads (aero.section_polar.SectionPolar) or
        None. With one, every 'steady' evaluation scales each strip's F_n and M_p by
        cl_polar(alpha_eff, Re) / cl_inv (SHARPy's PolarCorrection: alpha_eff = alpha_0 +
        cl_inv / a_inv from the strip's inviscid lift coefficient cl_inv = F_n / (q c w), q and
        Re of its in-plane relative air speed, w the element length); the frozen loads of a
        linearisation follow the corrected static state; the unsteady state space stays inviscid,
        so the time domain refuses it. Nonlinear steady models (free flight) are not corrected."""
        return self._section_polar

    @section_polar.setter
    def section_polar(self, polar):
        if polar is not None and self.steady_model is not None:
            raise InputError("aero.section_polar", "the viscous section-lift correction applies to the linear "
                                                   "steady loads (clamped wings), not to free flight's nonlinear model")
        if polar is not None and self.ode1_node is not None:
            raise InputError("aero.section_polar", "the viscous section-lift correction applies to steady loads "
                                                   "only; the time domain uses the inviscid state space")
        self._section_polar = polar
        self.section_polar_state = None
        self.invalidate_caches()

    def _viscous_section_lift(self, y, frames, t):
        """y (2N,) of the inviscid steady loads scaled per strip by the section polar; records
        section_polar_state = {factor, alpha_eff_deg, reynolds, clamped} (each (N,))."""
        polar = self._section_polar
        frames = frames or self.frames()
        V_rel = self.air_velocity(frames, t) - frames.v_G
        speed = np.hypot(np.einsum("ij,ij->i", V_rel, frames.chord_G), np.einsum("ij,ij->i", V_rel, frames.normal_G))
        N = self.n_strips
        q_cw = 0.5 * self.flow.density * speed ** 2 * self.chord * self.handle.axis.element_lengths
        moving = q_cw > 0
        cl_inv = np.divide(y[:N], q_cw, out=np.zeros(N), where=moving)
        reynolds = polar.reynolds_number(speed, self.chord)
        factor, alpha, clamped = polar.lift_factor(cl_inv, reynolds)
        factor = np.where(moving, factor, 1.0)
        self.section_polar_state = dict(factor=factor, alpha_eff_deg=np.degrees(alpha), reynolds=reynolds,
                                        clamped=clamped)
        return y * np.concatenate([factor, factor])

    @property
    def mode(self):
        """Current load mode: 'steady', 'frozen', 'off' or 'unsteady'."""
        return self._mode

    @contextmanager
    def aero_mode(self, mode, y_frozen=None):
        """Context in which the aerodynamic loads are in `mode` ('steady', 'frozen' with the
        strip loads y_frozen (2N,) or (3N,) with the chordwise force, 'off', or 'unsteady' once
        enabled); restores the previous mode."""
        if mode not in ("steady", "frozen", "off", "unsteady"):
            raise ValueError(f"unknown aerodynamic load mode {mode!r}")
        previous, previous_y = self._mode, self.y_frozen
        self._mode = mode
        if y_frozen is not None:
            self.y_frozen = np.asarray(y_frozen, dtype=float)
        self.invalidate_caches()
        try:
            yield self
        finally:
            self._mode, self.y_frozen = previous, previous_y
            self.invalidate_caches()

    def set_flap_schedule(self, schedule, mask=None):
        """Flap deflection history in the time domain: the strips of `mask` (N,) bool (default
        all) get flap_deflection (as it is now, e.g. the trim flap) + schedule(t) (rad) in every
        dynamic load evaluation (static solves keep the present deflection). None removes it.
        The flap acts through the nonlinear steady model (quasi-steady flap effectiveness)."""
        if schedule is not None and self.steady_model is None:
            raise InputError("control", "control-surface inputs need the nonlinear steady aerodynamics (free flight)")
        if self.flap_schedule is not None:
            self.flap_deflection = self._flap_base.copy()
        self.flap_schedule = schedule
        if schedule is not None:
            self._flap_base = self.flap_deflection.copy()
            self._flap_mask = np.ones(self.n_strips, bool) if mask is None else np.asarray(mask, bool)
        self.invalidate_caches()

    def add_point_drag(self, strip, offset_E, drag_area):
        """Parasite drag of a body outside the lattice/strips (pod, fuselage) rigidly attached to
        strip `strip` at offset_E (m, in the strip frame C_GS at its midpoint): force
        1/2 rho |v| drag_area v along the local relative air velocity v at the point (drag_area =
        area x cd, m^2), with its moment about the strip point; part of the nonlinear steady
        loads (a steady_model is needed), so trim, linearisation and time response include it."""
        if self.steady_model is None:
            raise InputError("flight.drag_points", "point drag needs the nonlinear steady aerodynamics (free flight)")
        if not (0 <= int(strip) < self.n_strips):
            raise InputError("flight.drag_points", f"strip index {strip} outside 0..{self.n_strips - 1}")
        if not (np.isfinite(drag_area) and drag_area >= 0):
            raise InputError("flight.drag_points", f"drag area must be >= 0, got {drag_area!r}")
        j, d, a = self.point_drags
        self.point_drags = (np.append(j, int(strip)), np.vstack([d, np.asarray(offset_E, float)[None]]),
                            np.append(a, float(drag_area)))
        self.invalidate_caches()

    def point_drag_loads(self, frames, t=0.0):
        """(F, M) (N, 3) of the point drags about the strip points, G."""
        j, d, area = self.point_drags
        F, M = np.zeros((self.n_strips, 3)), np.zeros((self.n_strips, 3))
        if j.size:
            arm = np.einsum("pik,pk->pi", frames.C_GS[j], d)
            v = self.air_velocity(frames, t)[j] - frames.v_G[j] - cross(frames.omega_G[j], arm)
            D = (0.5 * self.flow.density * np.linalg.norm(v, axis=1) * area)[:, None] * v
            np.add.at(F, j, D)
            np.add.at(M, j, cross(arm, D))
        return F, M

    def set_flow(self, flow: FlowCondition):
        """Change the flow condition (speed, density) and rebuild the aerodynamic operator; with the
        unsteady states enabled, also their Exudyn state matrix (the states keep their values, so
        a run can change the speed as it goes)."""
        flow.validate()
        self.flow = flow
        self._ss = None
        # a trim sets many flows and needs only the steady gain: the state space (with its
        # balanced wake reduction, the expensive part) is built when first used
        steady_gain = getattr(self.operator, "steady_gain", None)
        self.D_ss = self.ss.steady_gain() if steady_gain is None else np.asarray(steady_gain(flow), dtype=float)
        if self.D_ss.shape != (2 * self.n_strips, 2 * self.n_strips):
            raise InputError("aero.operator", f"D must be {2 * self.n_strips} square for {self.n_strips} strips, "
                                              f"got {self.D_ss.shape}")
        if self.gust is not None:
            self._build_gust_operator()
        if getattr(self, "ode1_node", None) is not None:
            # the aerodynamic states keep their values (the VLM's reduced states keep their meaning
            # across speeds: one basis per flow direction), their matrix follows the flow
            for name, value in self._ode1_matrix_parameters().items():
                self.model.mbs.SetObjectParameter(self.ode1_object, name, value)
        self.invalidate_caches()

    # ----------------------------------------------------------------- geometry
    @property
    def aero_geometry(self):
        """Which geometry the aerodynamic operator belongs to (GeometricOperator.info: aero_geometry
        'reference' | 'deformed', geometry_rule, rebuild_tolerance, built_at_displacement (mean
        chords), rebuilds); strip theory and plain operators: {'aero_geometry': 'reference',
        'geometry_rule': 'strips'} (their lift acts along the deformed normals either way)."""
        info = getattr(self.operator, "info", None)
        return dict(info) if isinstance(info, dict) else {"aero_geometry": "reference", "geometry_rule": "strips"}

    def follow_geometry(self, configuration=CFG.Current, where="aero"):
        """Rebuild the aerodynamic operator on the member's shape in `configuration` when the
        operator follows the deformed geometry and the shape moved by more than its tolerance
        (GeometricOperator.follow; LatticeFoldError if the shape folds the lattice); the steady
        gain, the state space and the gust operator then belong to the new geometry. Returns True
        when rebuilt. With the time-domain states enabled this keeps the operator (time runs follow
        the wing through lattice_tracking, which carries the wake states across)."""
        follow = getattr(self.operator, "follow", None)
        if follow is None or self.ode1_node is not None:
            return False
        if not follow(self.operator.geometry.sections(configuration), where):
            return False
        self.adopt_operator_geometry(configuration)
        return True

    def adopt_operator_geometry(self, configuration=CFG.Current):
        """After the operator was rebuilt on the member's shape in `configuration` (follow_geometry,
        or a time run's lattice_tracking.LatticeTracker): the steady gain, the state space (and its
        Exudyn ODE1 matrix) and the gust operator of the new geometry."""
        # the strip frames of the shape the lattice now belongs to (the gust points are placed
        # from them: fixed in their strip's section frame)
        self._operator_frames = self.frames(configuration)
        self._jacobian_cache = {}
        self.set_flow(self.flow)

    def steady_gain_on(self, sections):
        """Steady gain (2N, 2N) at the current flow of the operator rebuilt on `sections` (aero
        SectionFrames), the coupling's operator unchanged; None for an operator that does not
        depend on the geometry."""
        on = getattr(self.operator, "steady_gain_on", None)
        return None if on is None else on(sections, self.flow)

    # ----------------------------------------------------------------- gusts
    def set_gust(self, gust, n_chord=4):
        """Drive the unsteady aerodynamics with a frozen gust field (aero.gust GustField, convected
        with flow.velocity_G): the ODE1 rhs gets B_g w_g and the 'unsteady' strip loads
        D_g w_g + E_g dw_g/dt, (B_g, D_g, E_g) sharing the lag / wake states of the kinematic
        operator. dw_g/dt is the field's rate at the current points (the terms of the section
        motion through the gust gradient are second order and omitted). None removes the gust.

        Strip theory (the operator's `.model` StripTheory): w_g at each strip's n_chord chordwise
        points of StripTheory.gust_points ('chordwise' StripTheory.gust_state_space).
        VLM (the operator's `.lattice` / `.normalwash_state_space`, aero.interface.vlm_operator):
        w_g at every bound panel's collocation point (the operator's gust_points; the input of
        its normalwash state space, which shares the (possibly reduced) wake states);
        n_chord is then unused. In both the points and normals move with the deformed wing:
        each is fixed in its strip's (element's) section frame, placed from the reference
        geometry of the lattice / strips."""
        if gust is None:
            self.gust, self.gust_ss = None, None
            self.invalidate_caches()
            return
        if getattr(self.operator, "model", None) is not None:
            self.gust_kind = "strip"
        elif getattr(self.operator, "normalwash_state_space", None) is not None:
            self.gust_kind = "vlm"
        else:
            raise InputError("gust", "gusts in the coupled time domain need strip-theory aerodynamics (the "
                                     "operator's StripTheory) or the unsteady VLM (an aero.interface.vlm_operator)")
        self.gust = gust
        self.gust_n_chord = int(n_chord)
        self._build_gust_operator()
        self.invalidate_caches()

    def _build_gust_operator(self):
        if self.gust_kind == "vlm":
            gss = self.operator.normalwash_state_space(self.flow)
        else:
            theory = self.operator.model
            gss = theory.gust_state_space(self.flow.speed, self.flow.density, self.gust_n_chord, model="chordwise")
        if gss.A.shape != self.ss.A.shape or not np.allclose(gss.A, self.ss.A, rtol=1e-12, atol=0.0):
            raise InputError("gust", "the gust state space does not share the lag states of the aerodynamic operator")
        self.gust_ss = gss
        if self.gust_kind == "vlm":
            # collocation points and normals of the operator's lattice, fixed in the section
            # frame of their strip's element (its midpoint frame on the shape the lattice was
            # built on: the reference configuration, or the deformed shape it followed)
            lat = self.operator.lattice
            if lat.n_strips != self.n_strips:
                raise InputError("gust", f"the lattice has {lat.n_strips} strips, the member {self.n_strips} elements")
            r_p, n_p = self.operator.gust_points()
            built_on = getattr(self, "_operator_frames", None)
            if built_on is None:
                mbs = self.model.mbs
                r_ref = np.array([mbs.GetObjectOutputBody(e, OVT.Position, [0.0, 0.0, 0.0], CFG.Reference)
                                  for e in self.handle.elements])
                C_ref = np.array([np.reshape(mbs.GetObjectOutputBody(e, OVT.RotationMatrix, [0.0, 0.0, 0.0],
                                                                     CFG.Reference), (3, 3)) for e in self.handle.elements])
            else:
                r_ref, C_ref = built_on.r_G, built_on.C_GS
            s = np.asarray(lat.panel_strip, int)
            C = C_ref[s]
            self.gust_strip = s
            self.gust_local_r = np.einsum("pji,pj->pi", C, r_p - r_ref[s])
            self.gust_local_n = np.einsum("pji,pj->pi", C, n_p)
        else:
            from aero.strip import chordwise_gust_quadrature
            g = theory.geo
            u = chordwise_gust_quadrature(self.gust_n_chord)[0]
            self.gust_offsets = ((1 + u)[:, None] / 2 - g.ref_fraction[None, :]) * g.chord[None, :]   # (n, S) aft of ref

    def gust_points_G(self, frames: StripFrames):
        """(r_G (n_g, 3), n_G (n_g, 3)) gust points and normals of the (deformed) wing: strip theory
        node-major as StripTheory.gust_points, VLM the lattice's panels (UnsteadyVLM.gust_points)."""
        if self.gust_kind == "vlm":
            s = self.gust_strip
            C = frames.C_GS[s]
            return (frames.r_G[s] + np.einsum("pij,pj->pi", C, self.gust_local_r),
                    np.einsum("pij,pj->pi", C, self.gust_local_n))
        r = frames.r_G[None] + self.gust_offsets[..., None] * frames.chord_G[None]
        return r.reshape(-1, 3), np.tile(frames.normal_G, (self.gust_offsets.shape[0], 1))

    def gust_inputs(self, frames: StripFrames, t):
        """(w_g, dw_g/dt) (n S,) gust normalwash (m/s) and its rate (m/s^2) at the strips' gust points
        (kept for the last frames and time: loads and aerodynamic-state rhs share them)."""
        key = (id(frames), float(t))
        if self._gust_cache is not None and self._gust_cache[0] == key and self._gust_cache[1] is frames:
            return self._gust_cache[2]
        r, n = self.gust_points_G(frames)
        V = self.flow.velocity_G
        w = self.gust.normalwash(t, r, n, V)
        w_t = np.einsum("ij,ij->i", self.gust.velocity_rate(t, r, V), n)
        self._gust_cache = (key, frames, (w, w_t))
        return w, w_t

    def _gust_outputs(self, frames, t):
        w, w_t = self.gust_inputs(frames, t)
        return self.gust_ss.D @ w + self.gust_ss.E @ w_t

    def _ode1_rhs(self, t):
        # Exudyn asks for the rhs several times per Newton iteration at the same iterates: keep
        # the last few (the key is the time and the structural state; x enters through A only)
        sd = self.model.mbs.systemData
        key = (float(t), sd.GetODE2Coordinates().tobytes(), sd.GetODE2Coordinates_t().tobytes())
        rhs = self._rhs_cache.get(key)
        if rhs is None:
            frames = self.frames()
            rhs = self.ss.B @ self.kinematics(frames, t)
            if self.gust is not None:
                rhs = rhs + self.gust_ss.B @ self.gust_inputs(frames, t)[0]
            _remember(self._rhs_cache, key, rhs)
        return rhs

    # ----------------------------------------------------------------- Exudyn items
    def _add_loads(self):
        mbs = self.model.mbs
        self.force_loads, self.torque_loads = [], []
        for j, elem in enumerate(self.handle.elements):
            marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=elem, localPosition=[0.0, 0.0, 0.0]))
            self.force_loads.append(mbs.AddLoad(eii.LoadForceVector(
                markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, load, j=j: self._loads(t)[0][j])))
            self.torque_loads.append(mbs.AddLoad(eii.LoadTorqueVector(
                markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, load, j=j: self._loads(t)[1][j])))
        self.model.load_numbers[f"aero.{self.member}"] = self.force_loads + self.torque_loads

    def _frozen_load(self, j, kind):
        """Load of strip j held at y_frozen = [F_n, M_p (, F_c)], rotating with its section: force
        F_n n (+ F_c c, the chordwise part of Kutta-Joukowski loads), moment M_p e_p (local to
        element j, so Exudyn's loads Jacobian differentiates it cheaply and exactly)."""
        C = np.reshape(self.model.mbs.GetObjectOutputBody(self.handle.elements[j], OVT.RotationMatrix,
                                                          [0.0, 0.0, 0.0], CFG.Current), (3, 3))
        n, c = C[:, 2], -C[:, 1]
        N = self.n_strips
        if kind == 1:
            return self.y_frozen[N + j] * np.cross(n, c)
        F = self.y_frozen[j] * n
        return F + self.y_frozen[2 * N + j] * c if self.y_frozen.size > 2 * N else F

    def _loads(self, t):
        if self.mode == "frozen":
            return _FrozenLoads(self)
        if self.mode == "off":
            return self._zero_loads
        sd = self.model.mbs.systemData
        q = sd.GetODE2Coordinates()
        q_t = sd.GetODE2Coordinates_t()
        x = sd.GetODE1Coordinates() if self.ode1_node is not None else np.zeros(0)
        key = (float(t), self.mode, q.tobytes(), q_t.tobytes(), x.tobytes())
        if key != self._cache_key:
            self._cache_loads = self.loads_G(t)
            self._cache_key = key
        return self._cache_loads

    # ----------------------------------------------------------------- evaluation
    def frames(self, configuration=CFG.Current):
        """StripFrames of the member's elements at their midpoints (the current configuration's
        are kept for its last coordinates: loads and aerodynamic-state rhs share them)."""
        mbs = self.model.mbs
        key = None
        if configuration == CFG.Current:
            sd = mbs.systemData
            key = (sd.GetODE2Coordinates().tobytes(), sd.GetODE2Coordinates_t().tobytes())
            frames = self._frames_cache.get(key)
            if frames is not None:
                return frames
        r, C, v, w = [], [], [], []
        for elem in self.handle.elements:
            r.append(mbs.GetObjectOutputBody(elem, OVT.Position, [0.0, 0.0, 0.0], configuration))
            C.append(np.reshape(mbs.GetObjectOutputBody(elem, OVT.RotationMatrix, [0.0, 0.0, 0.0], configuration), (3, 3)))
            v.append(mbs.GetObjectOutputBody(elem, OVT.Velocity, [0.0, 0.0, 0.0], configuration))
            w.append(mbs.GetObjectOutputBody(elem, OVT.AngularVelocity, [0.0, 0.0, 0.0], configuration))
        frames = StripFrames(np.array(r), np.array(C), np.array(v), np.array(w))
        if key is not None:
            _remember(self._frames_cache, key, frames)
        return frames

    def air_velocity(self, frames: StripFrames, t):
        """(N, 3) air velocity at the strip points, G, m/s."""
        V = np.broadcast_to(self.flow.velocity_G, frames.r_G.shape).copy()
        if self.flow.gust is not None:
            V += np.asarray(self.flow.gust(t, frames.r_G), dtype=float)
        return V

    def kinematics(self, frames: StripFrames = None, t=0.0):
        """Strip inputs u = [w_ref (N), w_slope (N)] of the current state."""
        frames = frames or self.frames()
        V_rel = self.air_velocity(frames, t) - frames.v_G
        w_ref = np.einsum("ij,ij->i", V_rel, frames.normal_G)
        w_slope = np.einsum("ij,ij->i", frames.omega_G, frames.pitch_axis_G)
        return np.concatenate([w_ref, w_slope])

    def operator_outputs(self, t=0.0, frames=None):
        """y (2N,) of the aerodynamic operator for the current mode and state (before the static
        ramp): 'steady' D_ss u (with the section polar's factor), 'unsteady' C x + D u + E du/dt
        (velocity part; + the gust's), 'frozen' y_frozen[:2N], 'off' zeros. Its loads:
        strip_loads_G."""
        N = self.n_strips
        if self.mode == "off":
            return np.zeros(2 * N)
        if self.mode == "frozen":
            return self.y_frozen[:2 * N]
        frames = frames or self.frames()
        u = self.kinematics(frames, t)
        if self.mode == "unsteady":
            y = self.ss.C @ self.aero_states() + self.ss.D @ u + self.ss.E @ self.kinematics_rate_velocity(frames, t)
            return y + self._gust_outputs(frames, t) if self.gust is not None else y
        y = self.D_ss @ u
        return y if self._section_polar is None else self._viscous_section_lift(y, frames, t)

    def strip_outputs(self, t=0.0, frames=None):
        """y = [F_n, M_p] per strip for the current mode and state (before the static ramp): the
        force along the section normal and the nose-up moment of the loads (operator_outputs, with
        relative-speed loads scaled by the chordwise relative air speed)."""
        if self.mode in ("off", "frozen"):
            return self.operator_outputs(t, frames)
        frames = frames or self.frames()
        return self._relative_speed_scaled(self.operator_outputs(t, frames), frames, t)

    @property
    def relative_speed_loads(self):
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

    def _relative_speed_scaled(self, y, frames, t):
        if not self.relative_speed_loads:
            return y
        V_c = frames.chord_G @ self.flow.velocity_G
        factor = np.einsum("ij,ij->i", self.air_velocity(frames, t) - frames.v_G, frames.chord_G) / V_c
        return y * np.concatenate([factor, factor])

    def strip_loads_G(self, y, frames, t=0.0):
        """(F, M) (N, 3) in G of operator outputs y (2N,) on the strips of `frames`: F_n along the
        normal and M_p about the pitch axis, or with relative_speed_loads the Kutta-Joukowski
        force F_n ((V_air - v) x e_p) / (V . c) and the moment scaled by (V_air - v) . c / (V . c),
        plus with trefftz_drag_loads each strip's Trefftz-plane induced drag along the free stream
        (induced_drag)."""
        N = self.n_strips
        e_p = frames.pitch_axis_G
        if not self.relative_speed_loads:
            return y[:N, None] * frames.normal_G, y[N:, None] * e_p
        V_rel = self.air_velocity(frames, t) - frames.v_G
        V_c = frames.chord_G @ self.flow.velocity_G
        F = (y[:N] / V_c)[:, None] * cross(V_rel, e_p)
        M = (y[N:] * np.einsum("ij,ij->i", V_rel, frames.chord_G) / V_c)[:, None] * e_p
        if self.trefftz_drag_loads:
            F = F + self.induced_drag(y, frames)[:, None] * (self.flow.velocity_G / self.flow.speed)[None, :]
        return F, M

    @property
    def trefftz_drag_loads(self):
        """True when the linear lattice's loads (relative_speed_loads, no nonlinear steady model)
        carry the Trefftz-plane induced drag of their circulation ([aero.vlm] induced_drag
        'trefftz'): the Kutta-Joukowski force of each strip's own relative velocity has none."""
        return (self.relative_speed_loads and self.steady_model is None
                and getattr(self.operator, "induced_drag", "near_field") == "trefftz")

    def induced_drag(self, y, frames, lattice=None):
        """D (N,) N: the Trefftz-plane induced drag (aero.vlm_steady.trefftz_induced_drag, plane
        normal to the free stream) of the strip circulations of operator outputs y (2N,), shed from
        the trailing edge of the operator's lattice (or `lattice`): quadratic in y. A strip's
        circulation is Gamma = F_n / (rho (V . c) b) (Kutta-Joukowski on its spanwise bound
        segments), b the length of its trailing-edge segments (the panels' span, tip inset included)."""
        from aero.vlm_steady import trefftz_induced_drag
        lattice = self.operator.lattice if lattice is None else lattice
        N = self.n_strips
        te_points, te_strip = [], []
        width = np.zeros(N)
        for s in lattice.surfaces:
            te_panels = np.arange(s.panel_slice.start, s.panel_slice.stop).reshape(s.n_chordwise, s.n_spanwise)[-1]
            strips = lattice.panel_strip[te_panels]
            te_points.append(s.te_ring_G)
            te_strip.append(strips)
            np.add.at(width, strips, np.linalg.norm(np.diff(s.te_ring_G, axis=0), axis=1))
        gamma = y[:N] / (self.flow.density * (frames.chord_G @ self.flow.velocity_G) * width)
        te_gamma = [gamma[strips] for strips in te_strip]
        D_segments = trefftz_induced_drag(te_points, te_gamma, self.flow.density, self.flow.velocity_G,
                                          lattice.mirror_plane)
        D = np.zeros(self.n_strips)
        np.add.at(D, np.concatenate(te_strip), D_segments)
        return D

    def induced_drag_jacobian(self, y, frames):
        """dD/dF_n (N, N) of induced_drag at operator outputs y: central differences of the
        quadratic (exact to round-off)."""
        N = self.n_strips
        J = np.zeros((N, N))
        h = max(float(np.abs(y[:N]).max()), 1.0) * 1e-3
        for k in range(N):
            dy = np.zeros_like(y)
            dy[k] = h
            J[:, k] = (self.induced_drag(y + dy, frames) - self.induced_drag(y - dy, frames)) / (2 * h)
        return J

    def chordwise_load_part(self, y, u):
        """F_c (N,) the chordwise force (along c) of operator outputs y (2N,) at strip inputs u
        (2N,) of a strip at rest: -F_n w_ref / (V . c) with relative_speed_loads (leading-edge
        suction), else zeros."""
        N = self.n_strips
        if not self.relative_speed_loads:
            return np.zeros(N)
        return -y[:N] * u[:N] / (self.frames().chord_G @ self.flow.velocity_G)

    def chordwise_velocity_jacobian(self, free, state, direction_G=None):
        """T_c (N, n): d(v_j . c_j)/dq_t of the strips' chordwise velocities at `state` (exact:
        linear in q_t); with direction_G (3,) d(v_j . direction_G)/dq_t instead."""
        sd = self.model.mbs.systemData
        q0 = np.array(state.q, dtype=float)
        v0 = np.zeros_like(q0)
        T_c = np.zeros((self.n_strips, free.size))
        try:
            sd.SetODE2Coordinates(q0, CFG.Current)
            for k, i in enumerate(free):
                dv = np.zeros_like(q0)
                dv[i] = 1.0
                sd.SetODE2Coordinates_t(dv, CFG.Current)
                f = self.frames()
                T_c[:, k] = np.einsum("ij,ij->i", f.v_G, f.chord_G) if direction_G is None else f.v_G @ direction_G
        finally:
            sd.SetODE2Coordinates(q0, CFG.Current)
            sd.SetODE2Coordinates_t(v0, CFG.Current)
        return T_c

    def chord_airspeed_jacobian(self, free, state, h=1e-7):
        """T_Vc (N, n): d(V . c_j)/dq of the onset flow's component along the strips' chords at
        `state` (at rest), by central differences of the section frames."""
        sd = self.model.mbs.systemData
        q0 = np.array(state.q, dtype=float)
        V = self.flow.velocity_G
        T_Vc = np.zeros((self.n_strips, free.size))
        try:
            sd.SetODE2Coordinates_t(np.zeros_like(q0), CFG.Current)
            for k, i in enumerate(free):
                V_c = []
                for sign in (1.0, -1.0):
                    q = q0.copy()
                    q[i] += sign * h
                    sd.SetODE2Coordinates(q, CFG.Current)
                    V_c.append(self.frames().chord_G @ V)
                T_Vc[:, k] = (V_c[0] - V_c[1]) / (2 * h)
        finally:
            sd.SetODE2Coordinates(q0, CFG.Current)
        return T_Vc

    def generalised_load_map(self, free, state, T_v, u0):
        """(G, T_c): G (n, 2N) the generalised forces of unit operator outputs y at `state` (at
        rest), by virtual power: the normal force's column -T_v(w_ref rows)^T (w_ref = (V - v) . n),
        the moment's T_v(w_slope rows)^T; with relative_speed_loads the normal-force column adds
        its chordwise part -w_ref / (V . c) along c, T_c^T diag(-w_ref / (V . c)), T_c (N, n) the
        chordwise velocity Jacobian (chordwise_velocity_jacobian; None without those loads), and with
        trefftz_drag_loads the induced drag's T_e^T dD/dF_n at the steady outputs D_ss u0 (T_e the
        strips' velocity Jacobian along the free stream). With a nonlinear steady model the
        operator's increments act along the normals (loads_G)."""
        N = self.n_strips
        G = np.hstack([-T_v[:N].T, T_v[N:].T])
        if not self.relative_speed_loads or self.steady_model is not None:
            return G, None
        T_c = self.chordwise_velocity_jacobian(free, state)
        G[:, :N] += T_c.T * self.chordwise_load_part(np.ones(2 * N), u0)[None, :]
        if self.trefftz_drag_loads:
            # the induced drag along the free stream, linearised about the steady outputs D_ss u0
            T_e = self.chordwise_velocity_jacobian(free, state, self.flow.velocity_G / self.flow.speed)
            G[:, :N] += T_e.T @ self.induced_drag_jacobian(self.D_ss @ u0, self.frames())
        return G, T_c

    def kinematics_rate_velocity(self, frames: StripFrames, t=0.0):
        """Velocity part of du/dt (the acceleration part is the added-mass matrix):
        d/dt w_ref = (V_air - v) . (omega x n) - a . n,  d/dt w_slope = omega_dot . e_p."""
        V_rel = self.air_velocity(frames, t) - frames.v_G
        w_ref_t = np.einsum("ij,ij->i", V_rel, cross(frames.omega_G, frames.normal_G))
        return np.concatenate([w_ref_t, np.zeros(self.n_strips)])

    def aero_states(self):
        """Current aerodynamic (lag / wake) states x_a from the Exudyn ODE1 node."""
        if self.ode1_node is None:
            return np.zeros(self.ss.n_states)
        return np.asarray(self.model.mbs.GetNodeOutput(self.ode1_node, OVT.Coordinates), dtype=float)

    def aero_state_rates(self, t=0.0):
        """dx_a/dt = A x_a + B u (+ B_g w_g) of the current state: the consistent initial ODE1
        derivatives for the time integration (simulate(initial_rates=...))."""
        if self.ode1_node is None:
            return np.zeros(0)
        return self.ss.A @ self.aero_states() + self._ode1_rhs(t)

    def enable_unsteady(self):
        """Time-domain unsteady aerodynamics: the aerodynamic states become Exudyn ODE1
        coordinates (NodeGenericODE1 + ObjectGenericODE1, dx/dt = A x + B u(q, q_t)) started at
        their steady value for the current initial state, and the acceleration part of E du/dt
        becomes a constant added-mass matrix (ObjectGenericODE2 on the member's nodes, from the
        kinematic Jacobian of the initial state). Call after the static solution."""
        if self._section_polar is not None:
            raise InputError("aero.section_polar", "the viscous section-lift correction applies to steady loads "
                                                   "only; the time domain uses the inviscid state space")
        mbs = self.model.mbs
        self._mode = "steady"
        na = self.ss.n_states
        nodes = self.handle.nodes
        idx = np.concatenate([self.model.node_coordinate_indices(n) for n in nodes])
        T_q, T_v, u0 = self.strip_input_jacobians(idx)
        G, _ = self.generalised_load_map(idx, self.model.state(), T_v, u0)
        M_added = -G @ self.ss.E @ T_v
        M_added = 0.5 * (M_added + M_added.T)
        if self.added_mass_object is None:
            self.added_mass_object = mbs.AddObject(eii.ObjectGenericODE2(
                nodeNumbers=list(nodes), massMatrix=M_added, stiffnessMatrix=np.zeros_like(M_added),
                dampingMatrix=np.zeros_like(M_added), forceVector=np.zeros(idx.size)))
        if na and self.ode1_node is None:
            x0 = -np.linalg.solve(self.ss.A, self.ss.B @ u0)
            self.ode1_node = mbs.AddNode(eii.NodeGenericODE1(referenceCoordinates=[0.0] * na,
                                                             initialCoordinates=list(x0), numberOfODE1Coordinates=na))
            self.ode1_object = mbs.AddObject(eii.ObjectGenericODE1(
                nodeNumbers=[self.ode1_node], rhsVector=[0.0] * na, **self._ode1_matrix_parameters()))
        self._mode = "unsteady"
        self.model.assemble()
        # time runs rebuild a lattice that follows the deformed wing (lattice_tracking)
        from .lattice_tracking import track_lattice
        self.lattice_tracker = track_lattice(self)

    def _ode1_matrix_parameters(self):
        """ObjectGenericODE1 parameters carrying A of the current flow: dx/dt = A x + B u."""
        if self.ss.n_states > PYTHON_STATE_MATRIX_ABOVE:
            # Exudyn multiplies its systemMatrix densely in every ODE1 rhs, also once per state
            # for the numerical Jacobian: for a full VLM wake (hundreds of states, a sparse A) the
            # sparse product in the rhs user function is cheaper
            import scipy.sparse as sp
            A_sparse = sp.csr_matrix(self.ss.A)
            return dict(systemMatrix=np.zeros((0, 0)),
                        rhsUserFunction=lambda mbs_, t, item, x: A_sparse @ np.asarray(x) + self._ode1_rhs(t))
        return dict(systemMatrix=self.ss.A, rhsUserFunction=lambda mbs_, t, item, x: self._ode1_rhs(t))

    def strip_input_jacobians(self, free, state=None, h=1e-7):
        """T_q (2N, n) and T_v (2N, n) of the strip inputs with respect to the coordinates `free`
        (indices into the ODE2 vector) and the inputs u0 (2N,), at `state` (SystemState; default: the
        model's initial state), by central differences in q, exact in q_t.

        Without gust, u is linear in the air speed for a given state: the result is cached per state
        and flow direction and scaled with the speed."""
        sd = self.model.mbs.systemData
        CUR, INI = CFG.Current, CFG.Initial
        q0 = np.array(sd.GetODE2Coordinates(INI) if state is None else state.q, dtype=float)
        key = None
        if self.flow.gust is None:
            key = (q0.tobytes(), np.asarray(self.flow.direction_G, dtype=float).tobytes(), free.tobytes())
            if key in self._jacobian_cache:
                T_q1, T_v, u1 = self._jacobian_cache[key]
                V = self.flow.speed
                N = self.n_strips
                T_q = T_q1 * V
                u0 = u1.copy()
                u0[:N] *= V
                return T_q, T_v, u0
        v0 = np.zeros_like(q0)
        n2 = 2 * self.n_strips
        T_q = np.zeros((n2, free.size))
        T_v = np.zeros((n2, free.size))
        try:
            sd.SetODE2Coordinates_t(v0, CUR)
            sd.SetODE2Coordinates(q0, CUR)
            u0 = self.kinematics()
            for k, i in enumerate(free):
                dq = np.zeros_like(q0)
                dq[i] = h
                sd.SetODE2Coordinates(q0 + dq, CUR)
                up = self.kinematics()
                sd.SetODE2Coordinates(q0 - dq, CUR)
                um = self.kinematics()
                T_q[:, k] = (up - um) / (2 * h)
                sd.SetODE2Coordinates(q0, CUR)
                dv = np.zeros_like(q0)
                dv[i] = 1.0
                sd.SetODE2Coordinates_t(dv, CUR)
                T_v[:, k] = self.kinematics() - u0
                sd.SetODE2Coordinates_t(v0, CUR)
        finally:
            sd.SetODE2Coordinates(q0, CUR)
            sd.SetODE2Coordinates_t(v0, CUR)
        if key is not None:
            V = self.flow.speed
            N = self.n_strips
            u1 = u0.copy()
            u1[:N] /= V
            self._jacobian_cache = {key: (T_q / V, T_v, u1)}
        return T_q, T_v, u0

    def nonlinear_steady_loads(self, frames, t=0.0):
        """(F_G, M_G) of the nonlinear steady model for the current state."""
        V_rel = self.air_velocity(frames, t) - frames.v_G
        w_slope = np.einsum("ij,ij->i", frames.omega_G, frames.pitch_axis_G)
        return self.steady_model(self, frames, V_rel, w_slope)

    def loads_G(self, t=0.0):
        """Strip forces and moments in G, each (N, 3), at the element midpoints."""
        self.evaluations += 1
        frames = self.frames()
        if self.flap_schedule is not None and not self.model.in_static_solve:
            self.flap_deflection = self._flap_base + np.where(self._flap_mask, self.flap_schedule(t), 0.0)
        if self.steady_model is not None and self.mode in ("steady", "unsteady"):
            F, M = self.nonlinear_steady_loads(frames, t)
            if self.point_drags[0].size:
                F_d, M_d = self.point_drag_loads(frames, t)
                F, M = F + F_d, M + M_d
            if self.mode == "unsteady":
                u = self.kinematics(frames, t)
                dy = self.ss.C @ self.aero_states() + (self.ss.D - self.D_ss) @ u \
                    + self.ss.E @ self.kinematics_rate_velocity(frames, t)
                if self.gust is not None:
                    dy = dy + self._gust_outputs(frames, t)
                N = self.n_strips
                F = F + dy[:N, None] * frames.normal_G
                M = M + dy[N:, None] * frames.pitch_axis_G
            if self.model.in_static_solve:
                ramp = float(np.clip(t, 0.0, 1.0))
                F, M = F * ramp, M * ramp
            return F, M
        y = self.operator_outputs(t, frames)
        if self.model.in_static_solve:
            y = y * float(np.clip(t, 0.0, 1.0))
        return self.strip_loads_G(y, frames, t)

    def total_load_G(self, about_G=(0.0, 0.0, 0.0)):
        """Resultant aerodynamic force (3,) and moment (3,) about point about_G of the current
        state, N and N m."""
        with self.model.static_loading(False):
            F, M = self.loads_G()
        r = self.frames().r_G - np.asarray(about_G, dtype=float)
        return F.sum(axis=0), (M + np.cross(r, F)).sum(axis=0)


def _remember(cache, key, value, size=4):
    """Keep value in a small dict cache of the last `size` keys (time integrators alternate
    between the start and end states of a step)."""
    if len(cache) >= size:
        del cache[next(iter(cache))]
    cache[key] = value


class _FrozenLoads:
    """Indexable like the (F, M) pair of loads_G, evaluating one strip at a time."""

    def __init__(self, coupling):
        self.coupling = coupling

    def __getitem__(self, kind):
        return _FrozenColumn(self.coupling, kind)


class _FrozenColumn:
    def __init__(self, coupling, kind):
        self.coupling, self.kind = coupling, kind

    def __getitem__(self, j):
        return self.coupling._frozen_load(j, self.kind)
