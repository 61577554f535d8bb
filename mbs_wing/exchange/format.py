"""Exchange format v1: the one declaration of every variable of an exchange file (name, shape,
unit, description), from which the reader, the writer and the table in docs/cross-checking.md are generated.

Files are MATLAB .mat (scipy.io.savemat, readable by MATLAB and Octave) or numpy .npz with the
same names and contents. Conventions:
- Index variables (kind 'index') are 1-based in the file (MATLAB convention) and 0-based in
  Python after `read`.
- Nodal basis: per node [u_x, u_y, u_z, theta_x, theta_y, theta_z] in the global frame G,
  theta the incremental rotation vector (delta R = exp([theta]x) R); DOF j (1..6) of node i
  (1..n_nodes) is nodal DOF 6 (i - 1) + j.
- Arrays keep their documented shape in MATLAB (savemat writes them column-major, so
  node_position(i, :) is node i). Vectors may be given as rows or columns; scalars as 1x1.
- Every variable is optional except format_version: a bespoke code writes what it has
  (`mbs-wing compare` solves M, K itself when no eigen-solution is given).
"""
from dataclasses import dataclass
from pathlib import Path

VERSION = "mbs-wing-exchange-1"


@dataclass(frozen=True)
class Variable:
    """name (a valid MATLAB identifier), shape (symbolic dimensions), unit, description, group,
    kind: 'real', 'complex', 'index' (1-based integers in the file), 'text', 'texts' (list of
    strings) or 'int'."""

    name: str
    shape: tuple
    unit: str
    description: str
    group: str
    kind: str = "real"


