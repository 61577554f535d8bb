"""[controls.<name>]: control surfaces as a list (elevator, ailerons, rudder, flaps, elevons).

The sign convention is written once in docs/conventions.md (trailing edge toward -z_S positive;
an antisymmetric control positive with the right surface trailing edge down)."""
import numpy as np

from ..physics.controls import CONTROL_KINDS
from ..errors import InputError
from .fields import Field, Table, REQUIRED


def _nonzero(value, where):
    if not (np.isfinite(value) and value != 0):
        raise InputError(where, f"must be a finite non-zero number, got {value!r}")

CONTROL = Table("A trailing-edge control surface on a lifting member. Its deflection (the trim variable or "
                "response input of its name) times `gearing` is the surface deflection of the strips whose centres "
                "lie in `s_range`, trailing edge toward -z_S (down on a wing) positive. `antisymmetric`: the "
                "mirror-image strips across the symmetry plane (y_G of the [root] point) deflect opposite, a "
                "positive deflection being the right (+y_G) surface trailing edge down and the left one up (a "
                "rolling moment to the left); it needs a full-span member and model.", (
    Field("member", "string", REQUIRED, description="lifting member carrying it (the [aero] member or an "
          "[aero.surfaces.<name>] member)"),
    Field("s_range", "vector2", REQUIRED, "m", "[s_start, s_end] arc-length range: the strips whose centres lie in "
          "it (antisymmetric: on one side; the mirror image is added)", ge=0, increasing=True),
    Field("kind", "string", "flap", description="what it is (a label: the physics is the same)", choices=CONTROL_KINDS),
    Field("hinge_chord", "number", 0.75, "-", "hinge, chord fraction aft of the leading edge (VLM)", gt=0, lt=1),
    Field("gearing", "number", 1.0, "-", "surface deflection per unit control deflection",
          check=_nonzero),
    Field("antisymmetric", "bool", False, description="the mirror-image strips deflect opposite (ailerons)"),
    Field("mirrored", "bool", False, description="the mirror-image strips deflect alike (a symmetric pair of "
          "flaps or elevators on a full-span member given by the right-hand range)"),
    Field("effectiveness", "number", None, "-", "strip theory: lift per rad of deflection / lift per rad of "
          "incidence (default: [aero.strip] flap_effectiveness)", ge=0),
    Field("cm_per_rad", "number", None, "1/rad", "strip theory: pitching-moment coefficient per rad of deflection "
          "(default: [aero.strip] flap_cm)"),
    Field("follows", "string", None, description="another control whose deflection this one takes (times its "
          "`gearing`): one control over several members, e.g. the left half of an elevator, whose sections' z_S "
          "points the other way (gearing -1); not a trim variable or input of its own, its hinge the leader's"),
    Field("deflection_deg", "number", 0.0, "deg", "initial (or, when it is not a trim variable, fixed) deflection"),
    Field("bounds_deg", "vector2", [float(np.degrees(-0.5)), float(np.degrees(0.5))], "deg", "[low, high] of the "
          "trim (default: +-0.5 rad)", increasing=True),
))
