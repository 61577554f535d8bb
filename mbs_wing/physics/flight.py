"""Free flight: trim of a free-flying flexible aircraft in steady symmetric flight and its
linearisation about the trimmed, deformed state (rigid-body, flexible and aerodynamic states in
one eigenproblem), with identification of the phugoid and the short period.

Representation of the steady flight: the aircraft is at rest in the model frame G (its trim
attitude) and the air streams past it, V_air = V (cos alpha, 0, sin alpha) (the nose points to
-x_G, the section chords run along +x_G). Gravity is turned with the attitude: for a flight-path
angle gamma the pitch attitude is theta = alpha + gamma and g_G = g (sin theta, 0, -cos theta).
Perturbations of the body velocity change the air velocity relative to the structure exactly as
a body moving through still air would (uniform flow: position does not matter), so the
linearisation equals that of the moving aircraft in the usual body-fixed description.

Trim: the free body is held at its trim position by coordinate constraints on the body node
(x, z and pitch; a symmetric half model has lateral translation, roll and yaw fixed already);
the nonlinear static aeroelastic solution is found for the trim variables (angle of attack,
thrust per propulsor, control-surface deflections by name) and the constraint reactions are the trim residual,
driven to zero by Newton's method. The supports are then deactivated for the free-free
linearisation.
"""
from dataclasses import dataclass, field, replace

import numpy as np
import exudyn as exu
import exudyn.itemInterface as eii

from .aeroelastic import static_aeroelastic, linearise_coupled
from .linear import rigid_body_motions
from ..errors import InputError, SolverError, stop_if_interrupted
from .static import StaticSettings

OVT = exu.OutputVariableType

#: finite-difference step (rad) of a control deflection in the trim Jacobian
CONTROL_STEP = 1e-4


@dataclass
class Propulsor:
    """Thrust share x T (T a trim variable, the thrust of one full propulsor) along direction_S
    (section frame of the beam at arc length s of member, follows the structure), applied at
    offset_S (m) from the reference axis. share: 0.5 for a propulsor on the symmetry plane of a
    half model."""

    member: str
    s: float
    direction_S: tuple = (0.0, 1.0, 0.0)
    offset_S: tuple = (0.0, 0.0, 0.0)
    share: float = 1.0


@dataclass
class PointDrag:
    """Parasite drag of a body outside the aerodynamic strips (pod, fuselage): area x cd (m^2)
    at offset_S (section frame of member at arc length s, which must be a node), along the local
    relative air velocity. share: 0.5 for a body on the symmetry plane of a half model.
    strip_before_node: carried by the strip before the node instead of the one after it (the
    mirror image of a drag point of the right half on the left half of a full-span model)."""

    member: str
    s: float
    area: float
    cd: float
    offset_S: tuple = (0.0, 0.0, 0.0)
    share: float = 1.0
    strip_before_node: bool = False


@dataclass
class TrimSettings:
    """variables: which of alpha (rad), thrust (N per propulsor) and the control deflections (rad,
    by control name; 'flap' the single flap of a case without a control list) are solved for (the
    others keep `initial`); bounds: name -> (low, high); tolerance: residual force relative to the
    weight; max_iterations: Newton iterations; steps: finite-difference steps per variable."""

    variables: tuple = ("alpha", "thrust", "flap")
    initial: dict = field(default_factory=lambda: {"alpha": 0.05, "thrust": 0.0, "flap": 0.0})
    bounds: dict = field(default_factory=lambda: {"alpha": (-0.3, 0.3), "thrust": (-1e5, 1e5), "flap": (-0.5, 0.5)})
    tolerance: float = 1e-6
    max_iterations: int = 25
    steps: dict = field(default_factory=lambda: {"alpha": 1e-4, "thrust": 1e-2, "flap": 1e-4})
    # a tight static tolerance: the trim Jacobian is a finite difference of the reactions
    static: StaticSettings = field(default_factory=lambda: StaticSettings(n_steps=2, relative_tolerance=1e-8))


