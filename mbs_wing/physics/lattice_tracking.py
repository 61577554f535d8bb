"""Time-domain runs on a vortex lattice that follows the deformed wing.

A coupling whose operator follows the deformed geometry (the VLM's GeometricOperator under
[aero.vlm] geometry = 'deformed') starts a time run with the operator of its static (or trim)
state. `LatticeTracker.after_step` checks, at the end of every time step, the largest
panel-corner displacement of the member's current shape from the shape the operator was built on
(the span stations' leading and trailing edges, mean chords, less their mean displacement, within
the mirror plane if there is one: a translated lattice has the same operator; a few Exudyn node
outputs and one vectorised norm). When it exceeds the tolerance ([aero.vlm] time_domain_tolerance,
or the operator's `time_domain_tolerance` attribute when set) the operator is rebuilt on the current shape
and the integration goes on with it:

* the wake keeps its discretisation: the rebuilt lattice sheds into wake rings at the same
  distances behind the trailing edge (the first operator's wake panel edges, in metres), with the
  same transport (its trailing-edge delay of half the first lattice's trailing-edge panel: a
  deformed lattice's differs by its spanwise interpolation only, measured 4e-7 relative on the
  Patil wing bent by 0.3 chords, which moves the reduced matrices by 2e-7 and the steady gain
  not at all), so each wake state is the circulation of the same ring before and after and only
  the lattice's part is assembled again (influence coefficients and section loads);
* with the balanced wake reduction, the rebuilt full model (A, B, C of the new lattice) is
  projected onto the balanced basis of the first operator (x_b = T_l x_full, x_full ~ T_r x_b)
  and reduced to the same order by the same method. The reduced states then keep their meaning,
  the same combinations of wake-ring circulations, and carry across unchanged: what is conserved
  is the wake's shed circulation (the full wake's exactly; the reduced one's as far as the
  basis represents it). The bound circulation Gamma_b = P_b x + Q_b w is algebraic: it is solved
  again on the new lattice, so the loads change by the effect of the lattice's move (of the order
  of the tolerance), measured at every rebuild (`load_jump`: the largest change of the strip
  normal forces just before and just after, relative to their largest value);
* the steady gain (the free-flight increment's reference) and the gust operator (its points fixed
  in the strips' section frames of the new shape) follow the new operator; the added mass (the
  acceleration part of E du/dt, an Exudyn mass matrix of the initial state) stays as it was, as
  in runs without rebuilding.

Each rebuild is recorded (`summary()`: time, displacement, load jump, the projected reduced
model's steady-gain error against the exact gain of the new lattice with check_steady_gain)
together with the geometry every operator of the run belongs to.
"""
import time
from dataclasses import replace

import numpy as np
import exudyn as exu

from aero.model_reduction import BalancedBasis, ReducedOperator, cached_balanced_basis
from aero.vlm_unsteady import StateSpace, UnsteadyVLM, WakeSettings

from .aero_geometry import edge_points

CFG = exu.ConfigurationType


class _UnitFlow:
    """Unit speed and density along a direction (the operator's scale-free model)."""

    def __init__(self, direction_G):
        self.velocity_G = np.asarray(direction_G, float)
        self.speed, self.density = 1.0, 1.0


class _LatticePart(UnsteadyVLM):
    """The lattice's part of an UnsteadyVLM (influence coefficients, bound circulation, section
    loads) without its wake transport: a rebuilt lattice takes the first operator's."""

    def _assemble(self):
        self._assemble_circulation()