V = Variable
VARIABLES = (
    # ------------------------------------------------------------------ header
    V("format_version", (), "-", f"format version, '{VERSION}'", "header", "text"),
    V("case_name", (), "-", "case name", "header", "text"),
    V("analysis", (), "-", "analysis of the case the file belongs to (its [analyses.<name>])", "header", "text"),
    V("analysis_type", (), "-", "type of that analysis (static, modes, flutter, flight_modes, dynamic, gust_response, "
      "prescribed_root_motion)", "header",
      "text"),
    V("aero_model", (), "-", "aerodynamic model of a coupled system (strip, vlm)", "header", "text"),
    V("producer", (), "-", "program that wrote the file", "header", "text"),
    # ------------------------------------------------------------------ model
    V("member_names", ("n_members",), "-", "beam member names", "model", "texts"),
    V("node_member", ("n_nodes",), "-", "member of each node (1-based into member_names)", "model", "index"),
    V("node_position", ("n_nodes", 3), "m", "reference (undeformed) node positions in G", "model"),
    V("node_arc_length", ("n_nodes",), "m", "arc length of each node along its member from the member start", "model"),
    V("node_frame", ("n_nodes", 3, 3), "-", "reference section frame C_GS of each node (columns: x_S along the "
      "axis, y_S chordwise, z_S flatwise, in G)", "model"),
    V("element_nodes", ("n_elements", 2), "-", "element connectivity (1-based node numbers)", "model", "index"),
    V("element_length", ("n_elements",), "m", "element arc length", "model"),
    V("element_stiffness", ("n_elements", 6, 6), "SI", "section stiffness in the section frame, strains [axial, "
      "shear y_S, shear z_S, twist, curvature about y_S, curvature about z_S] (N, N m^2)", "model"),
    V("element_mass_per_length", ("n_elements",), "kg/m", "mass per length", "model"),
    V("element_inertia", ("n_elements", 3, 3), "kg m", "section inertia per length about the centre of mass, "
      "section frame", "model"),
    V("element_cg_offset", ("n_elements", 2), "m", "centre of mass from the reference axis, [y_S, z_S]", "model"),
    V("point_mass_node", ("n_point_masses",), "-", "node carrying each point mass (1-based)", "model", "index"),
    V("point_mass_mass", ("n_point_masses",), "kg", "point masses", "model"),
    V("point_mass_offset", ("n_point_masses", 3), "m", "centre of mass from the node, section frame", "model"),
    V("point_mass_inertia", ("n_point_masses", 3, 3), "kg m^2", "inertia about its centre of mass, section frame",
      "model"),
    V("fixed_dof", ("n_fixed",), "-", "nodal DOFs held by the boundary conditions (1-based)", "model", "index"),
    V("free_dof", ("n_free",), "-", "nodal DOFs of M, D, K (1-based, ascending)", "model", "index"),
    V("dependent_dof", ("n_dependent",), "-", "nodal DOFs of nodes joined rigidly to other members' nodes (joined "
      "members): neither free nor fixed, they follow the free DOFs (1-based)", "model", "index"),
    V("dependency", ("n_dependent", "n_free"), "-", "dependent DOFs from the free DOFs, x_dependent = dependency "
      "x_free (a rigid joint: translation u + theta x d, rotation theta)", "model"),
    V("aero_member", (), "-", "the [aero] member (the first lifting member)", "model", "text"),
    V("strip_element", ("n_strips",), "-", "element of each aerodynamic strip (1-based; strips = elements of "
      "the lifting members, aero_member first, then the further lifting surfaces in the case's order, each "
      "root to tip)", "model", "index"),
    V("strip_chord", ("n_strips",), "m", "strip chord", "model"),
    V("panel_corners", ("n_panels", 4, 3), "m", "VLM panel corners in G (VLM exports only): leading inboard, leading "
      "outboard, trailing outboard, trailing inboard of each geometric quadrilateral (panels of a surface in "
      "chordwise rows of spanwise panels)", "model"),
    V("panel_collocation", ("n_panels", 3), "m", "VLM collocation points in G", "model"),
    V("panel_normal", ("n_panels", 3), "-", "VLM panel unit normals in G", "model"),
    V("panel_area", ("n_panels",), "m^2", "VLM panel areas", "model"),
    V("panel_strip", ("n_panels",), "-", "strip of each VLM panel", "model", "index"),
    V("strip_reference_axis_chord", ("n_strips",), "-", "reference-axis position as a fraction of the chord from "
      "the leading edge", "model"),
    V("air_density", (), "kg/m^3", "air density", "model"),
    V("flow_direction", (3,), "-", "free-stream direction in G", "model"),
    # ------------------------------------------------------------------ reference state
    V("ref_displacement", ("n_nodes", 3), "m", "nodal displacements of the reference (static, static "
      "aeroelastic or trimmed) state in G", "state"),
    V("ref_rotation", ("n_nodes", 3), "rad", "rotation vectors of the reference state in G: R = exp([phi]x) R0",
      "state"),
    V("ref_speed", (), "m/s", "flow speed of the reference state (coupled systems)", "state"),
    # ------------------------------------------------------------------ linearised structure
    V("M", ("n_free", "n_free"), "SI", "mass matrix, nodal basis, free DOFs", "linear"),
    V("D", ("n_free", "n_free"), "SI", "damping matrix, nodal basis, free DOFs", "linear"),
    V("K", ("n_free", "n_free"), "SI", "tangent stiffness including load stiffness, nodal basis, free DOFs",
      "linear"),
    V("exudyn_coordinate", ("n_free",), "-", "Exudyn ODE2 coordinate of each free DOF (1-based)", "linear", "index"),
    V("T", ("n_free", "n_free"), "-", "x_nodal = T q_exudyn (free DOFs): blockdiag(I, G) per node, G the "
      "Tait-Bryan xyz rate matrix at the reference angles; M = T^-T M_exudyn T^-1, likewise D and K", "linear"),
    # ------------------------------------------------------------------ eigen-solution
    V("eigenvalues", ("n_modes",), "rad/s", "eigenvalues lambda (i omega for undamped modes; coupled: the "
      "flutter-point or trimmed free-flight system's, Im >= 0)", "eigen", "complex"),
    V("frequencies_rad_s", ("n_modes",), "rad/s", "natural frequencies |Im lambda| (or omega)", "eigen"),
    V("mode_shape", ("n_dof", "n_modes"), "-", "nodal eigenvectors (n_dof = 6 n_nodes, fixed DOFs zero; "
      "complex for coupled modes)", "eigen", "complex"),
    V("mode_labels", ("n_modes",), "-", "dominant motion of each mode (flap, chord, torsion, axial, rigid)",
      "eigen", "texts"),
    V("eigen_structural_share", ("n_modes",), "-", "coupled systems: structural share of each eigenvalue (sum of "
      "its participation factors over x, x_t: 1 structural, 0 aerodynamic states alone); compare matches only "
      "eigenvalues with share >= 0.1", "eigen"),
    # ------------------------------------------------------------------ coupled system
    V("E", ("n_z", "n_z"), "SI", "descriptor matrix of E dz/dt = A z, z = [x (n_free), x_t (n_free), x_a "
      "(n_aero)] in the nodal basis", "coupled"),
    V("A", ("n_z", "n_z"), "SI", "state matrix of E dz/dt = A z", "coupled"),
    V("state_block_names", ("n_blocks",), "-", "names of the state blocks of z (x, x_t, x_a)", "coupled", "texts"),
    V("state_block_sizes", ("n_blocks",), "-", "sizes of the state blocks", "coupled", "int"),
    # ------------------------------------------------------------------ aerodynamic operator
    V("aero_speed", (), "m/s", "flow speed at which the aerodynamic operator is evaluated", "aero"),
    V("aero_A", ("n_a", "n_a"), "1/s", "aerodynamic state space dx_a/dt = aero_A x_a + aero_B u (per-strip inputs "
      "u = [w_ref (n_strips), w_slope (n_strips)]: normalwash at the reference axis, m/s, and its chordwise "
      "gradient = pitch rate, 1/s)", "aero"),
    V("aero_B", ("n_a", "n_u"), "SI", "input matrix of the aerodynamic state space", "aero"),
    V("aero_C", ("n_y", "n_a"), "SI", "output matrix: y = aero_C x_a + aero_D u + aero_E du/dt, y = [F_n "
      "(n_strips), M_p (n_strips)]: normal force along the section normal z_S (N) and nose-up moment about the "
      "reference axis (N m) per strip", "aero"),
    V("aero_D", ("n_y", "n_u"), "SI", "feed-through matrix of the aerodynamic state space", "aero"),
    V("aero_E", ("n_y", "n_u"), "SI", "input-rate (apparent mass) matrix of the aerodynamic state space", "aero"),
    V("aero_input_names", ("n_u",), "-", "names of u: w_ref[1..n_strips], w_slope[1..n_strips]", "aero", "texts"),
    V("aero_output_names", ("n_y",), "-", "names of y: F_n[1..n_strips], M_p[1..n_strips]", "aero", "texts"),
    V("strip_T_q", ("n_u", "n_free"), "SI", "du = strip_T_q dx + strip_T_v dx_t: strip input Jacobians in the "
      "nodal basis (free DOFs)", "aero"),
    V("strip_T_v", ("n_u", "n_free"), "SI", "velocity Jacobian of the strip inputs (nodal basis)", "aero"),
    V("strip_G", ("n_free", "n_u"), "SI", "generalised nodal forces of the strip outputs, f = strip_G y (nodal "
      "basis, free DOFs)", "aero"),
    V("strip_steady_load", ("n_y",), "SI", "steady strip outputs y0 of the reference state", "aero"),
    V("aero_K_steady", ("n_free", "n_free"), "SI", "stiffness -df/dx of nonlinear steady loads (free flight: "
      "strip/lattice steady model, drag, flap); when the operator's steady gain gives the steady loads, the "
      "part not in strip_G aero_D strip_T_q (a lattice on the deformed geometry: the steady circulation's "
      "change with the shape and the Kutta-Joukowski force direction; zero for strip theory)", "aero"),
    V("aero_D_steady", ("n_free", "n_free"), "SI", "damping -df/dx_t of those steady loads (the same parts)",
      "aero"),
    V("aero_D_steady_part", ("n_y", "n_u"), "SI", "part of aero_D replaced by aero_K_steady, aero_D_steady (the "
      "operator's steady gain; zero otherwise). Coupled system: K_eff = K + aero_K_steady - strip_G (aero_D - "
      "aero_D_steady_part) strip_T_q, D_eff = D + aero_D_steady - strip_G ((aero_D - aero_D_steady_part) "
      "strip_T_v + aero_E strip_T_q), M_eff = M - (1 - aero_mass_in_M) strip_G aero_E strip_T_v; "
      "E = blockdiag(I, M_eff, I), A = [0 I 0; -K_eff -D_eff strip_G aero_C; aero_B strip_T_q aero_B strip_T_v "
      "aero_A]", "aero"),
    V("aero_mass_in_M", (), "-", "1 when M already holds the apparent mass strip_G aero_E strip_T_v, else 0",
      "aero", "int"),
    # ------------------------------------------------------------------ free flight about trim
    V("flight_condition", (), "-", "flight condition ([[flight.conditions]] name)", "flight", "text"),
    V("trim_alpha", (), "rad", "trimmed angle of attack", "flight"),
    V("trim_thrust", (), "N", "trimmed thrust", "flight"),
    V("trim_flap", (), "rad", "trimmed deflection of the control named 'flap' (the single flap of a case without a "
      "control list)", "flight"),
    V("control_names", ("n_controls",), "-", "control surfaces ([controls.<name>]; 'flap': the single [flight] flap)",
      "flight", "texts"),
    V("control_strip_gain", ("n_controls", "n_strips"), "-", "surface deflection of each strip per unit control "
      "deflection (trailing edge toward -z_S positive; an antisymmetric control: + on the right, y_G > 0 of the "
      "symmetry plane, - on the left)", "flight"),
    V("trim_control_deflection", ("n_controls",), "rad", "trimmed (or fixed) deflection of each control surface",
      "flight"),
    V("phugoid_eigenvalue", (), "1/s", "identified phugoid eigenvalue (NaN: none identified)", "flight", "complex"),
    V("short_period_eigenvalue", (), "1/s", "identified short-period eigenvalue (NaN: none identified)", "flight",
      "complex"),
    V("rigid_body_modes", ("n_dof", "n_rigid"), "-", "rigid-body motions of the trimmed aircraft in the nodal "
      "basis: forward translation x_G, plunge z_G, pitch about y_G through the body node (rad); a full-span "
      "model adds side translation y_G, roll about x_G and yaw about z_G (n_rigid 3 or 6)", "flight"),
    # ------------------------------------------------------------------ sweeps and stability points
    V("sweep_speeds", ("n_speeds",), "m/s", "speeds of the stability sweep", "sweep"),
    V("sweep_eigenvalues", ("n_speeds", "n_branches"), "1/s", "tracked eigenvalues (NaN where not found)",
      "sweep", "complex"),
    V("sweep_labels", ("n_branches",), "-", "branch labels (the in-vacuo mode each continues)", "sweep", "texts"),
    V("flutter_speed", (), "m/s", "flutter speed (NaN: none in the range)", "sweep"),
    V("flutter_frequency_rad_s", (), "rad/s", "flutter frequency", "sweep"),
    V("divergence_speed", (), "m/s", "divergence speed (NaN: none in the range)", "sweep"),
    # ------------------------------------------------------------------ time histories of response runs
    V("time", ("n_times",), "s", "times of the recorded steps of a response run (dynamic, prescribed_root_motion, gust_response)",
      "time"),
    V("time_node_displacement", ("n_times", "n_nodes", 3), "m", "nodal displacements in G at each time "
      "(node order of node_position)", "time"),
    V("time_node_rotation", ("n_times", "n_nodes", 3), "rad", "rotation vectors in G at each time, relative to "
      "the reference frames: R(t) = exp([phi]x) R0 (exact, from the node rotation matrices; |phi| <= pi)", "time"),
    V("time_root_force", ("n_times", 3), "N", "force the clamp (or the prescribed root motion) exerts on the wing "
      "at the root node, in G (a static tip load P gives -P)", "time"),
    V("time_root_moment", ("n_times", 3), "N m", "moment the clamp exerts on the wing about the root node's current "
      "position, in G (a static tip load P at r gives -(r - r_root) x P)", "time"),
    V("time_root_node", (), "-", "node held by the clamp whose reaction time_root_force / time_root_moment are "
      "(1-based)", "time", "index"),
    V("time_tip_node", (), "-", "node whose history compare reports as the tip (1-based; default: the node of "
      "largest arc length of member 1)", "time", "index"),
)

