"""[aero]: aerodynamics of the lifting member and further surfaces ([aero], [aero.strip], [aero.vlm],
[aero.section_polar], [aero.surfaces.<name>]).

Defaults agree with the physics settings (`mbs_wing.physics.aero_models.StripSettings`,
`VLMSettings`; tests/test_case_file.py checks them field by field)."""
import numpy as np

from .fields import Field, Table, REQUIRED, renamed

#: most lag / inflow states per strip (beyond it a fit or finite-state inflow gains nothing and the
#: state space of a wing exhausts memory)
MAX_LAGS = 50

STRIP = Table("Strip-theory section data (thin airfoil, per strip).", (
    Field("lift_slope", "number", 2 * np.pi, "1/rad", "2D lift-curve slope", gt=0),
    Field("alpha0_deg", "number", 0.0, "deg", "zero-lift angle of attack"),
    Field("cm0", "number", 0.0, "-", "pitching-moment coefficient about the aerodynamic centre"),
    Field("ac_fraction", "number", 0.25, "-", "aerodynamic centre, chord fraction aft of the leading edge", ge=0, le=1),
    Field("unsteady", "string", "fit", description="'fit' (lags fitted to Theodorsen's function), 'jones' "
          "(R.T. Jones two-lag Wagner approximation), 'peters' (Peters' finite-state inflow) or 'quasi_steady'",
          choices=("fit", "jones", "peters", "quasi_steady")),
    Field("n_lags", "integer", 6, description="lag states per strip for 'fit', inflow states for 'peters'",
          ge=1, le=MAX_LAGS),
    Field("added_mass", "bool", True, description="non-circulatory (added-mass) terms"),
    Field("cd0", "number", 0.0, "-", "profile drag coefficient (nonlinear steady loads of free flight)", ge=0),
    Field("flap_effectiveness", "number", 0.0, "-", "lift per rad of flap / lift per rad of incidence", ge=0),
    Field("flap_cm", "number", 0.0, "1/rad", "pitching-moment coefficient per rad of flap"),
    Field("compressibility", "string", "none", description="'prandtl_glauert': lift slope, cm0 and flap cm of "
          "each free-flight condition times 1/sqrt(1 - M^2) (M of the condition); 'none': incompressible",
          choices=("none", "prandtl_glauert")),
), renamed={"alpha0": renamed("alpha0_deg", "now in degrees, was radians")})

VLM = Table("Vortex-lattice settings (continuous-time state space with wake states).", (
    Field("n_chordwise", "integer", 4, description="chordwise panels", ge=1),
    Field("spanwise_subdivisions", "integer", 1, description="spanwise panels per beam element", ge=1),
    Field("chord_spacing", "string", "uniform", choices=("uniform", "cosine")),
    Field("tip_inset", "number", 0.25, "-", "free-tip vortex legs moved inboard by this fraction of the tip "
          "panel's width, collocation at mid-span of the narrowed rings (0.25: Hough's quarter-panel inset, "
          "lift converges at about second order in the spanwise panels; 0: the classical lattice, first order)",
          ge=0, lt=0.5),
    Field("wake_length_chords", "number", 20.0, "chords", "wake length", gt=0),
    Field("reduction_tolerance", "number", 1e-4, "-", "balanced reduction of the wake states "
          "(aero.model_reduction): keep the fewest states whose error bound 2 sum(discarded Hankel singular "
          "values) is at most this fraction of the largest; 0 keeps every wake state", ge=0, lt=1),
    Field("reduction_method", "string", "residualise", description="'residualise' (singular-perturbation "
          "approximation: the steady gain stays exact) or 'truncate'", choices=("residualise", "truncate")),
    Field("induced_drag", "string", "trefftz", description="the VLM loads' force along the free stream: "
          "'trefftz' (each strip's Trefftz-plane induced drag: added to the linear lattice's Kutta-Joukowski "
          "force of the strip's relative velocity, which has none, under the 'deformed' geometry rule; in place "
          "of the near-field streamwise force of free flight's nonlinear VLM) or 'near_field' (the "
          "Kutta-Joukowski forces as they are)", choices=("trefftz", "near_field")),
    Field("geometry", "string", "deformed", description="'deformed': the lattice (bound panels and wake) "
          "follows the deformed wing: static solutions and trims iterate to a lattice on their own shape, "
          "linearisations use the operator of the state they linearise about (with the steady circulation's "
          "perturbation); 'reference': the undeformed lattice throughout", choices=("deformed", "reference")),
    Field("geometry_tolerance", "number", 0.01, "chords", "the lattice is rebuilt when a panel corner moved "
          "by more than this (mean chords) from the shape it was built on", gt=0),
    Field("time_domain_tolerance", "number", 0.02, "chords", "the same during time runs, checked after each step "
          "(less the lattice's common translation; the wake states carry across a rebuild)", gt=0),
    Field("steady_wake", "string", "long", description="the straight wake of free flight's nonlinear steady "
          "lattice (trim, the steady loads of flight modes and responses): 'long' (1000 mean chords, a wake to "
          "infinity) or 'wake_length' (wake_length_chords, the unsteady lattice's: a peer's short wake)",
          choices=("long", "wake_length")),
))

