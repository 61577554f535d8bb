"""Aerodynamic loads on an Exudyn beam member through load user functions: the Exudyn part of
the coupling.

The coupling is three parts (docs/aero-coupling.md):
  geometry  (aero_geometry.StripGeometry): the strips of the member on a state, their frames and
            kinematics u = [w_ref, w_slope] in a flow, and the Jacobians of u;
  operator  (aero_operator.OperatorCache / FlowOperator): the aerodynamic state space per flow
            condition (and per geometry), cached, and the loads of its outputs y = [F_n, M_p];
  Exudyn    (this module, AeroCoupling): the load user functions (one force and one torque per
            strip at its element midpoint, so the load transfer is the beam's own
            virtual-work-consistent one and conserves total force and moment, tested), the
            aerodynamic states as Exudyn ODE1 coordinates and the added mass, gusts, flaps and
            the load modes of static solutions and linearisations.

The aerodynamic model is a linear state space in u with outputs y per strip (normal force along
n, N, and nose-up moment about the reference axis, N m):
    dx/dt = A x + B u,   y = C x + D u + E du/dt.
For an operator on the deformed geometry the strip force is Kutta-Joukowski's, perpendicular to
the strip's relative air velocity (FlowOperator.strip_loads_G), plus ([aero.vlm] induced_drag
'trefftz') each strip's Trefftz-plane induced drag along the free stream; strip theory and the
reference rule apply F_n along n. Geometric nonlinearity enters through the exact kinematics, the
rotation of the loads with the deformed sections and, for an operator that follows the deformed
geometry (the VLM's GeometricOperator, [aero.vlm] geometry = 'deformed'), the lattice itself:
`follow_geometry` rebuilds the operator on the member's current shape when it moved by more than
the operator's tolerance; `aero_geometry` says which geometry the operator belongs to.

What the coupling holds as state, and why: the flow condition (`flow`, changed only through
`set_flow(flow)`: the user functions Exudyn calls have no argument for it), the load mode (`mode`,
switched with the `aero_mode` context), the trim flap `flap_deflection` and an optional flap
schedule (the deflection of an evaluation is computed from them: `flap_deflection_at`), the gust
field and the Exudyn items. In a static solve Exudyn's time is the load factor: `load_factor(t)`.
"""
from contextlib import contextmanager
from typing import Callable

import numpy as np
import exudyn as exu
import exudyn.itemInterface as eii

from ..errors import InputError
from .aero_geometry import (StripFrames, StripGeometry, StripPoints, air_velocity, cross, relative_air_velocity, remember,
                            strip_input_rates, strip_inputs)
from .aero_operator import FlowCondition, OperatorCache

__all__ = ["AeroCoupling", "FlowCondition", "StripFrames", "cross"]

OVT = exu.OutputVariableType
CFG = exu.ConfigurationType
PYTHON_STATE_MATRIX_ABOVE = 100   # aerodynamic states above which A x is formed in the rhs user function
MODES = ("steady", "frozen", "off", "unsteady")


