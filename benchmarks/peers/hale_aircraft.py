"""SHARPy's flexible HALE aircraft (wing with dihedral tips, fuselage, fin, tail plane): trim and
linear flight-dynamic eigenvalues about trim, as a peer reference for whole-aircraft models.

    SHARPY_VENV=~/.venvs/sharpy python benchmarks/peers/hale_aircraft.py
        [--multiplier 1] [--chordwise 4] [--wake 20] [--stiffness-factor 1]
        [--out benchmarks/peers/results] [--data benchmarks/peers/data] [--work DIR]
        [--modal-projection K [K ...]] [--nodal-variant] [--remove-dofs eta] [--no-load-stiffness]
        [--no-gravity | --also-no-gravity] [--also-euler-ned] [--tag TAG]
    <SHARPy's python> benchmarks/peers/hale_aircraft.py --check-euler

The model is SHARPy's own: its generator `sharpy/cases/coupled/simple_HALE/generate_hale.py`
(the same model as its test `tests/coupled/dynamic/hale/generate_hale.py`, whose settings are
`n_elem_multiplier = 1`, 4 chordwise panels, 20 wake panels) is executed unchanged apart from its
output folder and mesh numbers. The script then runs SHARPy (in its own venv, as a subprocess of
itself) with the recipe of SHARPy's linear flying-wing example (docs `linear_horten.ipynb`):
StaticTrim (alpha, elevator, thrust) -> one DynamicCoupled step (gives the structure its flight
velocity) -> Modal -> LinearAssembler (LinearAeroelastic, nodal beam, Euler angles, track_body)
-> AsymptoticStability. The trim starts from a guess away from the values quoted by the generator
(alpha 4.31 deg, elevator -2.08 deg, thrust 6.16 N) so that the trim is measured, not copied.

Writes
- <out>/hale_aircraft[_suffix].json: trim (alpha, elevator, thrust, SHARPy's iteration table with
  the residual forces), the flight-dynamic eigenvalues identified by eigenvector content (phugoid,
  short period, roll, spiral, Dutch roll), all low-frequency roots with rigid-body content, mesh
  settings and wall times (the suffix names a mesh or stiffness factor other than the test's);
- <data>/hale_aircraft.json (the test's mesh and stiffness only): the model in a neutral form (SI
  units, frames stated) from which a case of another code can be written: nodes, elements, stiffness and mass per element, lumped masses,
  lifting surfaces with chord / elastic axis / airfoil, control surfaces, thrust.

Identification: each eigenvector's rigid-body states (SHARPy's A-frame velocity V, angular
velocity W and Euler angles, turned into flight-mechanics body axes: x forward, y right, z down)
are scaled to u/U, v/U, w/U, p b/2U, q c/U, r b/2U, phi, theta, psi. A root is longitudinal when
the (u, w, q, theta) part is the larger. Phugoid: the slowest longitudinal oscillation led by u;
short period: the slowest longitudinal oscillation led by w; Dutch roll: the slowest lateral
oscillation led by r; spiral: the slowest lateral real root led by psi or phi; roll: the lateral
real root led by p whose eigenvector has the largest rigid-body share (rigid_participation: norm
of the rigid states over the norm of the whole eigenvector). The other candidates of the short
period and roll are listed too, and every root below 20 rad/s with rigid-body content. For each
root flexible_to_rigid_velocity is the largest flexible nodal velocity over |V| + |W| b/2 of the
same eigenvector. The coupled system (A, dt, state layout) is kept as linear_system.npz in the work
folder.

Linear variants about the same trim (`--modal-projection`, `--remove-dofs`; one SHARPy process: the
flow stops after Modal and LinearAssembler runs once per variant, each from a copy of Modal's
matrices, since SHARPy's FlexDynamic adds the Euler-angle and gravity terms into them in place):
- `nodal`: the default run again (LinearBeam on the nodal DOFs), its roots beside the flow's;
- `modal_K`: LinearBeam modal_projection on, inout_coords 'modes', num_modes = 9 + K: SHARPy
  projects the beam (its FlexDynamic.update_modal: the eigenvectors of M^-1 K of Modal's matrices,
  before the gravity, follower-force and aerodynamic stiffness terms are added) on its 9 rigid-body
  DOFs (A-frame velocity, angular velocity, Euler angles; eigenvalue zero) and the K lowest elastic
  modes. K = 0 is the aircraft frozen in its trimmed shape (the rigid body, its inertia and its
  lattice about the deformed shape), with the wake states;
- every variant also residualised on its aerodynamic states (`..._qs`: the discrete-time steady
  response of the lattice and its wake to the beam's displacements and velocities, x_a = (I -
  A_aa)^-1 A_ab x_b, the quasi-steady aerodynamics of this project's frozen_shape_roots);
- `remove_dofs_eta`: LinearBeam remove_dofs ['eta'] (kept as the error SHARPy 2.4 raises, if any);
- suffixes: `_noloadK` (`--no-load-stiffness`: Modal's K assembled again without the applied
  forces, modal_matrices_without_loads), `_nogravity` (LinearBeam gravity off), `_eulerNED` (the
  linear Euler-angle propagation with algebra.deuler_dt_NED, the inverse of algebra.euler2rot's
  rate map, instead of algebra.deuler_dt: euler_kinematics_check, `--check-euler`).
Writes <out>/hale_aircraft_linear_variants.json (the roots of each variant identified as above,
SHARPy's Modal at trim: frequencies, M / C / K and eigenvectors in <work>/modal_at_trim.npz).
"""
import argparse
import json
import os
import re
import subprocess
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
SHARPY_VENV = Path(os.environ.get("SHARPY_VENV", Path.home() / ".venvs" / "sharpy")).expanduser()
GENERATOR = "cases/coupled/simple_HALE/generate_hale.py"
QUOTED_TRIM = {"alpha_deg": 4.31, "elevator_deg": -2.08, "thrust_N": 6.16}
TRIM_GUESS = {"alpha_deg": 3.5, "elevator_deg": 0.0, "thrust_N": 5.0}