class ProjectedProvider:
    """The VLM provider (aero.interface.vlm_operator's interface) of a lattice rebuilt during a
    time run: the new lattice's full model on the first operator's wake edges, reduced in the first
    operator's balanced basis (or unreduced when the first was). `provider` is the new lattice's
    plain provider (lattice, gust points, its own exact steady gain)."""

    def __init__(self, provider, tracker):
        self._plain = provider
        self._tracker = tracker
        self.lattice = provider.lattice
        self.gust_points = provider.gust_points
        self._W_kin = self.lattice.kinematics_to_normalwash()
        self._units = {}
        self.reduction = tracker.reduction

    def unsteady_model(self, flow):
        return UnsteadyVLM(self.lattice, np.asarray(flow.velocity_G, float), float(flow.density),
                           wake=self._tracker.pinned_wake(self.lattice))

    def _unit(self, flow):
        v = np.asarray(flow.velocity_G, float)
        e_v = v / np.linalg.norm(v)
        key = tuple(np.round(e_v, 12))
        if key not in self._units:
            self._units = {key: self._tracker.unit_model(self.lattice, e_v)}
        return self._units[key], float(np.linalg.norm(v)), float(flow.density)

    def normalwash_state_space(self, flow):
        ss, V, rho = self._unit(flow)
        return ss.at_flow(V, rho)

    def __call__(self, flow):
        return self.normalwash_state_space(flow).with_input_map(self._W_kin, "kinematics")

    def steady_gain(self, flow):
        """The steady gain of the run's (projected) model: its aerodynamic states are in
        equilibrium with it, so a free flight's unsteady increment C x + (D - D_ss) u vanishes in
        steady flow (the new lattice's exact gain: exact_steady_gain)."""
        return self(flow).steady_gain()

    def exact_steady_gain(self, flow):
        return np.asarray(self._plain.steady_gain(flow), float)