@dataclass
class TrimResult:
    """Trimmed state: alpha (rad), thrust (N per propulsor), controls (name -> deflection, rad:
    every control surface, trimmed or fixed), residual [Fx, Fz, My]
    (N, N, N m; reactions of the supports), iterations, weight (N), tip_deflection (m, along z_G,
    of each member's last node), state (SystemState of the trimmed, deformed aircraft at rest in
    the stream: the starting point of linearisation and free-flight runs)."""

    alpha: float
    thrust: float
    controls: dict
    residual: np.ndarray
    iterations: int
    weight: float
    tip_deflection: dict
    state: object = None

    def values(self):
        """The trim variables' values: {alpha, thrust, <control>: deflection} (SI): the initial
        values of a neighbouring trim."""
        return {"alpha": self.alpha, "thrust": self.thrust, **self.controls}

    @property
    def flap(self):
        """Deflection (rad) of the control named 'flap' (the single flap of a case without a
        control list); 0 without one."""
        return float(self.controls.get("flap", 0.0))


@dataclass
class FlightMode:
    """An identified mode: name, eigenvalue, frequency (rad/s), damping ratio, rigid-body content
    (fraction of the eigenvector's body-node motion in [forward speed, plunge, pitch])."""

    name: str
    eigenvalue: complex
    frequency_rad_s: float
    damping_ratio: float
    content: np.ndarray
    vector: np.ndarray = None   # the coupled eigenvector z = [q, q_t, x_a] (free coordinates)


PHUGOID_FORWARD = 0.25     # least forward-speed share of the kinetic energy of a phugoid
CLASSICAL_RIGID_SHARE = 0.9  # a classical short period keeps >= 90 % of its kinetic energy in rigid-body motion
SHORT_PERIOD_PITCH = 0.01  # least pitch share of the kinetic energy of a short period (a light wing pitches with little energy)