# ---------------------------------------------------------------- model (SHARPy's own generator)
def generate_model(route, multiplier, chordwise, stiffness_factor=1.0):
    """Execute SHARPy's HALE generator in `route` with `n_elem_multiplier` and `m` replaced (and
    its stiffness scale `sigma` multiplied by stiffness_factor: every member's stiffness scales
    with it); returns the generator's namespace (flight condition and geometry parameters)."""
    import sharpy
    source = (Path(sharpy.__file__).parent / GENERATOR).read_text()
    replacements = {r"^route = .*$": f"route = {str(route)!r} + '/'",
                    r"^n_elem_multiplier = .*$": f"n_elem_multiplier = {int(multiplier)}",
                    r"^m = \d+\s*$": f"m = {int(chordwise)}",
                    r"^sigma = (.*)$": f"sigma = (\\1) * {float(stiffness_factor)!r}"}
    for pattern, new in replacements.items():
        source, n = re.subn(pattern, new, source, count=1, flags=re.M)
        if n != 1:
            raise RuntimeError(f"generator changed: no line {pattern!r}")
    namespace = {"__file__": str(Path(route) / "generate_hale.py"), "__name__": "hale_generator"}
    exec(compile(source, "generate_hale.py", "exec"), namespace)
    return namespace


def read_h5(path):
    import h5py
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                value = obj[()]
                out[name] = value.decode() if isinstance(value, bytes) else np.asarray(value)
        f.visititems(visit)
    return out


def neutral_model(fem, aero, gen):
    """The model as plain data (SI, frames stated); see the module docstring of the data file."""
    coords = fem["coordinates"]
    conn = fem["connectivities"]
    beam = fem["beam_number"]
    stiff = fem["stiffness_db"][fem["elem_stiffness"]]
    mass = fem["mass_db"][fem["elem_mass"]]
    length = np.linalg.norm(coords[conn[:, 1]] - coords[conn[:, 0]], axis=1)
    mass_per_length = mass[:, 0, 0]
    lumped = [{"node": int(n), "mass_kg": float(m_), "position_B_m": p.tolist(), "inertia_B_kgm2": j.tolist()}
              for n, m_, p, j in zip(fem["lumped_mass_nodes"], fem["lumped_mass"],
                                     fem["lumped_mass_position"], fem["lumped_mass_inertia"])]
    total_mass = float(np.sum(mass_per_length * length) + np.sum(fem["lumped_mass"]))
    mid = coords[conn[:, 2]]
    r_cg = (np.sum((mass_per_length * length)[:, None] * mid, axis=0)
            + sum(l["mass_kg"] * coords[l["node"]] for l in lumped)) / total_mass
    surf_names = {0: "right_wing", 1: "left_wing", 2: "fin", 3: "right_tail", 4: "left_tail"}
    # members by lifting surface (the fuselage carries none); the generator's beam_number is not
    # used: it does not follow the members (its left wing and the dihedral parts overlap)
    members = []
    for i, name in [(-1, "fuselage")] + sorted(surf_names.items()):
        e = np.flatnonzero(aero["surface_distribution"] == i)
        members.append({
            "name": name, "elements": e.tolist(), "n_elements": int(e.size),
            "length_m": float(length[e].sum()),
            "stiffness_diag_B": np.diag(stiff[e[0]]).tolist(), "mass_diag_B": np.diag(mass[e[0]]).tolist(),
            "uniform": bool(np.allclose(stiff[e], stiff[e[0]]) and np.allclose(mass[e], mass[e[0]])),
            "lifting_surface": name if i >= 0 else None})
    surfaces = []
    for i in range(len(aero["surface_m"])):
        e = np.flatnonzero(aero["surface_distribution"] == i)
        nodes = np.unique(conn[e])
        surfaces.append({
            "name": surf_names[i], "index": i, "elements": e.tolist(), "chordwise_panels": int(aero["surface_m"][i]),
            "chord_m": float(aero["chord"][e].mean()), "elastic_axis_fraction": float(aero["elastic_axis"][e].mean()),
            "airfoil": int(aero["airfoil_distribution"][e[0], 0]),
            "span_nodes": nodes.tolist(), "root_node_position_A_m": coords[conn[e[0], 0]].tolist(),
            "tip_node_position_A_m": coords[conn[e[-1], 1]].tolist()})
    controls = []
    labels = {0: "elevator (all-moving tail plane, both halves)", 1: "rudder"}
    for i in range(len(aero["control_surface_type"])):
        e = np.flatnonzero((aero["control_surface"] == i).any(axis=1))
        controls.append({
            "index": i, "name": labels.get(i, f"control_{i}"), "elements": e.tolist(),
            "surfaces": sorted({surf_names[int(s)] for s in aero["surface_distribution"][e]}),
            "chordwise_panels": int(aero["control_surface_chord"][i]),
            "hinge_coord_from_elastic_axis_over_chord": float(aero["control_surface_hinge_coord"][i]),
            "generator_deflection_rad": float(aero["control_surface_deflection"][i]),
            "type": "static" if aero["control_surface_type"][i] == 0 else "dynamic"})
    thrust_nodes = np.flatnonzero(np.abs(fem["app_forces"]).sum(axis=1))
    return {
        "description": "SHARPy's flexible HALE aircraft (generator sharpy/" + GENERATOR + ", same model as "
                       "tests/coupled/dynamic/hale/generate_hale.py), exported from the HDF5 inputs SHARPy reads.",
        "units": "SI: m, kg, N, rad, s; stiffness N (EA, GA), N m^2 (GJ, EI); mass per length kg/m, "
                 "inertia per length kg m.",
        "frames": {
            "A": "SHARPy body frame, origin at node 0 (wing root on the wing's beam axis, which is at "
                 "elastic_axis_fraction of the chord from the leading edge): x aft along the fuselage, "
                 "y along the right wing, z up. At trim the A frame is pitched nose up by alpha about y "
                 "(free stream along +x of the inertial frame G, gravity along -z of G).",
            "B": "element frame: x_B along the beam from its first to its second end node, y_B set by "
                 "frame_of_reference_delta (a vector in A, orthogonalised), z_B = x_B x y_B. Stiffness and "
                 "mass matrices are in B with order (x, y, z translation, x, y, z rotation): diag "
                 "(EA, GA_y, GA_z, GJ, EI_y, EI_z) and (m, m, m, J_x, J_y, J_z) per unit length.",
        },
        "flight_condition": {"u_inf_m_s": float(gen["u_inf"]), "rho_kg_m3": float(gen["rho"]), "gravity_m_s2": 9.81,
                             "quoted_trim": QUOTED_TRIM, "sigma_stiffness_factor": float(gen["sigma"])},
        "nodes_A_m": coords.tolist(),
        "elements": {
            "connectivity": conn.tolist(),
            "connectivity_note": "3-noded elements, SHARPy order (end 1, end 2, middle)",
            "beam_number": beam.tolist(), "length_m": length.tolist(),
            "frame_of_reference_delta_A": fem["frame_of_reference_delta"].tolist(),
            "structural_twist_rad": fem["structural_twist"].tolist(),
            "stiffness_B": stiff.tolist(), "mass_per_length_B": mass.tolist()},
        "boundary_conditions": {"node_code": fem["boundary_conditions"].tolist(),
                                "note": "1: free-flying reference node (A frame origin), -1: free end, 0: interior"},
        "lumped_masses": lumped,
        "thrust": {"nodes": thrust_nodes.tolist(), "direction_B": "+y_B of node 0 (= -x_A, forward)",
                   "generator_value_N": float(gen["thrust"])},
        "totals": {"mass_kg": total_mass, "centre_of_mass_A_m": r_cg.tolist()},
        "members": members,
        "lifting_surfaces": surfaces,
        "surface_note": "Each surface is a flat lattice on its member's beam axis, its chord along "
                        "+x_A (aft; aligned_grid: the chord follows the free stream), the leading "
                        "edge elastic_axis_fraction * chord ahead of the beam axis; spanwise the "
                        "lattice has 2 panels per 3-noded element (one per node interval), "
                        "chordwise chordwise_panels uniform panels. The wing is straight to y = 12 m "
                        "then has 20 deg dihedral to the tip; the tail plane sits on top of the fin "
                        "(a T-tail, z = 2.5 m) 10 m aft of the wing's beam axis.",
        "aero_per_element_node": {
            "chord_m": aero["chord"].tolist(), "elastic_axis_fraction": aero["elastic_axis"].tolist(),
            "twist_rad": aero["twist"].tolist(), "sweep_rad": aero["sweep"].tolist(),
            "airfoil_index": aero["airfoil_distribution"].tolist(),
            "surface_index": aero["surface_distribution"].tolist(), "surface_m": aero["surface_m"].tolist(),
            "control_surface_index": aero["control_surface"].tolist(), "aero_node": aero["aero_node"].tolist()},
        "airfoils": {k.split("/", 1)[1]: {"camber_line_x_over_c_z_over_c": "flat plate (NACA 00xx camber = 0)",
                                          "points": int(v.shape[0])}
                     for k, v in aero.items() if k.startswith("airfoils/")},
        "control_surfaces": controls,
        "control_surface_note": "hinge_coord: hinge position from the elastic axis in chords, positive aft; "
                                "chordwise_panels: the number of trailing-edge panels that rotate (the "
                                "elevator: all 4, an all-moving tail plane; the rudder: the last of 4). "
                                "Sign, measured in SHARPy's trim iterations: a positive elevator "
                                "deflection pitches the aircraft nose down (trailing edge down, more "
                                "tail lift): +2.86 deg at alpha 3.5 deg changes M_y by -382 N m.",
    }