class AeroCoupling:
    """Aerodynamic loads on one member of a BeamModel.

    model: BeamModel (built). member: member name, or several (lifting surfaces: their strips in
    that order; aero_models.stacked_operator for strip theory). flow: FlowCondition. operator: callable
    (flow) -> aero StateSpace (u = [w_ref, w_slope], y = [F_n, M_p]) for the member's strips (the
    strips are its elements, root to tip). chord: (N,) chord of each strip, m (or one number), used
    for section coefficients and reports; reference_length: the length scaling pitch in
    flight-mode shares (default: the width-weighted mean strip chord), m.
    Modes (read-only `mode`, switched with the `aero_mode` context manager): 'steady'
    (y = D_ss u, static and quasi-steady dynamics), 'frozen' (y held at y_frozen, rotating with
    the sections: used for the geometric stiffness of the steady loads), 'off' (no aerodynamic
    load); `enable_unsteady()` makes 'unsteady' (Exudyn aero states) the base mode. In static
    solves the loads are ramped with the load factor, which steps the dynamic pressure.

    steady_model: optional nonlinear steady aerodynamics f(coupling, frames, V_rel (N, 3),
    w_slope (N,), flap_deflection (N,) rad) -> (F_G (N, 3), M_G (N, 3)) about the strip points
    (dynamic pressure of the local flow, lift perpendicular to it, zero-lift angle, cm0, profile
    drag, flap): then 'steady' uses it and 'unsteady' adds the linear unsteady increment
    C x + (D - D_ss) u + E du/dt to it; without it the steady loads are D_ss u. With a gust
    (set_gust) the steady model sees the gust velocity at the strip points in V_rel (its full
    Kutta-Joukowski forces) and the gust operator adds only its unsteady increment
    (gust_increment_outputs)."""

    def __init__(self, model, member, flow: FlowCondition, operator: Callable, steady_model: Callable = None,
                 chord=1.0, reference_length=None):
        flow.validate()
        # several lifting members (surfaces): their strips in this order, the operator over all of
        # them; the first is the main one (its tip and axis are the wing's outputs)
        self.members = (member,) if isinstance(member, str) else tuple(member)
        self.geometry = StripGeometry(model, self.members)
        self.model = model
        self.member = self.members[0]
        self.handle = model.members[self.member]
        self.operator = operator
        self.operator_cache = OperatorCache(operator, self.geometry.n_strips)
        self.n_strips = self.geometry.n_strips
        self._mode = "steady"
        self.chord = np.broadcast_to(np.asarray(chord, dtype=float), (self.n_strips,)).copy()
        if not np.all(np.isfinite(self.chord) & (self.chord > 0)):
            raise InputError("aero.chord", f"must be > 0 at every strip, got min {self.chord.min():g}")
        widths = self.geometry.widths
        self.reference_length = float(np.sum(self.chord * widths) / np.sum(widths)) if reference_length is None \
            else float(reference_length)
        self.steady_model = steady_model
        self._section_polar = None
        self.section_polar_state = None
        self.flap_deflection = np.zeros(self.n_strips)   # the present (trim) deflection, rad per strip
        self.flap_schedule = None
        self._flap_mask = np.ones(self.n_strips, bool)
        self.y_frozen = np.zeros(2 * self.n_strips)
        self.gust = None
        self.gust_ss = None
        self.gust_kind = None
        # an extra air velocity (N, 3) at the strips seen by the nonlinear steady model (None:
        # none): the linear gust input differentiates the steady loads with it
        self.air_velocity_offset = None
        self.ode1_node = None
        self.added_mass_object = None
        self._operator_frames = None
        self.set_flow(flow)
        self._cache_key = None
        self._cache_loads = None
        self._rhs_cache = {}
        self._zero_loads = (np.zeros((self.n_strips, 3)), np.zeros((self.n_strips, 3)))
        self.evaluations = 0
        self.lattice_tracker = None   # time runs on a lattice that follows the wing (enable_unsteady)
        self.point_drags = (np.zeros(0, int), np.zeros((0, 3)), np.zeros(0))
        self._add_loads()
        model.assemble()

    def invalidate_caches(self):
        """Forget the last loads and aerodynamic-state rhs (the mode, flow, gust or flap changed)."""
        self._cache_key = None
        self._rhs_cache = {}
        self._gust_cache = None

    # ----------------------------------------------------------------- flow and operator
    def set_flow(self, flow: FlowCondition):
        """Put the coupling at flow condition `flow` (speed, density, direction, gust field): the
        operator's matrices of that condition (OperatorCache), and with the unsteady states enabled
        their Exudyn state matrix (the states keep their values, so a run can change the speed as
        it goes)."""
        self.flow_operator = self.operator_cache.at(flow)
        self._flow = flow
        if self.gust is not None:
            self._build_gust_operator()
        if self.ode1_node is not None:
            # the aerodynamic states keep their values (the VLM's reduced states keep their meaning
            # across speeds: one basis per flow direction), their matrix follows the flow
            for name, value in self._ode1_matrix_parameters().items():
                self.model.mbs.SetObjectParameter(self.ode1_object, name, value)
        self.invalidate_caches()

    @property
    def flow(self) -> FlowCondition:
        """The present flow condition (read-only: set_flow changes it)."""
        return self._flow

    @property
    def ss(self):
        """The aerodynamic state space (aero StateSpace: u = [w_ref, w_slope], y = [F_n, M_p]) at
        the current flow."""
        return self.flow_operator.ss

    @property
    def D_ss(self):
        """Steady gain (2N, 2N) of the operator at the current flow."""
        return self.flow_operator.D_ss

    @property
    def state_reduction(self):
        """The balanced reduction of the aerodynamic states at the current flow (dict: full_states,
        states, method, tolerance, relative_error_bound; see aero.interface.vlm_operator), or None
        when every state is kept."""
        self.ss   # builds the state space (and its reduction) of the current flow
        info = self.flow_operator.reduction
        return None if info is None else {k: (float(v) if isinstance(v, float) else v) for k, v in info.items()}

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
        self.geometry.forget_jacobians()
        self.set_flow(self.flow)

    def steady_gain_on(self, sections):
        """Steady gain (2N, 2N) at the current flow of the operator rebuilt on `sections` (aero
        SectionFrames), the coupling's operator unchanged; None for an operator that does not
        depend on the geometry."""
        on = getattr(self.operator, "steady_gain_on", None)
        return None if on is None else on(sections, self.flow)

    # ----------------------------------------------------------------- modes and inputs
    @property
    def mode(self):
        """Current load mode: 'steady', 'frozen', 'off' or 'unsteady'."""
        return self._mode

    @contextmanager
    def aero_mode(self, mode, y_frozen=None):
        """Context in which the aerodynamic loads are in `mode` ('steady', 'frozen' with the
        strip loads y_frozen (2N,) or (3N,) with the chordwise force, 'off', or 'unsteady' once
        enabled); restores the previous mode."""
        if mode not in MODES:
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

    def load_factor(self, t):
        """Factor on the aerodynamic loads at Exudyn time t: inside a static solve Exudyn's time
        is the load factor (clipped to [0, 1]; the solver does not apply it to user-function
        loads), which steps the dynamic pressure; otherwise 1."""
        return float(np.clip(t, 0.0, 1.0)) if self.model.in_static_solve else 1.0

    def set_flap_schedule(self, schedule, mask=None):
        """Flap deflection history in the time domain: the strips of `mask` (N,) bool (default
        all) get flap_deflection (the present deflection, e.g. the trim flap) + schedule(t) (rad)
        in every dynamic load evaluation (static solves keep the present deflection). None removes
        it. The flap acts through the nonlinear steady model (quasi-steady flap effectiveness)."""
        if schedule is not None and self.steady_model is None:
            raise InputError("control", "control-surface inputs need the nonlinear steady aerodynamics (free flight)")
        self.flap_schedule = schedule
        if schedule is not None:
            self._flap_mask = np.ones(self.n_strips, bool) if mask is None else np.asarray(mask, bool)
        self.invalidate_caches()

    def flap_deflection_at(self, t=0.0):
        """(N,) flap deflection of a load evaluation at Exudyn time t, rad: flap_deflection plus,
        in dynamic evaluations, the schedule's value on its strips."""
        if self.flap_schedule is None or self.model.in_static_solve:
            return self.flap_deflection
        return self.flap_deflection + np.where(self._flap_mask, self.flap_schedule(t), 0.0)

    # ----------------------------------------------------------------- section polar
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
        V_rel = relative_air_velocity(frames, self.flow, t)
        speed = np.hypot(np.einsum("ij,ij->i", V_rel, frames.chord_G), np.einsum("ij,ij->i", V_rel, frames.normal_G))
        N = self.n_strips
        q_cw = 0.5 * self.flow.density * speed ** 2 * self.chord * self.geometry.widths
        moving = q_cw > 0
        cl_inv = np.divide(y[:N], q_cw, out=np.zeros(N), where=moving)
        reynolds = polar.reynolds_number(speed, self.chord)
        factor, alpha, clamped = polar.lift_factor(cl_inv, reynolds)
        factor = np.where(moving, factor, 1.0)
        self.section_polar_state = dict(factor=factor, alpha_eff_deg=np.degrees(alpha), reynolds=reynolds,
                                        clamped=clamped)
        return y * np.concatenate([factor, factor])

    # ----------------------------------------------------------------- point drags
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
        self.gust_ss = self.flow_operator.gust_state_space(self.gust_kind, self.gust_n_chord)
        self._gust_D_ss = None
        if self.gust_kind == "vlm":
            # collocation points and normals of the operator's lattice, fixed in the section
            # frame of their strip's element (its midpoint frame on the shape the lattice was
            # built on: the reference configuration, or the deformed shape it followed)
            lat = self.operator.lattice
            if lat.n_strips != self.n_strips:
                raise InputError("gust", f"the lattice has {lat.n_strips} strips, the member {self.n_strips} elements")
            r_p, n_p = self.operator.gust_points()
            built_on = self.frames(CFG.Reference) if self._operator_frames is None else self._operator_frames
            self.gust_points = StripPoints.placed(lat.panel_strip, r_p, n_p, built_on)
        else:
            from aero.strip import chordwise_gust_quadrature
            g = self.operator.model.geo
            u = chordwise_gust_quadrature(self.gust_n_chord)[0]
            self.gust_points = StripPoints.along_chords(((1 + u)[:, None] / 2 - g.ref_fraction[None, :])
                                                        * g.chord[None, :])   # (n, S) aft of the reference axis

    def gust_points_G(self, frames: StripFrames):
        """(r_G (n_g, 3), n_G (n_g, 3)) gust points and normals of the (deformed) wing: strip theory
        node-major as StripTheory.gust_points, VLM the lattice's panels (UnsteadyVLM.gust_points)."""
        return self.gust_points.on(frames)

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

    @property
    def gust_D_ss(self):
        """The gust operator's zero-frequency gain D_g - C A^-1 B_g (its quasi-steady part, which a
        nonlinear steady model replaces: gust_increment_outputs), formed when first needed."""
        if self._gust_D_ss is None:
            self._gust_D_ss = self.gust_ss.steady_gain()
        return self._gust_D_ss

    def strip_gust_velocity(self, frames: StripFrames, t):
        """(N, 3) gust velocity at the strip points (m/s, G): what the nonlinear steady model sees."""
        return np.asarray(self.gust.velocity(t, frames.r_G, self.flow.velocity_G), dtype=float)

    def gust_normalwash_map(self, frames: StripFrames):
        """P (n_g, 3N): the normalwash at the gust points of gust velocities (N, 3) (flattened
        row-major) at the strip points, each point taking its strip's velocity along its normal."""
        _, n = self.gust_points_G(frames)
        strip = self.gust_points.strip
        P = np.zeros((strip.size, 3 * self.n_strips))
        for i in range(3):
            P[np.arange(strip.size), 3 * strip + i] = n[:, i]
        return P

    def gust_increment_outputs(self, frames, t):
        """The gust operator's outputs less their quasi-steady part for the gust the nonlinear
        steady model sees (the strip points' gust velocity along each gust point's normal):
        D_g w_g + E_g dw_g/dt - D_g,ss w_qs. With the aerodynamic states at their steady values a
        uniform steady gust then adds nothing to the steady model's loads (C x_g = -C A^-1 B_g w_g),
        and a gust varying over the chord keeps the operator's distribution beyond the strip points'."""
        w_qs = np.einsum("pi,pi->p", self.gust_points_G(frames)[1],
                         self.strip_gust_velocity(frames, t)[self.gust_points.strip])
        return self._gust_outputs(frames, t) - self.gust_D_ss @ w_qs

    # ----------------------------------------------------------------- aerodynamic states (ODE1)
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
        nodes = self.geometry.nodes
        idx = self.geometry.coordinate_indices()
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

    @contextmanager
    def held_aero_states(self):
        """Context for a static solve with the time-domain states enabled (a trim after
        enable_unsteady): their ODE1 equations become dx/dt = x, which Exudyn's static Newton
        ('ODE1 equations untested') solves to x = 0 in one step; on dx/dt = A x + B u its
        iterations diverge (the ODE1 residual and Jacobian it forms disagree in sign: with
        dx/dt = -x every iteration doubled x). The steady loads of a static solve do not depend
        on x. Afterwards the equations are restored and the states set to their steady values
        x = -A^-1 B u of the solved state, where enable_unsteady starts them."""
        if self.ode1_node is None:
            yield
            return
        mbs = self.model.mbs
        na = self.ss.n_states
        mbs.SetObjectParameter(self.ode1_object, "systemMatrix", np.eye(na))
        mbs.SetObjectParameter(self.ode1_object, "rhsUserFunction", lambda mbs_, t, item, x: [0.0] * na)
        try:
            yield
        finally:
            for name, value in self._ode1_matrix_parameters().items():
                mbs.SetObjectParameter(self.ode1_object, name, value)
            with self.aero_mode("steady"):
                u0 = self.kinematics(self.frames(CFG.Initial))
            x0 = -np.linalg.solve(self.ss.A, self.ss.B @ u0)
            sd = mbs.systemData
            for configuration in (CFG.Initial, CFG.Current):
                sd.SetODE1Coordinates(x0, configuration)
            self.invalidate_caches()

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
            remember(self._rhs_cache, key, rhs)
        return rhs

    # ----------------------------------------------------------------- Exudyn loads
    def _add_loads(self):
        mbs = self.model.mbs
        self.force_loads, self.torque_loads = [], []
        for j, elem in enumerate(self.geometry.elements):
            marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=elem, localPosition=[0.0, 0.0, 0.0]))
            self.force_loads.append(mbs.AddLoad(eii.LoadForceVector(
                markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, load, j=j: self._loads(t)[0][j])))
            self.torque_loads.append(mbs.AddLoad(eii.LoadTorqueVector(
                markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                loadVectorUserFunction=lambda mbs_, t, load, j=j: self._loads(t)[1][j])))
        self.model.load_numbers["aero." + "+".join(self.members)] = self.force_loads + self.torque_loads

    def _frozen_load(self, j, kind):
        """Load of strip j held at y_frozen = [F_n, M_p (, F_c)], rotating with its section: force
        F_n n (+ F_c c, the chordwise part of Kutta-Joukowski loads), moment M_p e_p (local to
        element j, so Exudyn's loads Jacobian differentiates it cheaply and exactly)."""
        C = self.geometry.rotation(j)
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

    def loads_G(self, t=0.0):
        """Strip forces and moments in G, each (N, 3), at the element midpoints, of the current
        state and mode at Exudyn time t (times the static load factor in a static solve)."""
        self.evaluations += 1
        frames = self.frames()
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
                    dy = dy + self.gust_increment_outputs(frames, t)
                N = self.n_strips
                F = F + dy[:N, None] * frames.normal_G
                M = M + dy[N:, None] * frames.pitch_axis_G
            ramp = self.load_factor(t)
            return (F, M) if ramp == 1.0 else (F * ramp, M * ramp)
        y = self.operator_outputs(t, frames)
        ramp = self.load_factor(t)
        return self.strip_loads_G(y if ramp == 1.0 else y * ramp, frames, t)

    def total_load_G(self, about_G=(0.0, 0.0, 0.0)):
        """Resultant aerodynamic force (3,) and moment (3,) about point about_G of the current
        state, N and N m."""
        with self.model.static_loading(False):
            F, M = self.loads_G()
        r = self.frames().r_G - np.asarray(about_G, dtype=float)
        return F.sum(axis=0), (M + np.cross(r, F)).sum(axis=0)

    # ----------------------------------------------------------------- evaluation
    def frames(self, configuration=CFG.Current):
        """StripFrames of the member's elements at their midpoints (StripGeometry.frames)."""
        return self.geometry.frames(configuration)

    def air_velocity(self, frames: StripFrames, t):
        """(N, 3) air velocity at the strip points at the current flow, G, m/s."""
        return air_velocity(frames, self.flow, t)

    def kinematics(self, frames: StripFrames = None, t=0.0):
        """Strip inputs u = [w_ref (N), w_slope (N)] of the current state and flow."""
        return strip_inputs(frames or self.frames(), self.flow, t)

    def kinematics_rate_velocity(self, frames: StripFrames, t=0.0):
        """Velocity part of du/dt at the current flow (aero_geometry.strip_input_rates)."""
        return strip_input_rates(frames, self.flow, t)

    def nonlinear_steady_loads(self, frames, t=0.0):
        """(F_G, M_G) of the nonlinear steady model for the current state, with the flap
        deflection of time t; in the 'unsteady' mode with a gust the strips' air velocity includes
        the gust velocity at the strip points (as it includes their motion), and
        air_velocity_offset when set."""
        V_rel = relative_air_velocity(frames, self.flow, t)
        if self.gust is not None and self.mode == "unsteady":
            V_rel = V_rel + self.strip_gust_velocity(frames, t)
        if self.air_velocity_offset is not None:
            V_rel = V_rel + self.air_velocity_offset
        w_slope = np.einsum("ij,ij->i", frames.omega_G, frames.pitch_axis_G)
        return self.steady_model(self, frames, V_rel, w_slope, self.flap_deflection_at(t))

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
        y = self.operator_outputs(t, frames)
        if not self.relative_speed_loads:
            return y
        return self.flow_operator.relative_speed_scaled(y, frames, relative_air_velocity(frames, self.flow, t))

    @property
    def relative_speed_loads(self):
        """True when the strip loads are Kutta-Joukowski's with the local relative air velocity
        (FlowOperator.kutta_joukowski: operators on the deformed geometry)."""
        return self.flow_operator.kutta_joukowski

    @property
    def trefftz_drag_loads(self):
        """True when the linear lattice's loads (relative_speed_loads, no nonlinear steady model)
        carry the Trefftz-plane induced drag of their circulation ([aero.vlm] induced_drag
        'trefftz'): the Kutta-Joukowski force of each strip's own relative velocity has none."""
        return self.flow_operator.trefftz_drag and self.steady_model is None

    def strip_loads_G(self, y, frames, t=0.0):
        """(F, M) (N, 3) in G of operator outputs y (2N,) on the strips of `frames` at the current
        flow (FlowOperator.strip_loads_G, with the induced drag when trefftz_drag_loads)."""
        V_rel = relative_air_velocity(frames, self.flow, t) if self.relative_speed_loads else None
        return self.flow_operator.strip_loads_G(y, frames, V_rel, self.trefftz_drag_loads)

    def induced_drag(self, y, frames, lattice=None):
        """D (N,) N: the Trefftz-plane induced drag of operator outputs y (2N,) at the current flow
        (FlowOperator.induced_drag), shed from the operator's lattice or `lattice`."""
        return self.flow_operator.induced_drag(y, frames, lattice)

    def induced_drag_jacobian(self, y, frames):
        """dD/dF_n (N, N) of induced_drag at operator outputs y (FlowOperator.induced_drag_jacobian)."""
        return self.flow_operator.induced_drag_jacobian(y, frames)

    def chordwise_load_part(self, y, u):
        """F_c (N,) the chordwise force (along c) of operator outputs y (2N,) at strip inputs u
        (2N,) of a strip at rest in the current state (FlowOperator.chordwise_load_part)."""
        return self.flow_operator.chordwise_load_part(y, u, self.frames())

    # ----------------------------------------------------------------- Jacobians of a state
    def strip_input_jacobians(self, free, state=None, h=1e-7):
        """T_q (2N, n) and T_v (2N, n) of the strip inputs with respect to the coordinates `free`
        (indices into the ODE2 vector) and the inputs u0 (2N,), at `state` (SystemState; default: the
        model's initial state) and the current flow (StripGeometry.input_jacobians)."""
        q0 = self.model.mbs.systemData.GetODE2Coordinates(CFG.Initial) if state is None else state.q
        return self.geometry.input_jacobians(free, q0, self.flow, h)

    def chordwise_velocity_jacobian(self, free, state, direction_G=None):
        """T_c (N, n): d(v_j . c_j)/dq_t of the strips' chordwise velocities at `state` (exact:
        linear in q_t); with direction_G (3,) d(v_j . direction_G)/dq_t instead."""
        return self.geometry.velocity_jacobian(free, state.q, direction_G)

    def chord_airspeed_jacobian(self, free, state, h=1e-7):
        """T_Vc (N, n): d(V . c_j)/dq of the onset flow's component along the strips' chords at
        `state` (at rest), by central differences of the section frames."""
        return self.geometry.chord_component_jacobian(free, state.q, self.flow.velocity_G, h)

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