class LatticeTracker:
    """Follows the deformed wing with the operator of `coupling` during time runs (module
    docstring). tolerance: mean chords (default: the operator's time_domain_tolerance)."""

    def __init__(self, coupling, tolerance=None):
        self.coupling = coupling
        self.operator = coupling.operator
        self.tolerance = float(self.operator.rule.time_tolerance if tolerance is None else tolerance)
        self.initial = dict(coupling.aero_geometry)
        self.reduction = coupling.state_reduction
        self.events = []
        # also measure each rebuilt reduced model's steady gain against the new lattice's exact one
        # (a steady solve of the lattice per rebuild: for checks)
        self.check_steady_gain = False
        self.wall_time = 0.0  # s spent in the checks and rebuilds (after_step)
        self._first = None    # the first operator's model, wake and basis (at the first rebuild)

    @staticmethod
    def applies(coupling):
        """True for an operator that follows the deformed geometry and has wake states to carry."""
        op = coupling.operator
        rule = getattr(op, "rule", None)
        return (rule is not None and rule.geometry == "deformed" and hasattr(op, "follow")
                and getattr(op, "normalwash_state_space", None) is not None and coupling.ss.n_states > 0)

    # ------------------------------------------------------------ the first operator
    def _first_model(self):
        """The first operator's unit-flow model along the flow, its wake edges and (with the
        reduction) its balanced basis (the one its reduction used: cached by content)."""
        if self._first is None:
            flow = self.coupling.flow
            e_v = np.asarray(flow.velocity_G, float) / flow.speed
            model = self.operator.unsteady_model(_UnitFlow(e_v))
            first = {"model": model, "direction": e_v, "basis": None}
            if self.reduction is not None:
                basis_of = getattr(self.operator, "reduction_basis", None)
                first["basis"] = None if basis_of is None else basis_of(_UnitFlow(e_v))
                if first["basis"] is None:
                    full = model.state_space("normalwash", "section")
                    first["basis"] = cached_balanced_basis(full.A, full.B, full.C, model.state_matrix_structure())
            self._first = first
        return self._first

    def pinned_wake(self, lattice):
        """WakeSettings that give `lattice` the first operator's wake edges (m)."""
        model = self._first_model()["model"]
        cbar = lattice.mean_chord
        return replace(WakeSettings(**vars(model.wake)), length_chords=float(model.edges[-1]) / cbar,
                       first_panel_chords=float(model.edges[1] - model.edges[0]) / cbar, n_panels=model.K)

    def _transport(self):
        """The first operator's wake transport (A_T, T0: A = A_T + T0 Pb[te], B = T0 Qb[te]) and,
        with the reduction, its products with the balanced basis (computed once)."""
        first = self._first_model()
        if "A_T T_r" not in first and first["basis"] is not None:
            m, basis = first["model"], first["basis"]
            first["A_T T_r"] = m.A_T @ basis.T_r
            first["T_l A_T T_r"] = basis.T_l @ first["A_T T_r"]
            first["T_l T0"] = basis.T_l @ m.T0
        return first

    def unit_model(self, lattice, e_v):
        """Normalwash state space at unit speed and density of `lattice` on the pinned wake,
        reduced in the first operator's basis to its order (or full).

        The wake's transport (its ring edges and the trailing-edge delay) is the first operator's,
        so only the lattice's part is assembled (influence coefficients, Gamma_b = Pb x + Qb w,
        section-load matrices) and the reduced matrices come from products with the basis:
        A_b = T_l A_T T_r + (T_l T0)(Pb[te] T_r), B_b = (T_l T0) Qb[te],
        C_b = G_circ Pb T_r + G_rate Pb A T_r, D = G_circ Qb + G_rate Pb B, E = G_rate Qb (the
        lattice's state_space in the basis, without its dense A)."""
        first = self._transport()
        if not np.allclose(e_v, first["direction"], rtol=0.0, atol=1e-12):
            raise RuntimeError("a rebuilt lattice's flow direction differs from the first operator's")
        part = _LatticePart(lattice, e_v, 1.0, wake=self.pinned_wake(lattice))
        if part.K != first["model"].K or not np.allclose(part.edges, first["model"].edges, rtol=1e-12, atol=0.0) \
                or not np.array_equal(part.te_idx, first["model"].te_idx):
            raise RuntimeError("the rebuilt lattice's wake rings differ from the first operator's")
        m0, basis = first["model"], first["basis"]
        te = part.te_idx
        GrPb = part.G_rate @ part.Pb
        D = part.G_circ @ part.Qb + (GrPb @ m0.T0) @ part.Qb[te]
        E = part.G_rate @ part.Qb
        if basis is None:
            A = m0.A_T + m0.T0 @ part.Pb[te]
            return StateSpace(A, m0.T0 @ part.Qb[te], part.G_circ @ part.Pb + GrPb @ A, D, E, "normalwash", "section")
        PbT = part.Pb @ basis.T_r
        A_b = first["T_l A_T T_r"] + first["T_l T0"] @ PbT[te]
        B_b = first["T_l T0"] @ part.Qb[te]
        C_b = part.G_circ @ PbT + GrPb @ (first["A_T T_r"] + m0.T0 @ PbT[te])
        # A_b, B_b and C_b are already in the balanced coordinates: reduce with an identity basis
        balanced = BalancedBasis(basis.hsv, np.eye(A_b.shape[0]), np.eye(A_b.shape[0]))
        rom = ReducedOperator(balanced, int(self.reduction["states"]), self.reduction["method"], A_b, C_b)
        A, B, C, D = rom.matrices(B_b, D)
        return StateSpace(A, B, C, D, E, "normalwash", "section")

    # ------------------------------------------------------------ stepping
    def moved(self, sections):
        """Largest panel-corner displacement (mean chords) of `sections` from the operator's
        geometry after removing the corners' mean displacement: a common translation of the lattice
        (its wake shed along the same free stream) leaves every influence coefficient, and so the
        operator, as it is (with a mirror plane only a translation within it: its image moves
        the same way)."""
        op = self.operator
        d = np.concatenate([p - q for p, q in zip(edge_points(sections), edge_points(op.sections))])
        shift = d.mean(axis=0)
        if op.lattice.mirror_plane == "xz":
            shift[1] = 0.0   # a shift normal to the mirror plane moves the image the other way
        d -= shift
        return float(np.sqrt(np.einsum("ij,ij->i", d, d).max()) / op.geometry.mean_chord)

    def after_step(self, t):
        """Rebuild the operator on the current shape if its shape moved by more than the tolerance."""
        start = time.perf_counter()
        sections = self.operator.geometry.sections()
        moved = self.moved(sections)
        if moved > self.tolerance:
            self.rebuild(sections, float(t), moved)
        self.wall_time += time.perf_counter() - start

    def rebuild(self, sections, t, moved):
        cp = self.coupling
        op = self.operator
        op.geometry.check_folds(sections, f"time integration at t = {t:.6g} s, V = {cp.flow.speed:g} m/s")
        self._first_model()   # of the operator still in place
        N = cp.n_strips
        y_before = cp.strip_outputs(t)[:N]
        D_before = cp.D_ss
        provider = ProjectedProvider(op._build(sections), self)
        # the GeometricOperator now belongs to `sections` (what its follow() does, with the
        # projected provider in place of a freshly reduced one)
        op._provider = provider
        op.sections = sections
        op.built_at = op.geometry.displacement(sections)
        op.rebuilds += 1
        cp.adopt_operator_geometry()
        # the ODE1 rates of the new operator at the carried states (Exudyn's next trapezoidal step)
        cp.model.mbs.systemData.SetODE1Coordinates_t(np.asarray(cp.aero_state_rates(t)), CFG.Current)
        y_after = cp.strip_outputs(t)[:N]
        scale = max(float(np.abs(y_before).max()), 1e-300)
        event = {"t": t, "moved_chords": float(moved), "built_at_displacement": float(op.built_at),
                 "load_jump": float(np.abs(y_after - y_before).max() / scale),
                 # what the lattice's move alone does to the steady loads of the present inputs
                 "steady_load_change": float(np.abs(((cp.D_ss - D_before) @ cp.kinematics(None, t))[:N]).max() / scale)}
        if self.check_steady_gain:
            exact = provider.exact_steady_gain(cp.flow)
            event["steady_gain_error"] = float(np.abs(cp.D_ss - exact).max() / np.abs(exact).max())
        self.events.append(event)

    def summary(self, since=0):
        """{follows: True, tolerance (mean chords), rebuilds, wall_time_s (the checks and rebuilds
        of every run so far), rebuild_times (s), operators: the
        geometry of each operator of the run (the first: the static state's; then one per rebuild
        with its time, displacement from the reference and from the previous operator (mean
        chords), load jump, steady_load_change (what the lattice's move alone does to the steady
        loads of the present inputs, relative) and steady-gain error), carried: what the rebuilds
        conserve}. since: the rebuilds from this index on (a later run of the same coupling; its
        first operator is the one the earlier runs ended with)."""
        if since == 0:
            operators = [dict(self.initial, t_from=0.0)]
        else:
            last = self.events[since - 1]
            operators = [{"aero_geometry": "deformed", "t_from": 0.0,
                          "built_at_displacement": last["built_at_displacement"]}]
        events = self.events[since:]
        for e in events:
            operators.append({"aero_geometry": "deformed", "t_from": e["t"],
                              "built_at_displacement": e["built_at_displacement"],
                              "moved_from_previous": e["moved_chords"], "load_jump": e["load_jump"],
                              "steady_load_change": e["steady_load_change"],
                              **({"steady_gain_error": e["steady_gain_error"]} if "steady_gain_error" in e else {})})
        return {"follows": True, "tolerance": self.tolerance, "rebuilds": len(events), "wall_time_s": self.wall_time,
                "rebuild_times": [e["t"] for e in events],
                "max_load_jump": max((e["load_jump"] for e in events), default=0.0),
                "carried": "wake-ring circulations (same rings; reduced states in the first operator's balanced basis)",
                "operators": operators}