# ---------------------------------------------------------------- SHARPy settings
def settings(gen, route, name, wake, newmark_damp):
    import sharpy.utils.algebra as algebra
    u, rho, dt = float(gen["u_inf"]), float(gen["rho"]), float(gen["dt"])
    alpha = np.deg2rad(TRIM_GUESS["alpha_deg"])
    tol = 1e-6
    flow = ["BeamLoader", "AerogridLoader", "StaticTrim", "DynamicCoupled", "Modal", "LinearAssembler",
            "AsymptoticStability"]
    static_uvlm = {"print_info": "off", "horseshoe": "off", "num_cores": 2, "n_rollup": 0, "rollup_dt": dt,
                   "rollup_aic_refresh": 1, "rollup_tolerance": 1e-4, "vortex_radius": 1e-6,
                   "velocity_field_generator": "SteadyVelocityField",
                   "velocity_field_input": {"u_inf": u, "u_inf_direction": [1.0, 0.0, 0.0]}, "rho": rho}
    nonlinear_static = {"print_info": "off", "max_iterations": 150, "num_load_steps": 1, "delta_curved": 1e-1,
                        "min_delta": tol, "gravity_on": "on", "gravity": 9.81}
    static_coupled = {"print_info": "off", "structural_solver": "NonLinearStatic",
                      "structural_solver_settings": nonlinear_static, "aero_solver": "StaticUvlm",
                      "aero_solver_settings": static_uvlm, "max_iter": 100, "n_load_steps": int(gen["n_step"]),
                      "tolerance": 1e-5, "relaxation_factor": float(gen["structural_relaxation_factor"])}
    c = {}
    c["SHARPy"] = {"case": name, "route": str(route) + "/", "flow": flow, "write_screen": "off",
                   "write_log": "on", "log_folder": str(route) + "/output/", "log_file": name + ".log"}
    c["BeamLoader"] = {"unsteady": "on", "orientation": algebra.euler2quat(np.array([0.0, alpha, 0.0]))}
    c["AerogridLoader"] = {"unsteady": "on", "aligned_grid": "on", "mstar": int(wake),
                           "freestream_dir": [1.0, 0.0, 0.0], "wake_shape_generator": "StraightWake",
                           "wake_shape_generator_input": {"u_inf": u, "u_inf_direction": [1.0, 0.0, 0.0], "dt": dt}}
    c["StaticTrim"] = {"solver": "StaticCoupled", "solver_settings": static_coupled, "print_info": "off",
                       "initial_alpha": alpha, "initial_deflection": np.deg2rad(TRIM_GUESS["elevator_deg"]),
                       "initial_thrust": TRIM_GUESS["thrust_N"], "thrust_nodes": [0], "tail_cs_index": 0,
                       "fz_tolerance": 1e-2, "fx_tolerance": 1e-2, "m_tolerance": 1e-2, "max_iter": 100,
                       "save_info": "on"}
    c["StaticCoupled"] = static_coupled
    structural_dynamic = {"print_info": "off", "initial_velocity_direction": [-1.0, 0.0, 0.0],
                          "max_iterations": 950, "delta_curved": 1e-6, "min_delta": tol, "newmark_damp": 5e-3,
                          "gravity_on": "on", "gravity": 9.81, "num_steps": 1, "dt": dt, "initial_velocity": u}
    step_uvlm = {"print_info": "off", "num_cores": 2, "convection_scheme": 2, "vortex_radius": 1e-6,
                 "velocity_field_generator": "SteadyVelocityField",
                 "velocity_field_input": {"u_inf": 0.0, "u_inf_direction": [1.0, 0.0, 0.0]},
                 "rho": rho, "n_time_steps": 1, "dt": dt, "gamma_dot_filtering": 3}
    c["DynamicCoupled"] = {"print_info": "off", "structural_solver": "NonLinearDynamicCoupledStep",
                           "structural_solver_settings": structural_dynamic, "aero_solver": "StepUvlm",
                           "aero_solver_settings": step_uvlm, "fsi_substeps": 200, "fsi_tolerance": 1e-4,
                           "relaxation_factor": float(gen["relaxation_factor"]), "minimum_steps": 1,
                           "relaxation_steps": 150, "final_relaxation_factor": 0.5, "n_time_steps": 1, "dt": dt,
                           "include_unsteady_force_contribution": "off"}
    c["Modal"] = {"print_info": "off", "use_undamped_modes": True, "NumLambda": 30, "rigid_body_modes": True,
                  "write_modes_vtk": "off", "print_matrices": "off", "continuous_eigenvalues": "off", "dt": dt,
                  "plot_eigenvalues": False, "rigid_modes_cg": False}
    c["LinearAssembler"] = {"linear_system": "LinearAeroelastic", "linearisation_tstep": -1,
                            "linear_system_settings": {
                                "beam_settings": {"modal_projection": "off", "inout_coords": "nodes",
                                                  "discrete_time": True, "newmark_damp": newmark_damp,
                                                  "discr_method": "newmark", "dt": dt, "proj_modes": "undamped",
                                                  "num_modes": 9, "print_info": "off", "gravity": "on",
                                                  "remove_dofs": []},
                                "aero_settings": {"dt": dt, "integr_order": 2, "density": rho,
                                                  "remove_predictor": "off", "use_sparse": "off",
                                                  "vortex_radius": 1e-6, "remove_inputs": ["u_gust"]},
                                "track_body": "on", "use_euler": "on"}}
    c["AsymptoticStability"] = {"print_info": "off", "frequency_cutoff": 0, "export_eigenvalues": "on",
                                "num_evals": 100}
    return c


