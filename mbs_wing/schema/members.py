"""[members.<name>]: beam members and their reference-axis segments."""
from .fields import Field, Table, REQUIRED, renamed

SEGMENT = Table("Piece of a member's reference axis (`type` = 'straight' or 'arc').", (
    Field("type", "string", REQUIRED, description="'straight' or 'arc'", choices=("straight", "arc")),
    Field("elements", "integer", REQUIRED, description="number of beam elements", ge=1),
    Field("section", "string", REQUIRED, description="name of a table in [sections]"),
    Field("twist_deg", "vector2", [0.0, 0.0], "deg", "section twist (nose up about the axis) at start and end"),
), discriminator="type", variants={
    "straight": Table("Straight segment.", (
        Field("length", "number", REQUIRED, "m", "segment length", gt=0),
        Field("direction_G", "vector3", REQUIRED, "-", "axis direction", nonzero=True, frame="G"),
    ), renamed={"direction": renamed("direction_G", "global frame")}),
    "arc": Table("Circular arc, tangent to the preceding segment.", (
        Field("radius", "number", REQUIRED, "m", "arc radius", gt=0),
        Field("angle_deg", "number", REQUIRED, "deg", "swept angle", gt=0, le=360),
        Field("center_direction_G", "vector3", REQUIRED, "-", "direction from the arc start toward its centre",
              nonzero=True, frame="G"),
        Field("start_tangent_G", "vector3", None, "-", "start tangent; needed when the arc starts the member",
              nonzero=True, frame="G"),
    ), renamed={"center_direction": renamed("center_direction_G", "global frame"),
                "start_tangent": renamed("start_tangent_G", "global frame")}),
})

ATTACH = Table("Rigid attachment of a member's root (its start point) to the structure.", (
    Field("to", "string", REQUIRED, description="'body' (the free-floating body of [root] type 'free_body', at the "
          "member's start point), 'ground' (clamped) or the name of another member"),
    Field("s", "number", 0.0, "m", "arc length on the member named by `to` (a node of it, at this member's start)",
          ge=0),
))

MEMBER = Table("Beam member: a reference axis made of segments, root to tip.", (
    Field("start_G", "vector3", [0.0, 0.0, 0.0], "m", "root point", frame="G"),
    Field("chord_direction_G", "vector3", [1.0, 0.0, 0.0], "-", "leading-to-trailing-edge direction fixing the section "
          "frames", nonzero=True, frame="G"),
    Field("segments", "array", REQUIRED, description="[[members.<name>.segments]] root to tip", table=SEGMENT),
    Field("attach", "table", None, description="rigid attachment of the root, {to = ..., s = ...}; none: the "
          "member is supported by [root] only", table=ATTACH),
    Field("rigid", "bool", False, description="no flexible coordinates: every node follows the attachment rigidly "
          "(the beam's mass stays, its stiffness is not used); needs `attach`"),
), renamed={"start": renamed("start_G", "global frame"),
            "chord_direction": renamed("chord_direction_G", "global frame")})
