"""Composite sections in the case format: [materials], [laminates], [sections] type = "thin_walled"
build the same Section as the modeller called directly, and every bad input is one InputError
naming its field before anything is computed."""
import subprocess
import sys
import tomllib

import numpy as np
import pytest

from conftest import apply_overrides
from mbs_wing.errors import InputError
from mbs_wing.physics.laminate import Laminate, OrthotropicMaterial
from mbs_wing.physics.thin_walled import thin_walled_section
from mbs_wing.pipeline import validate_case

CASE = """
[materials.graphite]
E1 = 141.9e9
E2 = 9.79e9
G12 = 6.0e9
nu12 = 0.42
density = 1600.0

[laminates.skin]
type = "plies"
angles_deg = [30, 0]
symmetric = true
ply_thickness = 0.5e-3
material = "graphite"

[laminates.spar]
type = "lamination_parameters"
material = "graphite"
thickness = 2.0e-3
lamination_parameters_A = [0.0, 0.0, -1.0, 0.0]     # +-45 plies, many alternating pairs (D16 -> 0)
lamination_parameters_D = [0.0, 0.0, -1.0, 0.0]

[sections.box]
type = "thin_walled"
points = [[-0.15, -0.05], [0.15, -0.05], [0.15, 0.05], [-0.15, 0.05]]
nonstructural_mass = 0.5
nonstructural_cg_S = [0.05, 0.0]
[[sections.box.walls]]
points = [0, 1]
laminate = "skin"
[[sections.box.walls]]
points = [1, 2]
laminate = "spar"
[[sections.box.walls]]
points = [3, 2]           # the upper skin laid like the lower one (the same fibres seen from above)
laminate = "skin"
[[sections.box.walls]]
points = [3, 0]
laminate = "spar"

[members.wing]
[[members.wing.segments]]
type = "straight"
length = 2.0
direction_G = [0.0, 1.0, 0.0]
elements = 4
section = "box"

[root]
type = "clamped"
member = "wing"

[analyses.modes]
type = "modes"
n_modes = 4
"""

GRAPHITE = OrthotropicMaterial(141.9e9, 9.79e9, 6.0e9, 0.42, 1600.0)


def document():
    return tomllib.loads(CASE)


def error_of(data):
    with pytest.raises(InputError) as info:
        validate_case(data, name="test")
    return str(info.value)


def test_case_builds_the_modeller_section():
    case = validate_case(document(), name="test")
    section = case.sections()["box"]
    skin = Laminate.from_plies(GRAPHITE, [30, 0, 0, 30], 0.5e-3)
    spar = Laminate.from_lamination_parameters(GRAPHITE, 2.0e-3, [0, 0, -1, 0], [0, 0, -1, 0])
    points = [[-0.15, -0.05], [0.15, -0.05], [0.15, 0.05], [-0.15, 0.05]]
    from mbs_wing.physics.thin_walled import NonstructuralMass
    direct = thin_walled_section(points, np.array([[0, 1], [1, 2], [3, 2], [3, 0]]), [skin, spar, skin, spar],
                                 nonstructural_masses=[NonstructuralMass(0.5, (0.05, 0.0))])
    scale = np.sqrt(np.outer(np.diag(direct.stiffness), np.diag(direct.stiffness)))
    assert np.all(np.abs(section.stiffness - direct.stiffness) <= 1e-12 * scale)
    assert section.mass_per_length == pytest.approx(direct.mass_per_length, rel=1e-14)
    assert np.allclose(section.cg_offset, direct.cg_offset)
    # CAS skins: flatwise bending-twist coupling present
    K = section.stiffness
    assert abs(K[3, 4]) > 0.05 * np.sqrt(K[3, 3] * K[4, 4])
    props = case.thin_walled_sections()["box"]
    assert np.allclose(props.stiffness, K)


def test_orientation_rotates_plies_and_lamination_parameters():
    """orientation_deg = 10 on [30, 0]s is [40, 10]s; on lamination parameters the same rotation."""
    d = document()
    d["laminates"]["skin"]["orientation_deg"] = 10.0
    d["laminates"]["spar"]["orientation_deg"] = 10.0
    rotated = validate_case(d, name="test").sections()["box"].stiffness
    d = document()
    d["laminates"]["skin"]["angles_deg"] = [40, 10]
    # +-45 pairs turned by 10 deg are +55 / -35 pairs: V = [cos 2t, sin 2t, cos 4t, sin 4t] averaged
    pair = np.radians([55.0, -35.0])
    V = [float(np.mean(f(k * pair))) for k, f in ((2, np.cos), (2, np.sin), (4, np.cos), (4, np.sin))]
    d["laminates"]["spar"]["lamination_parameters_A"] = V
    d["laminates"]["spar"]["lamination_parameters_D"] = V
    expected = validate_case(d, name="test").sections()["box"].stiffness
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    assert np.all(np.abs(rotated - expected) <= 1e-10 * scale)