def write_config(c, path):
    import configobj
    cfg = configobj.ConfigObj()
    cfg.filename = str(path)
    for k, v in c.items():
        cfg[k] = v
    cfg.write()


# ---------------------------------------------------------------- eigen-analysis
def rigid_state_rows(ss):
    """Rows of the rigid-body states in SHARPy's coupled state vector: dict name -> index array."""
    rows = {}
    for var in ss.state_variables.vector_variables:
        rows[var.name] = np.arange(var.first_position, var.first_position + var.size)
    return rows


def flight_modes(ss, u_inf, c_ref, b_half, cutoff_rad_s=20.0):
    """Continuous-time eigenvalues of the coupled discrete-time system near the origin and their
    rigid-body content; identification as in the module docstring."""
    A = np.asarray(ss.A.todense()) if hasattr(ss.A, "todense") else np.asarray(ss.A)
    z, vecs = np.linalg.eig(A)
    s = np.log(z.astype(complex)) / ss.dt
    rows = rigid_state_rows(ss)
    names = [v.name for v in ss.state_variables.vector_variables]
    keep = (np.abs(s.imag) < cutoff_rad_s) & (np.abs(s.real) < cutoff_rad_s) & (s.imag >= -1e-9)
    out = []
    for k in np.flatnonzero(keep):
        v = vecs[:, k]
        rig = rigid_vector(v, rows)
        if rig is None:
            continue
        out.append(describe(s[k], rig, u_inf, c_ref, b_half, v, rows))
    return out, names, {n: int(r.size) for n, r in rows.items()}


def rigid_vector(v, rows):
    """(u, v, w, p, q, r, phi, theta, psi) of eigenvector v in SHARPy's A-frame components; None
    if the system has no rigid-body states. SHARPy 2.4's nodal LinearBeam (use_euler) orders its
    states 'eta', 'beta_bar', 'eta_dot', 'beta'; 'beta' holds the A-frame velocity V (3), angular
    velocity W (3) and the Euler angles (3; its first-order orientation equation sits in the
    velocity-level block), 'beta_bar' their time integrals."""
    if "beta" not in rows:
        return None
    return v[rows["beta"]][:9]


def describe(s, rig, u_inf, c_ref, b_half, v, rows):
    # SHARPy's A frame: x aft, y right, z up -> flight-mechanics body axes (x forward, y right, z down):
    # u = -V_x, v = V_y, w = -V_z; p = -W_x, q = W_y, r = -W_z; phi = -euler_x, theta = euler_y, psi = -euler_z
    sign = np.array([-1, 1, -1, -1, 1, -1, -1, 1, -1], dtype=float)
    x = rig * sign
    scale = np.array([1 / u_inf, 1 / u_inf, 1 / u_inf, b_half / u_inf, c_ref / u_inf, b_half / u_inf, 1, 1, 1])
    mag = np.abs(x * scale)
    lon = mag[[0, 2, 4, 7]]
    lat = mag[[1, 3, 5, 6, 8]]
    total_rigid = np.linalg.norm(mag)
    flex_ratio = None
    if "eta_dot" in rows:
        eta_dot = v[rows["eta_dot"]].reshape(-1, 6)[:, :3]
        rigid_speed = np.linalg.norm(rig[:3]) + np.linalg.norm(rig[3:6]) * b_half
        flex_ratio = float(np.abs(eta_dot).max() / max(rigid_speed, 1e-300))
    wn = abs(s)
    return {"real": float(s.real), "imag": float(s.imag), "wn_rad_s": float(wn),
            "damping_ratio": float(-s.real / wn) if wn > 0 else None,
            "longitudinal_share": float(np.linalg.norm(lon) / max(total_rigid, 1e-300)),
            "lateral_share": float(np.linalg.norm(lat) / max(total_rigid, 1e-300)),
            "content_scaled": dict(zip(["u/U", "v/U", "w/U", "p b/2U", "q c/U", "r b/2U", "phi", "theta", "psi"],
                                       [float(a) for a in mag / max(mag.max(), 1e-300)])),
            "phase_deg": dict(zip(["u", "v", "w", "p", "q", "r", "phi", "theta", "psi"],
                                  [float(a) for a in np.degrees(np.angle(x / x[np.argmax(mag)]))])),
            "flexible_to_rigid_velocity": flex_ratio,
            "rigid_participation": float(np.linalg.norm(rig) / max(np.linalg.norm(v), 1e-300)),
            "rigid_vector_fm": {k: [float(a.real), float(a.imag)] for k, a in
                                zip(["u", "v", "w", "p", "q", "r", "phi", "theta", "psi"], x)},
            "_rigid_norm": float(total_rigid)}


