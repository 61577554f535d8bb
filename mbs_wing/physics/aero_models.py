"""Aerodynamic operators for a beam member, from the `aero` package: the member's nodes are the
span stations (its elements the strips), with the section frames of the model's initial state
(the static solution once solved, so operators built after it follow the deformed wing)."""
from dataclasses import asdict, dataclass, fields, replace

import numpy as np
import scipy.linalg as sl
import exudyn as exu

from aero.interface import SectionFrames, strip_operator, vlm_operator, WakeSettings

from ..errors import InputError
from .aero_geometry import GeometryRule, MemberGeometry, SurfacesGeometry, member_sections  # noqa: F401 (member_sections: its home)
from .aero_operator import GeometricOperator


@dataclass(frozen=True)
class StripSettings:
    """Strip-theory section data and unsteady model (the defaults of [aero.strip]).

    lift_slope (1/rad), alpha0 (rad), cm0 (-), ac_fraction (chord fraction aft of the leading
    edge), unsteady: 'fit' (lags fitted to Theodorsen's function), 'jones', 'peters' or
    'quasi_steady'; n_lags: lag states ('fit') or inflow states ('peters') per strip;
    added_mass; cd0 profile drag; flap_effectiveness, flap_cm (per rad of flap);
    compressibility: 'none' or 'prandtl_glauert' (free-flight conditions only)."""

    lift_slope: float = 2 * np.pi
    alpha0: float = 0.0
    cm0: float = 0.0
    ac_fraction: float = 0.25
    unsteady: str = "fit"
    n_lags: int = 6
    added_mass: bool = True
    cd0: float = 0.0
    flap_effectiveness: float = 0.0
    flap_cm: float = 0.0
    compressibility: str = "none"

    def operator_options(self):
        """Keyword section data of aero's strip operator (everything but compressibility)."""
        options = asdict(self)
        options.pop("compressibility")
        return options


@dataclass(frozen=True)
class VLMSettings:
    """Vortex-lattice settings (the defaults of [aero.vlm]): n_chordwise panels,
    spanwise_subdivisions per beam element, chord_spacing 'uniform' or 'cosine', tip_inset
    (fraction of the tip panel, aero.lattice.build_lattice_from_sections), wake_length_chords
    (chords), reduction_tolerance / reduction_method (balanced reduction of the wake
    states, aero.interface.vlm_operator; 0 keeps them all), induced_drag: 'trefftz' (the loads
    of the deformed lattice carry the Trefftz-plane induced drag along the free stream; in free
    flight it replaces the near-field streamwise force) or 'near_field'; geometry: 'deformed' (the lattice follows the deformed
    member, rebuilt when it moved by more than geometry_tolerance mean chords; in time runs by more
    than time_domain_tolerance) or 'reference' (aero_geometry.GeometryRule)."""

    n_chordwise: int = 4
    spanwise_subdivisions: int = 1
    chord_spacing: str = "uniform"
    tip_inset: float = 0.25
    wake_length_chords: float = 20.0
    reduction_tolerance: float = 1e-4
    reduction_method: str = "residualise"
    induced_drag: str = "trefftz"
    geometry: str = "deformed"
    geometry_tolerance: float = 0.01
    time_domain_tolerance: float = 0.02
    steady_wake: str = "long"

    def operator_options(self):
        """Keyword options of make_operator's 'vlm' kind."""
        options = asdict(self)
        options.pop("steady_wake")
        return options

    @property
    def steady_wake_length_chords(self):
        """Wake length of free flight's nonlinear steady lattice in its mean chords: None (the
        steady lattice's own, 1000 chords: to infinity) for steady_wake 'long', wake_length_chords
        for 'wake_length' (the unsteady lattice's wake, e.g. a peer's short one)."""
        return self.wake_length_chords if self.steady_wake == "wake_length" else None