class FreeFlight:
    """Trim and free-flight linearisation of an AeroCoupling whose model has a free body
    (RigidBodySpec, symmetric_half for a half model). propulsors: list of Propulsor; controls:
    name -> (N,) surface deflection per unit control deflection of each strip (physics.controls;
    default: one control 'flap' on the strips of the boolean mask flap_strips (N,), default all);
    flight_path_deg: gamma; gravity (m/s^2)."""

    def __init__(self, coupling, propulsors=(), flap_strips=None, flight_path_deg=0.0, gravity=9.81, drags=(),
                 controls=None):
        model = coupling.model
        if model.body_node is None:
            raise InputError("root.type", "free flight needs a free-floating body (root type 'free_body')")
        if model.spec.gravity_G is not None:
            raise InputError("environment.gravity", "leave it zero for free flight: gravity follows the trim attitude")
        self.coupling = coupling
        self.model = model
        self.gravity = float(gravity)
        self.flight_path = np.deg2rad(flight_path_deg)
        if controls is None:
            mask = np.ones(coupling.n_strips, bool) if flap_strips is None else np.asarray(flap_strips, bool)
            controls = {"flap": mask.astype(float)}
        self.control_gains = {name: np.asarray(gain, float) for name, gain in controls.items()}
        for name, gain in self.control_gains.items():
            if gain.shape != (coupling.n_strips,):
                raise InputError(f"controls.{name}", f"needs one gain per strip ({coupling.n_strips}), got {gain.shape}")
        self.alpha, self.thrust = 0.0, 0.0
        self.controls = {name: 0.0 for name in self.control_gains}
        mbs = model.mbs
        self.symmetric = model.spec.body.symmetric_half
        # gravity: dead mass-proportional loads on every body, direction set by the attitude
        bodies = [e for h in model.members.values() for e in h.elements]
        bodies += model.offset_mass_objects + model.point_mass_objects + [model.body_object]
        self.gravity_loads = [mbs.AddLoad(eii.LoadMassProportional(markerNumber=mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=b)),
                                                                    loadVector=[0.0, 0.0, 0.0])) for b in bodies]
        self.thrust_loads, self.thrust_directions, self.thrust_markers = [], [], []
        self.thrust_schedule, self.thrust_schedule_loads = None, []
        for i, p in enumerate(propulsors):
            h = model.members.get(p.member)
            if h is None:
                raise InputError(f"flight.propulsors[{i}].member", f"unknown member {p.member!r}")
            k, x = h.locate(p.s, f"flight.propulsors[{i}].s")
            d = np.asarray(p.direction_S, float)
            if d.shape != (3,) or np.linalg.norm(d) == 0:
                raise InputError(f"flight.propulsors[{i}].direction", "must be a non-zero 3-vector")
            # the marker frame is the element's section frame at x: the thrust follows it
            marker = mbs.AddMarker(eii.MarkerBodyRigid(bodyNumber=h.elements[k], localPosition=[x, p.offset_S[1], p.offset_S[2]]))
            if not (np.isfinite(p.share) and p.share > 0):
                raise InputError(f"flight.propulsors[{i}].share", f"must be > 0, got {p.share!r}")
            self.thrust_directions.append(p.share * d / np.linalg.norm(d))
            self.thrust_markers.append(marker)
            self.thrust_loads.append(mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0.0, 0.0, 0.0],
                                                                     bodyFixed=True)))
        # trim supports on the body node: x, z, pitch (the rest is held by symmetry or also here)
        coords = (0, 2, 4) if self.symmetric else (0, 1, 2, 3, 4, 5)
        self.supports = [model.constrain_coordinate(model.body_node, c) for c in coords]
        self.support_coordinates = coords
        model.assemble()
        self.weight = model.total_mass() * self.gravity
        for i, pd in enumerate(drags):
            self._attach_drag(pd, f"flight.drag_points[{i}]")

    def _attach_drag(self, pd, where):
        """Attach a PointDrag to the strip of the element next to its node (initial geometry) of its
        member, a lifting member of the coupling."""
        model, cp = self.model, self.coupling
        if pd.member not in cp.members:
            raise InputError(f"{where}.member", f"must be a lifting member (its strip carries the drag): "
                             f"{', '.join(cp.members)}; got {pd.member!r}")
        h = model.members[pd.member]
        strips = cp.geometry.member_strips[pd.member]
        i = int(np.argmin(np.abs(h.axis.s - pd.s)))
        if abs(h.axis.s[i] - pd.s) > 1e-6 * max(h.axis.s[-1], 1.0):
            raise InputError(f"{where}.s", f"must be at a node of {pd.member!r} (nearest {h.axis.s[i]:.6g} m)")
        for name in ("area", "cd", "share"):
            value = getattr(pd, name)
            if not (np.isfinite(value) and value >= 0) or (name == "share" and value == 0):
                raise InputError(f"{where}.{name}", f"must be a finite {'> 0' if name == 'share' else '>= 0'}, got {value!r}")
        r_node = model.node_positions(pd.member, exu.ConfigurationType.Initial)[i]
        C_node = model.node_rotations(pd.member, exu.ConfigurationType.Initial)[i]
        r_point = r_node + C_node @ np.asarray(pd.offset_S, float)
        n_member = strips.stop - strips.start
        strip = strips.start + (max(i - 1, 0) if pd.strip_before_node else min(i, n_member - 1))
        frames = cp.frames(exu.ConfigurationType.Initial)
        cp.add_point_drag(strip, frames.C_GS[strip].T @ (r_point - frames.r_G[strip]), pd.area * pd.cd * pd.share)

    # ------------------------------------------------------------------ trim variables
    def set_state(self, alpha, thrust, controls=None):
        """Apply the trim variables: flow direction, gravity direction, thrust, control deflections
        (name -> rad; controls not given keep their present deflection)."""
        self.alpha, self.thrust = float(alpha), float(thrust)
        self.controls.update({name: float(value) for name, value in (controls or {}).items()})
        mbs = self.model.mbs
        theta = self.alpha + self.flight_path
        g = self.gravity * np.array([np.sin(theta), 0.0, -np.cos(theta)])
        for load in self.gravity_loads:
            mbs.SetLoadParameter(load, "loadVector", list(g))
        for load, d in zip(self.thrust_loads, self.thrust_directions):
            mbs.SetLoadParameter(load, "loadVector", list(self.thrust * d))
        # in place, as the gravity and thrust loads above: the trim variables are the state of the
        # flight the coupling is left in (the static solves of the trim iteration, and after the
        # trim its linearisation and time runs, read this flow direction and flap)
        cp = self.coupling
        cp.flap_deflection = self.strip_deflection(self.controls)
        cp.set_flow(replace(cp.flow, direction_G=(np.cos(self.alpha), 0.0, np.sin(self.alpha))))

    def strip_deflection(self, controls):
        """(N,) surface deflection (rad) of every strip for control deflections (name -> rad)."""
        from .controls import strip_deflection
        return strip_deflection(self.control_gains, controls)

    def set_thrust_schedule(self, schedule):
        """Thrust change history in the time domain: schedule(t) (N per propulsor, scaled by its
        share like the trim thrust) added along every propulsor's direction in dynamic load
        evaluations (zero in static solves); None removes it. The loads are added to the model
        on first use (the model is re-assembled)."""
        self.thrust_schedule = schedule
        if schedule is not None and not self.thrust_schedule_loads:
            mbs = self.model.mbs
            for marker, d in zip(self.thrust_markers, self.thrust_directions):
                self.thrust_schedule_loads.append(mbs.AddLoad(eii.LoadForceVector(
                    markerNumber=marker, loadVector=[0.0, 0.0, 0.0], bodyFixed=True,
                    loadVectorUserFunction=lambda mbs_, t, load, d=d: self._scheduled_thrust(t, d))))
            self.model.assemble()

    def _scheduled_thrust(self, t, direction):
        if self.thrust_schedule is None or self.model.in_static_solve:
            return [0.0, 0.0, 0.0]
        return list(self.thrust_schedule(t) * direction)

    def supports_active(self, active):
        for obj in self.supports:
            self.model.mbs.SetObjectParameter(obj, "activeConnector", bool(active))

    def reactions(self):
        """Support reactions [Fx, Fz, My] (N, N, N m) of the current static state."""
        out = {}
        for c, obj in zip(self.support_coordinates, self.supports):
            out[c] = float(self.model.mbs.GetObjectOutput(obj, OVT.Force))
        return np.array([out[0], out[2], out[4]])

    def residual(self, values, settings: TrimSettings):
        """Trim residual (3,) for trim variable values (dict), after a static solve."""
        v = {"alpha": self.alpha, "thrust": self.thrust, **self.controls, **values}
        self.set_state(v["alpha"], v["thrust"], {name: v[name] for name in self.control_gains})
        try:
            static_aeroelastic(self.coupling, replace(settings.static))
        except SolverError:
            # a tight tolerance can stagnate on round-off for very stiff wings: accept a looser one
            static_aeroelastic(self.coupling, replace(settings.static, relative_tolerance=max(1e-5, 100 * settings.static.relative_tolerance)))
        return self.reactions()

    def trim(self, settings: TrimSettings = None, speed=None):
        """Trim for steady flight at the coupling's (or the given) speed. Returns a TrimResult;
        raises SolverError (with the last iterate) when no trim is found within the bounds."""
        settings = settings or TrimSettings()
        cp = self.coupling
        if speed is not None:
            # in place: the trim's speed is part of the flight state it leaves the coupling in (set_state
            # keeps it while it turns the flow with alpha)
            cp.set_flow(replace(cp.flow, speed=float(speed)))
        names = [n for n in settings.variables]
        known = ("alpha", "thrust", *self.control_gains)
        for n in names:
            if n not in known:
                raise InputError("flight.trim.variables", f"trim variable {n!r} names no control surface; choose from "
                                 f"{', '.join(known)}")
        equations = len(names)
        if equations > 3:
            raise InputError("flight.trim.variables", "at most three trim variables (x force, z force, pitch moment)")
        if sum(n in self.control_gains for n in names) > 1:
            raise InputError("flight.trim.variables", "at most one control surface as a trim variable (it balances "
                             "the pitch moment)")
        self.supports_active(True)
        x = np.array([settings.initial.get(n, 0.0) for n in names], float)
        fixed = {n: settings.initial.get(n, 0.0) for n in known if n not in names}
        steps = {n: settings.steps.get(n, CONTROL_STEP) for n in names}
        bounds = {n: settings.bounds.get(n, (-0.5, 0.5)) for n in names}
        scale = np.array([self.weight, self.weight, self.weight * 1.0])
        # which residual equations the variables balance: thrust -> x force, alpha -> z force,
        # a control -> pitch moment; with fewer variables the first equations in this order
        order = {"thrust": 0, "alpha": 1}
        rows = sorted(order.get(n, 2) for n in names)

        def F(xv):
            values = dict(fixed)
            values.update(dict(zip(names, xv)))
            return self.residual(values, settings)[rows] / scale[rows]

        r = F(x)
        for it in range(1, settings.max_iterations + 1):
            if np.max(np.abs(r)) < settings.tolerance:
                break
            J = np.zeros((len(rows), len(names)))
            for j, n in enumerate(names):
                dx = np.zeros_like(x)
                dx[j] = steps[n]
                J[:, j] = (F(x + dx) - r) / dx[j]
            try:
                step = np.linalg.lstsq(J, -r, rcond=None)[0]
            except np.linalg.LinAlgError:
                raise SolverError("trim: singular trim Jacobian (a trim variable has no effect)", step=it) from None
            lam = 1.0
            for _ in range(8):  # backtracking line search inside the bounds
                trial = x + lam * step
                inside = all(bounds[n][0] <= trial[j] <= bounds[n][1] for j, n in enumerate(names))
                if inside:
                    try:
                        r_trial = F(trial)
                    except SolverError:
                        stop_if_interrupted()   # a solve stopped by Ctrl-C is not a bad trial step
                        r_trial = None
                    if r_trial is not None and np.max(np.abs(r_trial)) < np.max(np.abs(r)):
                        break
                lam *= 0.5
            else:
                values = ", ".join(f"{n} = {v:.5g}" for n, v in zip(names, x))
                raise SolverError(f"trim: no trim within the bounds {bounds} (last iterate {values}, "
                                  f"residual {np.max(np.abs(r)):.3e} of the weight)", step=it,
                                  residual=float(np.max(np.abs(r))))
            x, r = trial, r_trial
        else:
            raise SolverError(f"trim: not converged in {settings.max_iterations} iterations, residual "
                              f"{np.max(np.abs(r)):.3e} of the weight", step=settings.max_iterations,
                              residual=float(np.max(np.abs(r))))
        values = dict(fixed)
        values.update(dict(zip(names, x)))
        full = self.residual(values, settings)
        tips = {m: float(self.model.tip_displacement(m)[2]) for m in self.model.members}
        return TrimResult(alpha=self.alpha, thrust=self.thrust, controls=dict(self.controls), residual=full, iterations=it,
                          weight=self.weight, tip_deflection=tips, state=self.model.state())

    # ------------------------------------------------------------------ linearisation
    def linearise(self, state=None):
        """Coupled linear system about `state` (the `.state` of a TrimResult; default: the model's
        initial state, which trim leaves at the trimmed one) with the body free (supports off)."""
        self.supports_active(False)
        try:
            return linearise_coupled(self.coupling, state)
        finally:
            self.supports_active(True)

    def rigid_body_modes(self, system):
        """(n_free, 3) rigid-body motions of the whole aircraft in the free coordinates: forward
        translation (x_G), plunge (z_G) and pitch about y_G through the body node, at the
        current (trimmed, deformed) state; a full-span model (not symmetric_half) adds the
        lateral-directional ones (n_free, 6): side translation (y_G), roll about x_G and yaw
        about z_G through the body node."""
        model = self.model
        q = np.asarray(model.mbs.systemData.GetODE2Coordinates(exu.ConfigurationType.Initial))
        r_body = np.asarray(model.mbs.GetNodeOutput(model.body_node, OVT.Position, exu.ConfigurationType.Initial))
        return rigid_body_motions(model, q, r_body)[system.structure.free][:, list(self.rigid_motion_ids)]

    def rigid_position_columns(self, system):
        """(rows of system.A, k) system.A's position columns on rigid_body_modes, exact
        (CoupledLinearSystem.position_columns), or None for a system without them."""
        return system.position_columns(self.rigid_motion_ids)

    @property
    def rigid_motion_ids(self):
        """rigid_body_motions' column numbers of rigid_body_modes' columns: x, z translations and
        pitch; a full-span model also y translation, roll and yaw."""
        return (0, 2, 4) if self.symmetric else (0, 2, 4, 1, 3, 5)

    def _eigen(self, system, R):
        """system.eigen() in coordinates split into the exact rigid-body motions R and their
        mass-orthogonal elastic complement N (q = R a + N e), with the columns of the rigid
        translations exactly zero (uniform flow: no force depends on the position).

        The structural tangent of a stiff wing is large (1e13 N/m for the full-span Helios with
        the stiffness x 1e4) and its action on the rigid motions is a cancellation that its
        round-off (machine epsilon x the largest entry) leaves at about 1e-2 N/m: in the nodal
        coordinates the eigen-solver then moves the neutral translations to spurious slow modes
        of 1e-3 1/s and the flight modes by up to 1 % with the shift. In the split coordinates the
        translations are exact and the result does not depend on the shift, and the rigid-body
        columns are the system's exact ones (CoupledLinearSystem.rigid_position_columns: the
        structure's from exact rigid motions; see docs/full-span.md, rigid limit)."""
        import scipy.linalg as sl
        n = system.n_q
        na = system.A.shape[0] - 2 * n
        M = system.E[n:2 * n, n:2 * n]
        T = np.hstack([R, sl.null_space(R.T @ M)])
        W = sl.block_diag(T, T, np.eye(na))
        A, E = system.in_coordinates(T, self.rigid_motion_ids)
        A[:, [0, 1] if self.symmetric else [0, 1, 3]] = 0.0      # translations (order of rigid_body_modes)
        lam, Z = replace(system, A=A, E=E).eigen(refine=True)
        return lam, W @ Z

    def rigid_content(self, system, velocities):
        """(k, r) rigid-body content of velocity eigenvectors (n_q, k) of a linear system of this
        aircraft: their projections on the r rigid-body motions (rigid_body_modes) in the mass
        metric, as fractions of each vector's kinetic energy (a row of NaN for a vector without
        kinetic energy)."""
        n = system.n_q
        R = self.rigid_body_modes(system)
        M = system.E[n:2 * n, n:2 * n]
        MR = M @ R
        RMR = R.T @ MR
        V = np.asarray(velocities).reshape(n, -1)
        energy = np.real(np.einsum("ik,ik->k", np.conj(V), M @ V))
        c = np.linalg.solve(RMR, MR.T @ V)
        content = np.real(np.abs(c) ** 2 * np.diag(RMR)[:, None]).T
        return content / np.where(energy > 0, energy, np.nan)[:, None]

    def flight_modes(self, system, reference_length=1.0, max_frequency=None):
        """All eigenvalues (Im >= 0) with their rigid-body content, and the identified phugoid
        and short period (FlightMode or None).

        Content: the eigenvector's velocities projected on the rigid-body motions (forward,
        plunge, pitch x reference_length) in the mass metric, as fractions of its kinetic
        energy. Flight modes are those with content > 0.5; the phugoid is the slowest of them
        with forward-speed content, the short period the slowest remaining one dominated by
        plunge and pitch with a pitch content of at least SHORT_PERIOD_PITCH (a plunge-only
        mode is not a classical short period: then None). A candidate with less than
        CLASSICAL_RIGID_SHARE of rigid-body content is a coupled flexible mode: short period
        None, the candidate in self.short_period_coupled.

        A full-span model (not symmetric_half) adds side translation, roll and yaw to the
        content (6 shares); a mode with more lateral than longitudinal content is
        lateral-directional and left out of the phugoid / short-period search; its roll
        subsidence, spiral and Dutch roll are in self.lateral_modes (see _lateral_modes; empty
        for a half model)."""
        n = system.n_q
        R = self.rigid_body_modes(system)
        lam, Z = self._eigen(system, R)
        # eigenvalues that stay at a pole of the aerodynamic states alone (lag / wake modes barely
        # coupled to the structure) are not flight modes, whatever their projection
        poles = np.linalg.eigvals(system.A[2 * n:, 2 * n:]) if system.A.shape[0] > 2 * n else np.zeros(0)
        candidates = []
        for j in np.nonzero(lam.imag >= -1e-9)[0]:
            # |lambda| < 1e-3: the neutral translations (exactly zero analytically; finite-difference
            # aerodynamic Jacobians, e.g. of the rebuilt VLM lattice, leave them at ~1e-4)
            if abs(lam[j]) < 1e-3 or (max_frequency is not None and abs(lam[j]) > max_frequency):
                continue
            if poles.size and np.min(np.abs(poles - lam[j])) < 0.05 * abs(lam[j]):
                continue
            candidates.append(j)
        contents = self.rigid_content(system, Z[n:2 * n, candidates])
        modes = [(lam[j], c) for j, c in zip(candidates, contents) if not np.isnan(c[0])]
        rigid = [(l, c) for l, c in modes if c.sum() > 0.5]
        # a full-span model's modes are symmetric (longitudinal content) or antisymmetric (lateral)
        lateral = [(l, c) for l, c in rigid if c[3:].sum() > c[:3].sum()]
        rigid = [(l, c) for l, c in rigid if c[3:].sum() <= c[:3].sum()]
        self.lateral_modes = _lateral_modes(lateral) if not self.symmetric else {}
        phugoid = short = None
        osc = [m for m in rigid if m[0].imag > 1e-3 * abs(m[0])]
        cands = sorted([m for m in osc if m[1][0] >= PHUGOID_FORWARD], key=lambda m: abs(m[0]))
        if cands:
            phugoid = _mode("phugoid", *cands[0])
        rest = [m for m in rigid if phugoid is None or m[0] != phugoid.eigenvalue]
        cands = sorted([m for m in rest if m[1][1] + m[1][2] > m[1][0] and m[1][2] >= SHORT_PERIOD_PITCH
                        and m[0].imag > 1e-3 * abs(m[0])], key=lambda m: abs(m[0]))
        self.short_period_coupled = None
        if cands:
            if cands[0][1].sum() >= CLASSICAL_RIGID_SHARE:
                short = _mode("short_period", *cands[0])
            else:
                # pitch/plunge mode with much wing deformation: not a classical short period
                self.short_period_coupled = [float(cands[0][0].real), float(cands[0][0].imag)]
        self.short_period_real_pair = self.phugoid_real_pair = None
        if phugoid is None:
            # an overdamped phugoid: the two slowest real rigid modes dominated by forward speed
            real = sorted([m for m in rigid if abs(m[0].imag) <= 1e-3 * abs(m[0]) and m[1][0] > m[1][1] + m[1][2]],
                          key=lambda m: abs(m[0]))[:2]
            if len(real) == 2:
                self.phugoid_real_pair = [float(real[0][0].real), float(real[1][0].real)]
        if short is None and self.short_period_coupled is None:
            # an overdamped short period: the two slowest real rigid modes dominated by pitch/plunge
            real = sorted([m for m in rest if abs(m[0].imag) <= 1e-3 * abs(m[0]) and m[1][1] + m[1][2] > m[1][0]],
                          key=lambda m: abs(m[0]))[:2]
            if len(real) == 2:
                self.short_period_real_pair = [float(real[0][0].real), float(real[1][0].real)]
        for mode in (phugoid, short, *self.lateral_modes.values()):
            if mode is not None:
                mode.vector = Z[:, int(np.argmin(np.abs(lam - mode.eigenvalue)))]
        return modes, phugoid, short