def identify(modes):
    """Label phugoid, short period, roll, spiral and Dutch roll among the roots with rigid-body
    content (see the module docstring); candidates of the same kind are listed as well."""
    modes = [m for m in modes if m["rigid_participation"] > 1e-8 and m["wn_rad_s"] > 1e-6]
    lon = [m for m in modes if m["longitudinal_share"] > m["lateral_share"]]
    lat = [m for m in modes if m["lateral_share"] >= m["longitudinal_share"]]
    c = lambda m, *keys: max(m["content_scaled"][k] for k in keys)   # noqa: E731
    labels, candidates = {}, {}
    osc_lon = sorted([m for m in lon if m["imag"] > 1e-6], key=lambda m: m["wn_rad_s"])
    phugoid = [m for m in osc_lon if c(m, "u/U") >= c(m, "w/U", "q c/U")]
    if phugoid:
        labels["phugoid"] = phugoid[0]
    short = [m for m in osc_lon if c(m, "w/U") >= c(m, "u/U") and m is not labels.get("phugoid")]
    candidates["short_period"] = short[:4]
    if short:
        labels["short_period"] = short[0]
    osc_lat = sorted([m for m in lat if m["imag"] > 1e-6 and c(m, "r b/2U") >= c(m, "p b/2U")],
                     key=lambda m: m["wn_rad_s"])
    if osc_lat:
        labels["dutch_roll"] = osc_lat[0]
    real_lat = [m for m in lat if abs(m["imag"]) <= 1e-6]
    rolling = sorted([m for m in real_lat if c(m, "p b/2U") >= c(m, "r b/2U", "v/U")],
                     key=lambda m: -m["rigid_participation"])
    candidates["roll"] = rolling[:4]
    if rolling:
        labels["roll"] = rolling[0]
    slow = sorted([m for m in real_lat if c(m, "psi", "phi") >= c(m, "p b/2U")], key=lambda m: m["wn_rad_s"])
    if slow:
        labels["spiral"] = slow[0]
    return labels, candidates


# ---------------------------------------------------------------- inside SHARPy's venv
def run_inside(job):
    import sharpy.sharpy_main
    import sharpy.linear.assembler  # noqa: F401  (2.4 registers LinearAeroelastic on this import)
    import sharpy.rom  # noqa: F401
    import sharpy.version
    route = Path(job["route"])
    route.mkdir(parents=True, exist_ok=True)
    gen = generate_model(route, job["multiplier"], job["chordwise"], job.get("stiffness_factor", 1.0))
    name = gen["case_name"]
    fem = read_h5(route / f"{name}.fem.h5")
    aero = read_h5(route / f"{name}.aero.h5")
    data_model = neutral_model(fem, aero, gen)
    data_model["sharpy_version"] = sharpy.version.__version__ if hasattr(sharpy.version, "__version__") else "2.4"
    c = settings(gen, route, name, job["wake"], job["newmark_damp"])
    variants = job.get("variants") or []
    if variants:
        c["SHARPy"]["flow"] = c["SHARPy"]["flow"][:c["SHARPy"]["flow"].index("Modal") + 1]
    write_config(c, route / f"{name}.sharpy")
    t0 = time.perf_counter()
    data = sharpy.sharpy_main.main(["", str(route / f"{name}.sharpy")])
    wall = time.perf_counter() - t0
    trimmed = np.loadtxt(route / "output" / name / "statictrim" / "trim_values.txt")
    iterations = (route / "output" / name / "statictrim" / "trim_iterations.txt").read_text()
    alpha, gamma, thrust = trimmed
    if variants:
        b_half = float(data_model["lifting_surfaces"][0]["tip_node_position_A_m"][1])
        out = run_linear_variants(data, c, gen, b_half, variants, route)
        out.update({"sharpy_version": data_model["sharpy_version"],
                    "trim": {"alpha_deg": float(np.degrees(alpha)), "elevator_deg": float(np.degrees(gamma - alpha)),
                             "thrust_N": float(thrust)},
                    "mesh": {"n_elem_multiplier": job["multiplier"], "chordwise_panels": job["chordwise"],
                             "wake_panels": job["wake"], "newmark_damp": job["newmark_damp"]},
                    "stiffness_factor": job.get("stiffness_factor", 1.0), "flow_wall_time_s": wall,
                    "work_folder": str(route)})
        return out, data_model
    ss = data.linear.ss
    A_dense = np.asarray(ss.A.todense()) if hasattr(ss.A, "todense") else np.asarray(ss.A)
    np.savez(route / "linear_system.npz", A=A_dense, dt=ss.dt,
             names=np.array([v.name for v in ss.state_variables.vector_variables]),
             first=np.array([v.first_position for v in ss.state_variables.vector_variables]),
             size=np.array([v.size for v in ss.state_variables.vector_variables]))
    c_ref = float(gen["chord_main"])
    b_half = float(data_model["lifting_surfaces"][0]["tip_node_position_A_m"][1])
    modes, names, sizes = flight_modes(ss, float(gen["u_inf"]), c_ref, b_half)
    labels, candidates = identify(modes)
    for m in modes:
        m.pop("_rigid_norm", None)
    result = {
        "sharpy_version": data_model["sharpy_version"],
        "model": "SHARPy HALE aircraft, generator sharpy/" + GENERATOR,
        "stiffness_factor": job.get("stiffness_factor", 1.0),
        "mesh": {"n_elem_multiplier": job["multiplier"], "beam_elements": int(len(fem["beam_number"])),
                 "beam_nodes": int(len(fem["coordinates"])), "chordwise_panels": job["chordwise"],
                 "wake_panels": job["wake"], "dt_s": float(gen["dt"]), "newmark_damp": job["newmark_damp"],
                 "spanwise_panels_per_surface": [int(x) for x in
                                                 [np.sum(aero["surface_distribution"] == i) * 2
                                                  for i in range(len(aero["surface_m"]))]]},
        "flight_condition": data_model["flight_condition"],
        "trim": {"alpha_deg": float(np.degrees(alpha)), "elevator_deg": float(np.degrees(gamma - alpha)),
                 "thrust_N": float(thrust), "start": TRIM_GUESS, "quoted_by_generator": QUOTED_TRIM,
                 "tolerances_N_Nm": 1e-2, "iterations_table": iterations},
        "linear_system": {"states": int(ss.states), "state_variables": sizes, "dt_s": float(ss.dt)},
        "flight_modes": {k: v for k, v in labels.items()},
        "candidates": candidates,
        "all_low_frequency_roots": sorted(modes, key=lambda m: m["wn_rad_s"]),
        "wall_time_s": wall,
    }
    return result, data_model