def make_operator(model, member, kind, chord, ref_fraction, **options):
    """Provider flow -> StateSpace for AeroCoupling. member: a member name; for 'vlm' also a list of
    members (lifting surfaces of one lattice; chord and ref_fraction then one per member).
    kind: 'strip' (options: the fields of
    StripSettings but compressibility, defaults from it) or 'vlm' (options: n_chordwise,
    spanwise_subdivisions, chord_spacing, wake_length_chords, geometry, geometry_tolerance,
    induced_drag (defaults from VLMSettings), mirror_plane, wake_panels...). The VLM's is a GeometricOperator
    (built on the reference stations; under the 'deformed' rule it follows the deformed member)."""
    if kind == "strip":
        # strip theory's operator does not depend on the geometry: each strip's lift acts along
        # its deformed normal through the coupling's kinematics
        sections = member_sections(model, member, chord, ref_fraction)
        return strip_operator(sections, **{**StripSettings().operator_options(), **options})
    if kind == "vlm":
        options = {**VLMSettings().operator_options(), **options}
        rule = GeometryRule(options.pop("geometry"), options.pop("geometry_tolerance"),
                            options.pop("time_domain_tolerance"))
        induced_drag = options.pop("induced_drag")
        if induced_drag not in ("near_field", "trefftz"):
            raise InputError("aero.vlm.induced_drag", f"must be 'near_field' or 'trefftz', got {induced_drag!r}")
        wake_options = {k: options.pop(k) for k in list(options) if k.startswith("wake_")}
        wake = WakeSettings(**{k[len("wake_"):]: v for k, v in wake_options.items()}) if wake_options else None
        if isinstance(member, str):
            geometry = MemberGeometry(model, member, chord, ref_fraction)
        else:   # several surfaces in one lattice: member, chord, ref_fraction are per-member lists
            geometry = SurfacesGeometry(model, member, chord, ref_fraction)
        operator = GeometricOperator(geometry, lambda sections: vlm_operator(sections, wake=wake, **options), rule)
        # the coupling's loads of the deformed lattice add the Trefftz-plane induced drag ('trefftz')
        operator.induced_drag = induced_drag
        return operator
    raise InputError("aero.model", f"must be 'strip' or 'vlm', got {kind!r}")


def downwash_mixing(n_strips, main_widths, gradients):
    """(2N, 2N) input map u_eff = P u of surfaces side by side (n_strips[k] strips each, the first
    the main wing with strip widths main_widths): surface k's strips see the downwash angle
    gradients[k] times the main surface's angle of attack, its strips' width-weighted mean
    w_ref / V (quasi-steady, small angles: w_ref_k -= gradient_k mean(w_ref_main)); None when
    every gradient is zero."""
    if not np.any(gradients):
        return None
    N = int(sum(n_strips))
    P = np.eye(2 * N)
    weights = np.asarray(main_widths, dtype=float) / np.sum(main_widths)
    start = 0
    for n, gradient in zip(n_strips, gradients):
        if gradient:
            P[start:start + n, :n_strips[0]] -= gradient * weights[None, :]
        start += n
    return P


def stacked_operator(providers, n_strips, input_mixing=None):
    """Provider flow -> StateSpace of several lifting surfaces' strip operators side by side (each
    a provider of make_operator for its member's n_strips[k] strips, in the coupling's member
    order): block-diagonal, with the inputs u = [w_ref, w_slope] and outputs y = [F_n, M_p] of all
    strips ordered as one coupling's (all w_ref first). No surface induces a flow on another (strip
    theory's own assumption), unless input_mixing (2N, 2N) maps the coupling's inputs to the
    operators' (downwash_mixing)."""
    n_strips = [int(n) for n in n_strips]
    N = sum(n_strips)
    starts = np.cumsum([0] + n_strips[:-1])
    # position in the coupling's [w_ref, w_slope] of each surface's own [w_ref, w_slope]
    order = np.concatenate([np.concatenate([a + np.arange(n), N + a + np.arange(n)]) for a, n in zip(starts, n_strips)])

    def provider(flow):
        parts = [p(flow) for p in providers]
        A = sl.block_diag(*[ss.A for ss in parts])
        n_x = A.shape[0]
        B, C = np.zeros((n_x, 2 * N)), np.zeros((2 * N, n_x))
        D, E = np.zeros((2 * N, 2 * N)), np.zeros((2 * N, 2 * N))
        B[:, order] = sl.block_diag(*[ss.B for ss in parts]).reshape(n_x, 2 * N)
        C[order, :] = sl.block_diag(*[ss.C for ss in parts]).reshape(2 * N, n_x)
        D[np.ix_(order, order)] = sl.block_diag(*[ss.D for ss in parts])
        E[np.ix_(order, order)] = sl.block_diag(*[ss.E for ss in parts])
        if input_mixing is not None:
            B, D, E = B @ input_mixing, D @ input_mixing, E @ input_mixing
        return replace(parts[0], A=A, B=B, C=C, D=D, E=E)

    return provider