def flight_mode_shape(model, member, system, mode):
    """Shape of an identified FlightMode of a free-flight CoupledLinearSystem, about the model's
    initial (trimmed) state: y_G, z_G (n,) of member's nodes (m), w (n,) complex vertical
    displacement of the nodes, body (3,) complex forward and vertical displacement and pitch
    angle of the body node, the eigenvalue and the member length (m)."""
    q = system.structure.expand(mode.vector[:system.n_q])
    h = model.members[member]
    r0 = model.node_positions(member, exu.ConfigurationType.Initial)
    w = np.array([q[model.node_coordinate_indices(n)[2]] for n in h.nodes])
    ib = model.node_coordinate_indices(model.body_node)
    return {"y_G": r0[:, 1], "z_G": r0[:, 2], "w": w, "body": np.array([q[ib[0]], q[ib[2]], q[ib[4]]]),
            "eigenvalue": complex(mode.eigenvalue), "length": float(h.axis.s[-1])}


def _lateral_modes(lateral):
    """name -> FlightMode (or None) of the lateral-directional rigid modes (content > 0.5, more
    lateral than longitudinal). Roll subsidence: the real mode whose largest lateral share is
    roll, with the largest roll share (a flexible wing's roll can couple with antisymmetric
    bending into an oscillation: without such a real mode, the slowest oscillatory roll-dominated
    one). Spiral: the slowest remaining real mode. Dutch roll: the slowest oscillatory mode
    dominated by yaw and sideslip (side translation), not roll."""
    def oscillatory(m):
        return m[0].imag > 1e-3 * abs(m[0])

    def roll_dominated(m):
        return m[1][4] >= max(m[1][3], m[1][5])

    real = sorted([m for m in lateral if not oscillatory(m)], key=lambda m: abs(m[0]))
    osc = sorted([m for m in lateral if oscillatory(m)], key=lambda m: abs(m[0]))
    rolls = [m for m in real if roll_dominated(m)]
    roll = max(rolls, key=lambda m: m[1][4]) if rolls else next((m for m in osc if roll_dominated(m)), None)
    spiral = next((m for m in real if m is not roll), None)
    dutch = next((m for m in osc if m is not roll and not roll_dominated(m)), None)
    return {"roll": None if roll is None else _mode("roll", *roll),
            "spiral": None if spiral is None else _mode("spiral", *spiral),
            "dutch_roll": None if dutch is None else _mode("dutch_roll", *dutch)}