# ---------------------------------------------------------------- linear variants (inside SHARPy's venv)
BEAM_STATE_NAMES = ("eta", "beta_bar", "eta_dot", "beta", "q", "q_dot")


def nodal_rows_and_vectors(ss, vecs, U=None):
    """Eigenvectors of the coupled system in the nodal layout ('eta', 'beta_bar', 'eta_dot',
    'beta' rows as in rigid_vector / describe): unchanged for a nodal beam; for a modal beam
    (states 'q', 'q_dot') the nodal displacements and velocities U q, U q_dot (U: num_dof x modes,
    the flexible DOFs then the 9 rigid ones)."""
    rows = rigid_state_rows(ss)
    if "q" not in rows:
        return rows, vecs
    n_flex = U.shape[0] - 9
    q, q_dot = U @ vecs[rows["q"]], U @ vecs[rows["q_dot"]]
    aero = np.concatenate([r for n, r in rows.items() if n not in BEAM_STATE_NAMES] or [np.zeros(0, int)])
    blocks = [vecs[aero], q[:n_flex], q[n_flex:], q_dot[:n_flex], q_dot[n_flex:]]
    sizes = [aero.size, n_flex, 9, n_flex, 9]
    first = np.concatenate([[0], np.cumsum(sizes)])
    new_rows = {"aero": np.arange(first[0], first[1])} if aero.size else {}
    for k, name in enumerate(("eta", "beta_bar", "eta_dot", "beta")):
        new_rows[name] = np.arange(first[k + 1], first[k + 2])
    return new_rows, np.vstack(blocks)


def residualise_aero(A, rows):
    """Quasi-steady reduction of the coupled discrete-time system: the aerodynamic states at their
    steady value for the current beam state, x_a = (I - A_aa)^-1 A_ab x_b; returns the beam block
    A_bb + A_ba (I - A_aa)^-1 A_ab and the beam rows renumbered."""
    beam_names = [n for n in rows if n in BEAM_STATE_NAMES]
    b = np.concatenate([rows[n] for n in beam_names])
    a = np.setdiff1d(np.arange(A.shape[0]), b)
    A_qs = A[np.ix_(b, b)] + A[np.ix_(b, a)] @ np.linalg.solve(np.eye(a.size) - A[np.ix_(a, a)], A[np.ix_(a, b)])
    new_rows, start = {}, 0
    for n in beam_names:
        new_rows[n] = np.arange(start, start + rows[n].size)
        start += rows[n].size
    return A_qs, new_rows


def roots_of(A, dt, rows, u_inf, c_ref, b_half, U=None, cutoff_rad_s=20.0):
    """Low-frequency continuous-time roots of a discrete-time system with rigid-body content,
    identified as flight_modes does; rows: the state layout (name -> indices)."""
    z, vecs = np.linalg.eig(A)
    s = np.log(z.astype(complex)) / dt
    keep = (np.abs(s.imag) < cutoff_rad_s) & (np.abs(s.real) < cutoff_rad_s) & (s.imag >= -1e-9)
    fake = type("Layout", (), {})()
    fake.state_variables = type("V", (), {})()
    fake.state_variables.vector_variables = [type("Var", (), {"name": n, "first_position": int(r[0]),
                                                              "size": int(r.size)})() for n, r in rows.items()]
    nrows, nvecs = nodal_rows_and_vectors(fake, vecs[:, keep], U)
    out = []
    for j, k in enumerate(np.flatnonzero(keep)):
        v = nvecs[:, j]
        rig = rigid_vector(v, nrows)
        if rig is None:
            continue
        out.append(describe(s[k], rig, u_inf, c_ref, b_half, v, nrows))
    labels, _ = identify(out)
    for m in out:
        m.pop("_rigid_norm", None)
    return labels, sorted(out, key=lambda m: m["wn_rad_s"])


def modal_matrices_without_loads(data, tstep):
    """Modal's M, C, K at tstep assembled again (xbeam3_asbly_dynamic, as Modal does) with the
    applied forces set to zero: xbeam adds the follower-force stiffness of tstep's applied forces
    (cbeam3_dqext; at the DynamicCoupled step they hold the aerodynamic loads mapped to the nodes
    and the thrust, FollowerForce on) to its tangent; without loads K is the material and
    geometric (internal-force) stiffness and the gyroscopic terms only."""
    import sharpy.solvers._basestructural as basestructural
    import sharpy.structure.utils.xbeamlib as xbeamlib
    from sharpy.utils import settings as settings_utils
    opts = basestructural._BaseStructural().settings_default
    settings_utils.to_custom_types(opts, basestructural._BaseStructural().settings_types, opts)
    unloaded = tstep.copy()
    unloaded.steady_applied_forces[:] = 0.0
    unloaded.unsteady_applied_forces[:] = 0.0
    M, C, K, _ = xbeamlib.xbeam3_asbly_dynamic(data.structure, unloaded, opts)
    return M, C, K


def linear_variant_settings(base, variant):
    import copy as _copy
    c = _copy.deepcopy(base)
    beam = c["linear_system_settings"]["beam_settings"]
    variant = variant.removesuffix("_eulerNED")
    if variant.endswith("_nogravity"):
        beam["gravity"] = False
        variant = variant.removesuffix("_nogravity")
    variant = variant.removesuffix("_noloadK")
    if variant.startswith("modal_"):
        beam.update({"modal_projection": True, "inout_coords": "modes",
                     "num_modes": 9 + int(variant.split("_")[1])})
    elif variant == "remove_dofs_eta":
        beam["remove_dofs"] = ["eta"]
    elif variant != "nodal":
        raise ValueError(variant)
    return c