#: StripTheory's per-strip section data (aero.strip.StripTheory)
STRIP_SECTION_DATA = ("lift_slope", "alpha0", "cm0", "ac_fraction", "flap_effectiveness", "flap_cm", "cd0")


class JoinedStrips:
    """The strip-theory providers of several lifting surfaces joined for their nonlinear steady
    loads: `.model` one StripTheory over all their strips in the coupling's order (each strip
    keeps its own surface's section data), as a single surface's provider has (the linear state
    space stays stacked_operator's). The surfaces' added_mass must agree."""

    def __init__(self, providers, where="aero.surfaces"):
        from aero.strip import StripGeometry, StripTheory
        theories = [p.model for p in providers]
        if len({t.added_mass for t in theories}) > 1:
            raise InputError(f"{where}.strip.added_mass", "must be the same on every lifting surface (the steady "
                             "pitch damping of the free-flight loads)")
        geo = StripGeometry(*[np.concatenate([getattr(t.geo, f.name) for t in theories])
                              for f in fields(StripGeometry)])
        data = {k: np.concatenate([getattr(t, k) for t in theories]) for k in STRIP_SECTION_DATA}
        self.model = StripTheory(geometry=geo, unsteady="quasi_steady", added_mass=theories[0].added_mass, **data)


def downwash_model(n_strips, main_widths, gradients):
    """(n_main, weights (n_main,), gradient (N,)) of nonlinear_strip_model's quasi-steady downwash
    of surfaces side by side (downwash_mixing's, for the nonlinear steady loads); None when every
    gradient is zero."""
    if not np.any(gradients):
        return None
    weights = np.asarray(main_widths, dtype=float) / np.sum(main_widths)
    return int(n_strips[0]), weights, np.repeat(np.asarray(gradients, float), n_strips)


def nonlinear_strip_model(provider, compressible_at=None, downwash=None):
    """Nonlinear steady strip loads for AeroCoupling(steady_model=...) from a strip provider of
    make_operator (same strips and section data): the aero package's StripTheory evaluated on
    the deformed strip frames with the local relative flow and the flap deflection of the
    evaluation (AeroCoupling.flap_deflection_at; default the coupling's present flap_deflection).

    compressible_at: optional (mach, speed_of_sound (m/s)) of the provider's section data when
    they carry the Prandtl-Glauert factor of that Mach number: each strip's lift slope, cm0 and
    flap cm then follow the Mach number |v_rel| / a of its relative air speed, 1/sqrt(1 - M^2) relative to the
    reference one, so that speed perturbations (the phugoid) see the Mach dependence of lift.

    downwash: optional (n_main, weights (n_main,), gradient (N,)) of downwash_model: every strip's
    relative air velocity loses gradient x the main surface's width-weighted mean normalwash along
    its normal (the first n_main strips are the main surface; downwash_mixing's linear model)."""
    theory = getattr(provider, "model", None)
    if theory is None:
        raise InputError("aero.model", "the nonlinear steady model needs a strip-theory operator")
    if compressible_at is not None:
        mach_ref, sound = float(compressible_at[0]), float(compressible_at[1])
        if not (0.0 <= mach_ref < 1.0 and sound > 0):
            raise InputError("flight.conditions.mach", f"Prandtl-Glauert needs 0 <= M < 1, got {mach_ref!r}")
        factor_ref = 1.0 / np.sqrt(1.0 - mach_ref ** 2)
        base = {k: np.array(getattr(theory, k), dtype=float) for k in ("lift_slope", "cm0", "flap_cm")}

    def steady(coupling, frames, V_rel, w_slope, flap_deflection=None):
        if flap_deflection is None:
            flap_deflection = coupling.flap_deflection
        strips = theory.at_geometry(frames.r_G, frames.chord_G, frames.normal_G)
        if downwash is not None:
            n_main, weights, gradient = downwash
            w_main = weights @ np.einsum("ij,ij->i", V_rel[:n_main], frames.normal_G[:n_main])
            V_rel = V_rel - (gradient * w_main)[:, None] * frames.normal_G
        if compressible_at is not None:
            # the Mach number of the local relative air speed (the condition's Mach at rest in
            # the steady flight, so trim keeps the condition's factor)
            mach = np.minimum(np.linalg.norm(V_rel, axis=1) / sound, 0.99)
            ratio = 1.0 / np.sqrt(1.0 - mach ** 2) / factor_ref
            for k, value in base.items():
                setattr(strips, k, value * ratio)
        loads = strips.strip_loads(V_rel, coupling.flow.density, w_slope, flap_deflection)
        return loads.force_G, loads.moment_G

    return steady


