"""[flight]: free flight (conditions, propulsors, drag points, flap, trim).

Angles are in degrees here (the physics takes radians: the build layer converts). Trim defaults
agree with `mbs_wing.physics.flight.TrimSettings` (checked by a test)."""
import numpy as np

from .fields import Field, Table, REQUIRED, renamed

_DEG = "now in degrees, was radians"

PROPULSOR = Table("Propulsor: thrust (a trim variable, equal for all) following the structure.", (
    Field("member", "string", REQUIRED, description="member carrying it"),
    Field("s", "number", REQUIRED, "m", "arc length", ge=0),
    Field("direction_S", "vector3", [0.0, 1.0, 0.0], "-", "thrust direction (+y_S: forward)", nonzero=True,
          frame="S"),
    Field("offset_S", "vector3", [0.0, 0.0, 0.0], "m", "application point from the reference axis", frame="S"),
    Field("share", "number", 1.0, "-", "fraction of the trim thrust it carries (0.5 on the symmetry plane of a "
          "half model)", gt=0),
), renamed={"direction": renamed("direction_S", "section frame"), "offset": renamed("offset_S", "section frame")})

DRAG_POINT = Table("Parasite drag of a body outside the aerodynamic strips (pod, fuselage): 1/2 rho |v|^2 "
                   "area cd along the local relative air velocity.", (
    Field("member", "string", REQUIRED, description="lifting member carrying it (the [aero] member or an "
          "[aero.surfaces] member)"),
    Field("s", "number", REQUIRED, "m", "arc length of the node carrying it", ge=0),
    Field("offset_S", "vector3", [0.0, 0.0, 0.0], "m", "position from the reference axis", frame="S"),
    Field("area", "number", REQUIRED, "m^2", "reference area of cd", ge=0),
    Field("cd", "number", REQUIRED, "-", "drag coefficient", ge=0),
    Field("share", "number", 1.0, "-", "fraction carried by this model (0.5 on the symmetry plane of a half model)", gt=0),
), renamed={"offset": renamed("offset_S", "section frame")})

CONDITION = Table("One flight condition.", (
    Field("name", "string", REQUIRED, description="label (results are listed in the given order)"),
    Field("speed", "number", REQUIRED, "m/s", "airspeed (`speed_kind` of [flight])", gt=0),
    Field("altitude", "number", 0.0, "m", "ISA altitude (density and, for EAS, the TAS)", ge=0, le=47000),
    Field("density", "number", None, "kg/m^3", "air density (overrides the ISA value)", gt=0),
    Field("point_masses", "number_map", None, "kg", "point-mass name = mass for this condition (payload)", gt=0),
    Field("flight_path_deg", "number", 0.0, "deg", "flight-path angle"),
    Field("mach", "number", None, "-", "Mach number for [aero.strip] compressibility (default: TAS / ISA speed "
          "of sound at `altitude`)", ge=0, lt=1),
))

TRIM = Table("Trim settings.", (
    Field("variables", "strings", ["alpha", "thrust", "flap"], description="trim unknowns: 'alpha', 'thrust' and "
          "control names ([controls.<name>]; without [controls], 'flap' is the flap of `flap_range`)"),
    Field("alpha_deg", "number", float(np.degrees(0.05)), "deg", "initial (or fixed) angle of attack (default: 0.05 rad)"),
    Field("thrust", "number", 0.0, "N", "initial (or fixed) thrust per propulsor"),
    Field("flap_deg", "number", 0.0, "deg", "initial (or fixed) flap deflection, trailing edge down positive "
          "(the flap of `flap_range`; with [controls]: `deflection_deg` of the control)"),
    Field("alpha_bounds_deg", "vector2", [float(np.degrees(-0.3)), float(np.degrees(0.3))], "deg", "[low, high] "
          "(default: +-0.3 rad)", increasing=True),
    Field("thrust_bounds", "vector2", [-1.0e5, 1.0e5], "N", "[low, high]", increasing=True),
    Field("flap_bounds_deg", "vector2", [float(np.degrees(-0.5)), float(np.degrees(0.5))], "deg", "[low, high] "
          "(default: +-0.5 rad)", increasing=True),
    Field("tolerance", "number", 1e-6, "-", "force residual relative to the weight", gt=0),
    Field("static_steps", "integer", 2, description="load steps of each static solve", ge=1),
), renamed={"alpha": renamed("alpha_deg", _DEG), "flap": renamed("flap_deg", _DEG),
            "alpha_bounds": renamed("alpha_bounds_deg", _DEG), "flap_bounds": renamed("flap_bounds_deg", _DEG)})

#: [flight.trim] field of the initial value and of the bounds of each trim variable
TRIM_FIELDS = {"alpha": ("alpha_deg", "alpha_bounds_deg"), "thrust": ("thrust", "thrust_bounds"),
               "flap": ("flap_deg", "flap_bounds_deg")}

FLIGHT = Table("Free flight: gravity, conditions, propulsors, flap, trim.", (
    Field("gravity", "number", 9.81, "m/s^2", "gravitational acceleration (its direction follows the attitude)", gt=0),
    Field("speed_kind", "string", "tas", description="'tas' or 'eas'", choices=("tas", "eas")),
    Field("flap_range", "vector2", None, "m", "[s_start, s_end] arc-length range of the strips with the flap "
          "(default: the whole member): a case without [controls] has this one control, named 'flap'; with "
          "[controls] give it there", ge=0, increasing=True),
    Field("flap_hinge_chord", "number", 0.75, "-", "flap hinge, chord fraction aft of the leading edge (VLM)", gt=0, lt=1),
    Field("vlm_airfoil_corrections", "bool", False, description="VLM free flight: add the [aero.strip] camber "
          "moment cm0 and the table flap derivatives (flap_effectiveness, flap_cm) as section loads, the flap "
          "then is not a lattice control surface (like with like against strip references)"),
    Field("conditions", "array", REQUIRED, description="[[flight.conditions]]", table=CONDITION),
    Field("propulsors", "array", [], description="[[flight.propulsors]]", table=PROPULSOR),
    Field("drag_points", "array", [], description="[[flight.drag_points]]", table=DRAG_POINT),
    Field("trim", "table", {}, description="[flight.trim]", table=TRIM),
))