BY_NAME = {v.name: v for v in VARIABLES}
GROUPS = ("header", "model", "state", "linear", "eigen", "coupled", "aero", "flight", "sweep", "time")


def _shape_text(shape):
    if not shape:
        return "scalar"
    return "(" + ", ".join(str(d) for d in shape) + ")"


def markdown_table():
    """The table of the format in docs/cross-checking.md (generated from VARIABLES)."""
    lines = [f"Exchange format `{VERSION}` (generated from `mbs_wing/exchange/format.py`):", "",
             "| group | name | shape | unit | description |", "|---|---|---|---|---|"]
    for v in VARIABLES:
        kind = {"index": " (1-based)", "complex": " (complex)", "texts": " (strings)", "text": " (string)"}.get(v.kind, "")
        lines.append(f"| {v.group} | `{v.name}` | {_shape_text(v.shape)} | {v.unit} | {v.description}{kind} |")
    return "\n".join(lines)


#: the page holding markdown_table (between its title line and the first line after the table)
PAGE = Path(__file__).resolve().parents[2] / "docs" / "cross-checking.md"


def generated_page(text):
    """`text` (docs/cross-checking.md) with its exchange-format table made anew from VARIABLES:
    everything from the first line starting 'Exchange format `' to the end of the table that
    follows is replaced."""
    lines = text.split("\n")
    starts = [k for k, line in enumerate(lines) if line.startswith("Exchange format `")]
    if not starts:
        raise ValueError(f"{PAGE.name}: no line starting 'Exchange format `' to put the format table at")
    end = starts[0]
    while end < len(lines) and (lines[end].startswith(("Exchange format `", "|")) or not lines[end].strip()
                                and end + 1 < len(lines) and lines[end + 1].startswith(("Exchange format `", "|"))):
        end += 1
    return "\n".join(lines[:starts[0]] + markdown_table().split("\n") + lines[end:])