def run_linear_variants(data, c, gen, b_half, variants, work):
    """LinearAssembler once per variant about the flow's trimmed, flying state (module docstring)."""
    import copy as _copy
    import sharpy.utils.cout_utils as cout
    from sharpy.utils import solver_interface
    cout.cout_wrap.print_file = False      # sharpy_main closed its log file at the end of the flow
    cout.cout_wrap.print_screen = False
    tstep = data.structure.timestep_info[-1]
    saved = {k: _copy.deepcopy(v) for k, v in tstep.modal.items()}
    np.savez(Path(work) / "modal_at_trim.npz",
             **{k: np.asarray(v) for k, v in saved.items() if isinstance(v, np.ndarray)},
             pos=np.asarray(tstep.pos), psi=np.asarray(tstep.psi), quat=np.asarray(tstep.quat),
             for_vel=np.asarray(tstep.for_vel), vdof=np.asarray(data.structure.vdof),
             pos_ini=np.asarray(data.structure.ini_info.pos),
             steady_applied_forces=np.asarray(tstep.steady_applied_forces))
    u_inf, c_ref = float(gen["u_inf"]), float(gen["chord_main"])
    out = {"modal_at_trim_rad_s": [float(abs(w)) for w in np.asarray(saved.get("freq_natural", []))]}
    unloaded = None
    if any(v.endswith("_noloadK") for v in variants):
        unloaded = modal_matrices_without_loads(data, tstep)
        np.savez(Path(work) / "modal_without_loads.npz", M=unloaded[0], C=unloaded[1], K=unloaded[2])
    for variant in variants:
        t0 = time.perf_counter()
        for k, v in saved.items():
            tstep.modal[k] = _copy.deepcopy(v)
        if variant.endswith("_noloadK"):
            tstep.modal["K"] = np.array(unloaded[2], order="F")
        import sharpy.utils.algebra as algebra
        deuler_dt = algebra.deuler_dt
        if variant.endswith("_eulerNED"):
            # the Euler-angle propagation of the linear rigid-body equations (FlexDynamic's
            # Theta_dot = T(Theta) w_A) with algebra.deuler_dt_NED, the inverse of the map
            # w_A(Theta_dot) of algebra.euler2rot (which the gravity and projection terms use);
            # algebra.deuler_dt has the opposite sign on its tan(theta) and sin(phi) couplings
            algebra.deuler_dt = algebra.deuler_dt_NED
        entry = {}
        try:
            solver = solver_interface.initialise_solver("LinearAssembler")
            solver.initialise(data, custom_settings=linear_variant_settings(c["LinearAssembler"], variant))
            data = solver.run()
            ss = data.linear.ss
            A = np.asarray(ss.A.todense()) if hasattr(ss.A, "todense") else np.asarray(ss.A)
            rows = rigid_state_rows(ss)
            beam_sys = data.linear.linear_system.beam.sys
            U = np.asarray(beam_sys.U) if "q" in rows else None
            labels, found = roots_of(A, ss.dt, rows, u_inf, c_ref, b_half, U)
            A_qs, rows_qs = residualise_aero(A, rows)
            labels_qs, found_qs = roots_of(A_qs, ss.dt, rows_qs, u_inf, c_ref, b_half, U)
            entry = {"states": int(ss.states), "state_variables": {n: int(r.size) for n, r in rows.items()},
                     "flight_modes": labels, "all_low_frequency_roots": found,
                     "quasi_steady": {"states": int(A_qs.shape[0]), "flight_modes": labels_qs,
                                      "all_low_frequency_roots": found_qs}}
            if U is not None:
                entry["elastic_modes_rad_s"] = [float(w) for w in np.asarray(beam_sys.freq_natural).real[9:]]
            if variant == "nodal":
                np.savez(Path(work) / "beam_matrices_nodal.npz", Mstr=beam_sys.Mstr, Cstr=beam_sys.Cstr,
                         Kstr=beam_sys.Kstr,
                         **{k: getattr(data.linear.linear_system, k) for k in ("Kss", "Krs", "Csr", "Crs", "Crr")
                            if isinstance(getattr(data.linear.linear_system, k, None), np.ndarray)})
        except Exception as exc:   # noqa: BLE001  (a SHARPy option that fails is a result)
            import traceback
            entry = {"error": f"{type(exc).__name__}: {exc}", "traceback": traceback.format_exc()[-3000:]}
        algebra.deuler_dt = deuler_dt
        entry["wall_time_s"] = time.perf_counter() - t0
        out[variant] = entry
        Path(work, "linear_variants_partial.json").write_text(json.dumps(out, indent=1))
        print(f"variant {variant} done in {entry['wall_time_s']:.0f} s", flush=True)
    return out