def _mode(name, lam, content):
    w = abs(lam)
    return FlightMode(name, complex(lam), float(lam.imag), float(-lam.real / w) if w else 0.0, content)


def free_flight_response(ff, system, eigenvalue, state, amplitude=0.05, t_end=20.0, step_size=0.02, output=None,
                         newton_tolerance=1e-7, loads_jacobian=False):
    """Nonlinear free-flight simulation from trim (supports released) perturbed along the
    eigenvector of `system` (linearised about `state`, a SystemState) nearest to eigenvalue, scaled so that its largest velocity
    coordinate is amplitude (m/s or rad/s). Returns (TimeHistory, linear eigenvalue,
    DampedSinusoid fitted to output(model) (default: the body node's altitude z_G, m)).
    newton_tolerance: relative Newton tolerance per step (1e-6 left an error that accumulated
    over the steps of a small phugoid perturbation of the Helios case: 23 % in its decay rate;
    1e-7: 0.1 %; 1e-8 stagnates on round-off); loads_jacobian: Exudyn's loads Jacobian in Newton."""
    from .response import perturbed_state, fit_damped_sinusoid
    from .dynamic import simulate, DynamicSettings
    lam, Z = system.eigen()
    j = int(np.argmin(np.abs(lam - eigenvalue)))
    n = system.n_q
    phi = Z[:, j] / np.abs(Z[n:2 * n, j]).max() * amplitude
    z = np.concatenate([phi[:n].real, (lam[j] * phi[:n]).real, phi[2 * n:].real])
    ff.model.set_state(perturbed_state(state, system, z))
    body = ff.model.body_node
    output = output or (lambda model: float(model.mbs.GetNodeOutput(body, OVT.Displacement)[2]))
    ff.supports_active(False)
    try:
        history = simulate(ff.model, DynamicSettings(t_end=t_end, step_size=step_size, spectral_radius=1.0,
                                                     initial_accelerations=False, relative_tolerance=newton_tolerance,
                                                     absolute_tolerance=1e-8, compute_loads_jacobian=loads_jacobian),
                           outputs={"signal": output})
    finally:
        ff.supports_active(True)
    return history, complex(lam[j]), fit_damped_sinusoid(history.t, history.data["signal"])