@pytest.mark.parametrize("path, value, field, message", [
    ("laminates.skin.ply_thickness", 0.0, "laminates.skin.ply_thickness", "must be > 0"),
    ("laminates.skin.ply_thickness", [0.5e-3, -1e-3], "laminates.skin.ply_thickness[1]", "must be > 0"),
    ("laminates.spar.lamination_parameters_A", [0.9, 0.0, -1.0, 0.0], "laminates.spar.lamination_parameters_A",
     "outside the feasible region"),
    ("laminates.spar.lamination_parameters_D", [0.0, 0.0, 1.0, 0.0], "laminates.spar.lamination_parameters_D[2]",
     "incompatible"),
    ("laminates.spar.lamination_parameters_A", [0.0, 0.0, 1.2, 0.0], "laminates.spar.lamination_parameters_A[2]",
     "> 1"),
    ("sections.box.walls.2.laminate", "core", "sections.box.walls[2].laminate", "unknown laminate 'core'"),
    ("laminates.skin.material", "steel", "laminates.skin.material", "unknown material 'steel'"),
    ("laminates.spar.material", "steel", "laminates.spar.material", "unknown material 'steel'"),
    ("materials.graphite.nu12", 5.0, "materials.graphite.nu12", "below sqrt(E1/E2)"),
    ("materials.graphite.E2", -1.0, "materials.graphite.E2", "must be > 0"),
    ("sections.box.walls.3.points", [3, 1], "sections.box.walls", "open contour"),
    ("sections.box.walls.3.points", [3, 3], "sections.box.walls[3].points", "two different points"),
    ("sections.box.walls.3.points", [3, 9], "sections.box.walls[3].points", "second point index 9"),
    ("sections.box.walls.3.points", [3], "sections.box.walls[3].points", "[first, second]"),
    ("sections.box.points", [[-0.15, -0.05], [0.15, -0.05], [0.15, 0.05], [-0.15, 0.05], [-0.3, 0.0]],
     "sections.box.points[4]", "is on no wall"),
    ("sections.box.cells", [[0, 1, 3]], "sections.box.cells[0]", "points 1 and 3 are not joined"),
    ("sections.box.walls.0.thickness", 1.0, "sections.box.walls[0].thickness", "unknown field"),
    ("sections.box.mass_per_length", 1.0, "sections.box.mass_per_length", "unknown field"),
])
def test_bad_input_names_the_field(path, value, field, message):
    d = document()
    apply_overrides(d, {path: value})
    text = error_of(d)
    assert text.startswith(field + ":"), text
    assert message in text, text
    assert "\n" not in text


def test_open_contour_is_refused():
    d = document()
    del d["sections"]["box"]["walls"][3]
    text = error_of(d)
    assert text.startswith("sections.box.walls:") and "open contour" in text


def test_self_intersecting_contour_is_refused():
    d = document()
    d["sections"]["box"]["points"] = [[-0.15, -0.05], [0.15, 0.05], [0.15, -0.05], [-0.15, 0.05]]
    text = error_of(d)
    assert text.startswith("sections.box.walls[") and "must not intersect itself" in text


def test_cli_reports_one_line_and_exit_2(tmp_path):
    d = CASE.replace("ply_thickness = 0.5e-3", "ply_thickness = -0.5e-3")
    path = tmp_path / "bad.toml"
    path.write_text(d)
    run = subprocess.run([sys.executable, "-m", "mbs_wing.cli", "validate", str(path)], capture_output=True, text=True)
    if "invalid choice" in run.stderr:
        run = subprocess.run([sys.executable, "-m", "mbs_wing.cli", "run", str(path)], capture_output=True, text=True)
    assert run.returncode == 2, run.stderr
    lines = [line for line in run.stderr.strip().splitlines() if line.strip()]
    assert len(lines) == 1 and "laminates.skin.ply_thickness" in lines[0], run.stderr