def euler_kinematics_check(euler=(0.02, np.deg2rad(4.33), 0.03), h=1e-7):
    """(inside SHARPy's venv) SHARPy's linear Euler-angle propagation against its own rotation
    matrix: algebra.euler2rot(Theta) maps A-frame components to G (the gravity and projection
    terms of LinearBeam use it so), so the angular velocity in A of an Euler-angle rate is
    w_A = E(Theta) Theta_dot with skew(E[:, k]) = C^T dC/dTheta_k (central differences); the
    propagation Theta_dot = T w_A needs T = E^-1. Returns E^-1 and SHARPy's algebra.deuler_dt and
    algebra.deuler_dt_NED at Theta."""
    import sharpy.utils.algebra as algebra
    e = np.asarray(euler, float)
    C = algebra.euler2rot(e)
    E = np.zeros((3, 3))
    for k in range(3):
        dC = (algebra.euler2rot(e + h * np.eye(3)[k]) - algebra.euler2rot(e - h * np.eye(3)[k])) / (2 * h)
        W = C.T @ dC
        E[:, k] = [W[2, 1], W[0, 2], W[1, 0]]
    return {"euler_rad": e.tolist(), "inverse_of_euler2rot_rate_map": np.linalg.inv(E).tolist(),
            "deuler_dt": algebra.deuler_dt(e).tolist(), "deuler_dt_NED": algebra.deuler_dt_NED(e).tolist()}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--multiplier", type=int, default=1, help="SHARPy's n_elem_multiplier (its test: 1)")
    ap.add_argument("--chordwise", type=int, default=4, help="chordwise panels (its test: 4)")
    ap.add_argument("--wake", type=int, default=20, help="wake panels (its test: 20)")
    ap.add_argument("--stiffness-factor", type=float, default=1.0,
                    help="multiply every stiffness (e.g. 1e4: the rigid limit)")
    ap.add_argument("--newmark-damp", type=float, default=5e-3, help="Newmark damping of the linear beam")
    ap.add_argument("--out", default=str(HERE / "results"))
    ap.add_argument("--data", default=str(HERE / "data"))
    ap.add_argument("--work", default=None, help="work folder (default: a temporary one)")
    ap.add_argument("--modal-projection", type=int, nargs="+", default=None, metavar="K",
                    help="linear variants on 9 rigid + K elastic modes (module docstring); 0: frozen shape")
    ap.add_argument("--remove-dofs", choices=["eta"], default=None,
                    help="also the linear variant with LinearBeam remove_dofs ['eta']")
    ap.add_argument("--nodal-variant", action="store_true",
                    help="with the variants, also the nodal default again (its roots beside them)")
    ap.add_argument("--no-load-stiffness", action="store_true",
                    help="the variants (nodal, modal) again with Modal's K assembled without the applied "
                         "(aerodynamic, thrust) forces' follower stiffness")
    ap.add_argument("--no-gravity", action="store_true",
                    help="the variants again with LinearBeam gravity off (no linearised weight terms)")
    ap.add_argument("--also-no-gravity", action="store_true",
                    help="the variants both with and without LinearBeam gravity")
    ap.add_argument("--also-euler-ned", action="store_true",
                    help="the variants also with the linear Euler-angle propagation of algebra.deuler_dt_NED "
                         "(consistent with algebra.euler2rot) instead of algebra.deuler_dt")
    ap.add_argument("--tag", default="", help="suffix of the variants' result file")
    ap.add_argument("--check-euler", action="store_true",
                    help="(run with SHARPy's interpreter) print its Euler-angle propagation beside the "
                         "inverse of its rotation matrix's rate map (euler_kinematics_check) and stop")
    ap.add_argument("--inside", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.check_euler:
        for k, v in euler_kinematics_check().items():
            print(k, np.round(np.asarray(v), 5).tolist())
        return
    if args.inside:
        job = json.loads(Path(args.inside).read_text())
        result, data_model = run_inside(job)
        Path(job["result_path"]).write_text(json.dumps(result, indent=1))
        Path(job["data_path"]).write_text(json.dumps(data_model, indent=1))
        print("RESULT written")
        return
    import tempfile
    work = Path(args.work or tempfile.mkdtemp(prefix="hale_aircraft_"))
    work.mkdir(parents=True, exist_ok=True)
    suffix = "" if (args.multiplier, args.chordwise, args.wake) == (1, 4, 20) else \
        f"_x{args.multiplier}_M{args.chordwise}_w{args.wake}"
    if args.stiffness_factor != 1.0:
        suffix += f"_stiffness{args.stiffness_factor:g}"
    variants = ([f"modal_{k}" for k in args.modal_projection or []]
                + (["nodal"] if args.nodal_variant else [])
                + (["remove_dofs_eta"] if args.remove_dofs else []))
    if args.no_load_stiffness:
        variants = [v + "_noloadK" for v in variants if v != "remove_dofs_eta"]
    if args.no_gravity:
        variants = [v + "_nogravity" for v in variants if v != "remove_dofs_eta"]
    if args.also_euler_ned:
        variants = variants + [v + "_eulerNED" for v in variants if v != "remove_dofs_eta"]
    if args.also_no_gravity:
        variants = variants + [v + "_nogravity" for v in variants if v != "remove_dofs_eta"]
    if variants:
        suffix += "_linear_variants" + args.tag
    out = Path(args.out) / f"hale_aircraft{suffix}.json"
    data_path = Path(args.data) / "hale_aircraft.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    data_path.parent.mkdir(parents=True, exist_ok=True)
    job = {"route": str(work / "hale"), "multiplier": args.multiplier, "chordwise": args.chordwise,
           "wake": args.wake, "newmark_damp": args.newmark_damp, "stiffness_factor": args.stiffness_factor,
           "result_path": str(out),
           "data_path": str(data_path if not suffix else work / "hale_aircraft_data.json"),
           "variants": variants}
    (work / "job.json").write_text(json.dumps(job))
    python = SHARPY_VENV / "bin" / "python"
    if not python.exists():
        raise SystemExit(f"no SHARPy venv at {SHARPY_VENV}: run benchmarks/peers/install_sharpy.sh")
    t0 = time.perf_counter()
    proc = subprocess.run([str(python), str(Path(__file__).resolve()), "--inside", str(work / "job.json")],
                          capture_output=True, text=True, cwd=str(work))
    wall = time.perf_counter() - t0
    if proc.returncode != 0 or "RESULT written" not in proc.stdout:
        raise SystemExit(f"SHARPy failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n{proc.stderr[-4000:]}")
    result = json.loads(out.read_text())
    result["wall_time_total_s"] = wall
    out.write_text(json.dumps(result, indent=1))
    if variants:
        for v in variants:
            r = result[v]
            if "error" in r:
                print(f"{v}: {r['error']}")
                continue
            for tag, part in (("", r), (" qs", r["quasi_steady"])):
                fm = part["flight_modes"]
                print(f"{v}{tag}: " + ", ".join(f"{k} {m['real']:+.4f}{m['imag']:+.4f}j" for k, m in fm.items()))
        print(f"wrote {out}")
        return
    t = result["trim"]
    print(f"trim: alpha {t['alpha_deg']:.3f} deg, elevator {t['elevator_deg']:.3f} deg, thrust {t['thrust_N']:.3f} N"
          f" (generator: 4.31 / -2.08 / 6.16); SHARPy {result['wall_time_s']:.1f} s")
    for label, m in result["flight_modes"].items():
        for mm in (m if isinstance(m, list) else [m]):
            print(f"{label:>14}: {mm['real']:+.4f} {mm['imag']:+.4f}j rad/s  (wn {mm['wn_rad_s']:.4f}, "
                  f"zeta {mm['damping_ratio']:.4f}, lon {mm['longitudinal_share']:.2f})")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