def nonlinear_vlm_model(model, member, chord, ref_fraction, n_chordwise=VLMSettings.n_chordwise, mirror_plane=None,
                        cd0=0.0, controls=(), chord_spacing=VLMSettings.chord_spacing,
                        airfoil=None, induced_drag=VLMSettings.induced_drag, tip_inset=VLMSettings.tip_inset,
                        spanwise_subdivisions=VLMSettings.spanwise_subdivisions, wake_length_chords=None):
    """Nonlinear steady VLM loads for AeroCoupling(steady_model=...): the lattice is rebuilt on
    the deformed member at every evaluation (node positions and section frames), the onset
    velocity at each collocation point is its strip's relative air velocity V_rel (a gust's at the
    strip point included) minus the rotation of the strip about its point (omega x r), controls:
    (hinge chord fraction, gain (N,)) pairs of the control surfaces (physics.controls), each run
    of strips with one gain a lattice control surface deflected by the evaluation's flap
    deflection of its strips, and a profile drag cd0 (a number or one per
    strip) acts along the in-plane flow of each strip. Loads are returned about the element midpoints.
    member: a member name, or several (lifting surfaces of one lattice: chord and ref_fraction
    then one per member, the strips and the controls' gains over all of them in that order).
    airfoil: optional strip-theory provider of make_operator (the [aero.strip] section data):
    its camber moment cm0 and its table flap derivatives are added per strip
    (StripTheory.airfoil_increments) and the lattice then has no control surface.
    induced_drag: 'near_field' (the Kutta-Joukowski forces as they are) or 'trefftz' (the force
    component of each strip along the free stream replaced by its Trefftz-plane induced drag:
    near-field drag of a coarse, kinked lattice can even be a thrust).
    spanwise_subdivisions: panels per beam element (the lattice of the linear operator of the same
    [aero.vlm] table). wake_length_chords: the straight wake's length in the lattice's mean chords
    (None: aero.vlm_steady's default, 1000 chords)."""
    if induced_drag not in ("near_field", "trefftz"):
        raise InputError("aero.vlm.induced_drag", f"must be 'near_field' or 'trefftz', got {induced_drag!r}")
    from aero.lattice import ControlSurface, build_lattice_from_sections
    from aero.vlm_steady import solve_steady
    from aero.errors import AeroInputError
    single = isinstance(member, str)
    members = [member] if single else list(member)
    chords = [chord] if single else list(chord)
    refs = [ref_fraction] if single else list(ref_fraction)
    n_nodes = [len(model.members[m].nodes) for m in members]
    chords = [np.broadcast_to(np.asarray(c, dtype=float), (n,)).copy() for c, n in zip(chords, n_nodes)]
    refs = [np.broadcast_to(np.asarray(r, dtype=float), (n,)).copy() for r, n in zip(refs, n_nodes)]
    offsets = np.cumsum([0] + [n - 1 for n in n_nodes])
    from .controls import strip_runs
    theory = None if airfoil is None else getattr(airfoil, "model", None)
    if airfoil is not None and theory is None:
        raise InputError("aero.strip", "VLM airfoil corrections need a strip-theory operator")
    # a lattice control surface per run of strips with one gain, in its surface's own strips
    runs = [(float(hinge), k, run) for hinge, gain in controls for k in range(len(members))
            for run in strip_runs(np.asarray(gain)[offsets[k]:offsets[k + 1]])] if theory is None else []
    surfaces = tuple(ControlSurface(f"control_{i}", hinge, run, surface=k) for i, (hinge, k, run) in enumerate(runs))
    first_strip = {c.name: int(offsets[c.surface] + c.strips[0]) for c in surfaces}
    chord_strip = np.concatenate([0.5 * (c[:-1] + c[1:]) for c in chords])

    last = {}

    def stations():
        """Lattice arguments (positions, chord and normal directions, chords, reference fractions)
        of the deformed members: arrays of one surface, per-surface lists of several."""
        parts = []
        for m, c, r in zip(members, chords, refs):
            C = model.node_rotations(m)
            parts.append((model.node_positions(m), -C[:, :, 1], C[:, :, 2], c, r))
        return parts[0] if single else tuple(list(x) for x in zip(*parts))

    def steady(coupling, frames, V_rel, w_slope, flap_deflection=None):
        if flap_deflection is None:
            flap_deflection = coupling.flap_deflection
        try:
            lat = build_lattice_from_sections(*stations(), n_chordwise, chord_spacing=chord_spacing,
                                              spanwise_subdivisions=spanwise_subdivisions,
                                              mirror_plane=mirror_plane, control_surfaces=surfaces,
                                              tip_inset=tip_inset)
            last["lattice"] = lat
        except AeroInputError:
            # a Newton iterate may fold the wing transiently: keep the last valid lattice for it
            if "lattice" not in last:
                raise
            lat = last["lattice"]
        j = lat.panel_strip
        # the strip's relative air velocity (air velocity, a gust's at the strip point included, less
        # the strip's motion) less the rotation's velocity about the strip point
        onset = V_rel[j] - np.cross(frames.omega_G[j], lat.colloc_G - frames.r_G[j])
        deflections = {c.name: float(flap_deflection[first_strip[c.name]]) for c in surfaces} or None
        # the wake trails along the mean relative wind (solve_steady's default: the mean onset at
        # the collocation points), the air velocity of a wing at rest: a yawed or pitched aircraft
        # flying on in its new direction sees the same flow and wake (a neutral heading)
        wake_length = None if wake_length_chords is None else wake_length_chords * lat.mean_chord
        res = solve_steady(lat, onset, coupling.flow.density, wake_length=wake_length, deflections=deflections)
        loads = res.strip_loads()
        # every load of a strip acts on the lattice's strip (its reference point lat.strip_ref_G)
        # and is returned about the element's chord midpoint, where Exudyn applies it: the
        # generalised forces of a load on a beam element's marker at its middle are those of the
        # straight chord midpoint, while frames.r_G (the SE(3)-interpolated middle) lies off it
        # where the element's end frames differ (a kink: 2.7 cm for 10 deg and 2.4 m elements)
        chord_midpoints = np.vstack([0.5 * (p[:-1] + p[1:]) for p in (model.node_positions(m) for m in members)])
        offset = lat.strip_ref_G - chord_midpoints
        V_strip = V_rel - np.cross(frames.omega_G, lat.strip_ref_G - frames.r_G)
        F = loads.force_G.copy()
        if induced_drag == "trefftz":
            # along the mean relative wind (the Trefftz plane of the solution), not the air
            # velocity: the lift tilts with the relative wind when the aircraft moves
            e_V = res.v_ref_G / np.linalg.norm(res.v_ref_G)
            F += (res.induced_drag_trefftz_strips - F @ e_V)[:, None] * e_V
        M = loads.moment_G
        if np.any(cd0):
            n, c = frames.normal_G, frames.chord_G
            v_in = np.einsum("ij,ij->i", V_strip, c)[:, None] * c + np.einsum("ij,ij->i", V_strip, n)[:, None] * n
            speed = np.linalg.norm(v_in, axis=1)
            F += (0.5 * coupling.flow.density * speed * chord_strip * np.asarray(cd0) * lat.strip_width)[:, None] * v_in
        if theory is not None:
            extra = theory.at_geometry(lat.strip_ref_G, frames.chord_G, frames.normal_G).airfoil_increments(
                V_strip, coupling.flow.density, flap_deflection)
            F += extra.force_G
            M = M + extra.moment_G
        M = M + np.cross(offset, F)
        return F, M

    return steady