SECTION_POLAR = Table("Viscous section lift (a 2-D polar) for the aerodynamic models 'strip_polar' and "
                      "'vlm_polar' of static analyses: each strip's inviscid lift coefficient cl_inv gives "
                      "alpha_eff = alpha_0(Re) + cl_inv / inviscid_lift_slope, and its loads are scaled by "
                      "cl(alpha_eff, Re) / cl_inv (SHARPy's PolarCorrection; linear interpolation in alpha and Re, "
                      "held at the table's edges).", (
    Field("alpha_deg", "numbers", REQUIRED, "deg", "angles of attack of the table columns, strictly increasing"),
    Field("reynolds", "numbers", REQUIRED, "-", "Reynolds numbers (|V| c / nu) of the table rows, strictly "
          "increasing", gt=0),
    Field("cl", "free", REQUIRED, "-", "lift coefficients: one row per Reynolds number, one value per angle"),
    Field("inviscid_lift_slope", "number", 2 * np.pi, "1/rad", "section lift slope the lifting model assumes "
          "(2 pi: thin airfoil, the VLM and the strip default)", gt=0),
    Field("kinematic_viscosity", "number", 1.4607e-5, "m^2/s", "of the air (default ISA sea level)", gt=0),
    Field("source", "string", REQUIRED, description="where the table comes from (a computation or a measurement)"),
))

SURFACE = Table("A further lifting surface (a tail plane, a fin, a canard) on a member of its own, beside the "
                "[aero] member: its strips are that member's beam elements, in the same coupling. Strip theory: no "
                "surface induces a flow on another unless `downwash_gradient` is given; VLM: all surfaces in one "
                "lattice ([aero.vlm] settings).", (
    Field("member", "string", REQUIRED, description="lifting member of this surface (not the [aero] member nor "
          "another surface's)"),
    Field("chord", "number", REQUIRED, "m", "chord (or its root value with `chord_table`)", gt=0),
    Field("reference_axis_chord", "number", REQUIRED, "-", "beam reference axis, chord fraction aft of the leading "
          "edge", ge=0, le=1),
    Field("chord_table", "free", None, "m", "[[s, chord], ...] piecewise linear along the member's arc length "
          "(overrides `chord`)"),
    Field("reference_axis_table", "free", None, "-", "[[s, fraction], ...] piecewise linear (overrides "
          "`reference_axis_chord`)"),
    Field("strip", "table", None, description="this surface's own strip-theory section data (default: [aero.strip])",
          table=STRIP),
    Field("downwash_gradient", "number", 0.0, "-", "d(epsilon)/d(alpha): the downwash angle at this surface per "
          "unit angle of attack of the [aero] member (its strips' span-weighted mean w_ref / V), quasi-steady; "
          "strip theory only (the VLM computes the downwash)", ge=0,
          lt=1),
))

AERO = Table("Aerodynamics of the lifting member (strips = its beam elements) and of further surfaces ([aero.surfaces.<name>]).", (
    Field("member", "string", REQUIRED, description="lifting member"),
    Field("chord", "number", REQUIRED, "m", "chord (or its root value with `chord_table`)", gt=0),
    Field("reference_axis_chord", "number", REQUIRED, "-", "beam reference axis, chord fraction aft of the leading edge",
          ge=0, le=1),
    Field("chord_table", "free", None, "m", "[[s, chord], ...] piecewise linear along the member's arc length "
          "(overrides `chord`)"),
    Field("reference_axis_table", "free", None, "-", "[[s, fraction], ...] piecewise linear (overrides "
          "`reference_axis_chord`)"),
    Field("density", "number", REQUIRED, "kg/m^3", "air density", gt=0),
    Field("flow_direction_G", "vector3", [1.0, 0.0, 0.0], "-", "direction of the air velocity relative to the model",
          nonzero=True, frame="G"),
    Field("mirror_plane", "string", "none", description="'xz': the root lies on a symmetry plane (VLM image "
          "of the other half wing)", choices=("none", "xz")),
    Field("strip", "table", {}, description="strip-theory settings", table=STRIP),
    Field("vlm", "table", {}, description="VLM settings", table=VLM),
    Field("section_polar", "table", None, description="viscous section lift ([aero.section_polar]) for the "
          "models 'strip_polar' / 'vlm_polar'", table=SECTION_POLAR),
    Field("surfaces", "tables", {}, description="[aero.surfaces.<name>] further lifting surfaces",
          table=SURFACE),
    Field("references_note", "string", "", description="what the references assumed"),
), renamed={"flow_direction": renamed("flow_direction_G", "global frame")})