def track_lattice(coupling):
    """A LatticeTracker for `coupling` registered as a time-step hook of its model, or None when
    its operator does not follow the deformed geometry. The tolerance is the operator's
    `time_domain_tolerance` when set (mean chords; a very large value keeps the static state's
    operator throughout), else the rule's time_domain_tolerance."""
    if not LatticeTracker.applies(coupling):
        return None
    tracker = LatticeTracker(coupling, getattr(coupling.operator, "time_domain_tolerance", None))
    hooks = getattr(coupling.model, "time_step_hooks", None)
    if hooks is None:
        hooks = coupling.model.time_step_hooks = []
    # one tracker per coupling: a coupling enabled again replaces its earlier one
    hooks[:] = [h for h in hooks if getattr(getattr(h, "__self__", None), "coupling", None) is not coupling]
    hooks.append(tracker.after_step)
    return tracker


def time_domain_geometry(coupling, since=0):
    """The geometry record of a time run for result JSON: the tracker's summary (of the rebuilds
    from index `since`), or the operator's geometry (AeroCoupling.aero_geometry) with follows False."""
    tracker = getattr(coupling, "lattice_tracker", None)
    if tracker is None:
        return dict(coupling.aero_geometry, follows=False)
    return tracker.summary(since)


def rebuild_count(coupling):
    """Rebuilds so far of the coupling's time runs (the `since` of the next run's record)."""
    tracker = getattr(coupling, "lattice_tracker", None)
    return 0 if tracker is None else len(tracker.events)
