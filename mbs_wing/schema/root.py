"""[root]: root condition of the structure."""
from .fields import Field, Table, REQUIRED, renamed

ROOT = Table("Root condition of the structure (`type` = 'clamped' or 'free_body').", (
    Field("type", "string", REQUIRED, description="'clamped' or 'free_body'", choices=("clamped", "free_body")),
    Field("member", "string", REQUIRED, description="member the root is on"),
    Field("s", "number", 0.0, "m", "arc length of the root node along the member", ge=0),
), discriminator="type", variants={
    "clamped": Table("Node fixed to ground.", ()),
    "free_body": Table("Free-floating rigid body (fuselage + tail) sharing the root node.", (
        Field("mass", "number", REQUIRED, "kg", "body mass", gt=0),
        Field("cg_G", "vector3", REQUIRED, "m", "body centre of mass", frame="G"),
        Field("inertia_G", "matrix3", REQUIRED, "kg m^2", "inertia about the centre of mass", frame="G"),
        Field("symmetric_half", "bool", False, description="half model: no lateral translation, roll, yaw"),
        Field("full_span", "bool", False, description="build the full-span aircraft from this half model "
              "(symmetric_half, [aero] mirror_plane 'xz', body at s = 0): each member mirrored about the xz plane of G "
              "into a member of its own (name + '~left', from its tip inward, joined by its end where the original's "
              "start is: the [root] member's image at the body node, so a kink at the centre stays sharp), sections "
              "mirrored (the bend-twist and other couplings of the left half change sign), masses, loads, propulsors, "
              "drag points, lifting surfaces and controls copied onto the images (a control's image follows it; an "
              "antisymmetric one's deflects opposite), items on the symmetry plane at their full value (twice the "
              "half model's: masses, thrust share, drag share), one lattice without a mirror plane, the body free in "
              "all six directions (lateral-directional modes); straight segments only"),
    ), renamed={"cg": renamed("cg_G", "global frame"), "inertia": renamed("inertia_G", "global axes")}),
})
