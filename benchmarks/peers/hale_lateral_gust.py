"""SHARPy's flexible HALE aircraft in a lateral 1-cos gust, both codes nonlinear, from the same
trim: an independent time-domain check of the flexible aircraft's lateral-directional dynamics.

    SHARPY_VENV=/work/sharpy-venv python benchmarks/peers/hale_lateral_gust.py --side sharpy [--work DIR]
    PYTHONPATH=$PWD python benchmarks/peers/hale_lateral_gust.py --side project
    PYTHONPATH=$PWD python benchmarks/peers/hale_lateral_gust.py --compare

The gust (GUST below): velocity along +y_G (the inertial lateral axis, the right wing's direction at
trim), 1-cos in the distance flown into it, amplitude 0.2 m/s (peak sideslip 1.1 deg at 10 m/s),
length 20 m (2 s), its front 1 m ahead of the wing root's beam-axis node (0.7 m ahead of the
leading edge) at t = 0, frozen in the air; 20 s of response, dt = 0.025 s = c / (M U) (SHARPy's).

The same field in both codes:
- SHARPy: DynamicCoupled (NonLinearDynamicCoupledStep + StepUvlm) from its StaticTrim, the recipe
  of hale_aircraft.py (its settings, imported), with StepUvlm's velocity field 'GustVelocityField':
  u_inf 0 (free flight: the aircraft flies at -U x_G through still air), 'relative_motion' off
  (the gust is frozen in G), gust_shape '1-cos' with gust_component 1 (+y_G), gust_length
  L = 2 H = 20 m, gust_intensity 0.2 m/s, offset 1 m. SHARPy 2.4 (generators/gustvelocityfield.py)
  evaluates the profile at x = zeta_x + offset + for_pos_x, zeta the lattice point relative to the
  A-frame origin (node 0, the wing root on its beam axis) in G, for_pos that origin's position in
  G (-U t, integrated by the structural solver); the profile is (1 - cos(2 pi x / L)) u_de / 2 for
  -L <= x <= 0. So the front (x = 0) sits at offset ahead of node 0 at t = 0 and sweeps aft over
  the aircraft at U, the peak L / 2 behind it.
- this project: flight_response's gust table, type 'one_minus_cosine', direction 'lateral' (+y_G),
  amplitude 0.2 m/s, gradient_length H = L / 2 = 10 m, x_start = -offset = -1 m (the front's
  position along the flow direction, measured from the model frame's origin, which is the wing
  root's beam-axis node, as SHARPy's A origin; the flow runs along +x of the model frame at trim,
  as SHARPy's x_G), convected with the flow: v = U/2 (1 - cos(pi d / H)), d the distance the front
  has travelled past a point. Nonlinear (Exudyn integration of the free-flying aircraft with the
  unsteady lattice) and the linearised system about the same trim (its response beside).

Both at SHARPy's mesh (`[analyses.flight_modes] elements = 6`: 33 nodes, 4 chordwise panels, the
5 m wake). Outputs compared (flight-mechanics body axes: x forward, y right, z down; SHARPy's A
frame x aft, y right, z up turned as hale_aircraft.describe does): roll rate p, yaw rate r, lateral
velocity v of the body node (the wing root) in body axes, bank angle phi (from the earth:
with_earth_bank), and the antisymmetric
wing-tip deflection (z_right - z_left) / 2 along the body's z up (its symmetric part carries any
longitudinal transient from trim; the lateral quantities are zero by symmetry without the gust).

--compare also sets the loads of a uniform lateral gust on the rigid aircraft's independent steady
lattice beside each other with the gust in the boundary condition and the Kutta-Joukowski forces
(a sideslip) and in the boundary condition alone (a gust input without the in-plane velocity):
uniform_gust_loads.

Writes results/hale_lateral_gust_sharpy.json, results/hale_lateral_gust_project.json and, with
--compare, results/hale_lateral_gust.json (differences, fitted roots) and
results/hale_lateral_gust.png.
"""
import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path[:0] = [str(HERE), str(ROOT)]
import hale_aircraft as sharpy_side  # noqa: E402

RESULTS = HERE / "results"
SHARPY_VENV = Path(os.environ.get("SHARPY_VENV", Path.home() / ".venvs" / "sharpy")).expanduser()
#: the gust and the run, both codes (see the module docstring)
GUST = {"amplitude_m_s": 0.2, "length_m": 20.0, "front_ahead_of_root_m": 1.0}
T_END, DT = 20.0, 0.025
RIGHT_TIP_NODE, LEFT_TIP_NODE = 8, 16   # SHARPy's node numbers (benchmarks/peers/data/hale_aircraft.json)


# ---------------------------------------------------------------- SHARPy (inside its venv)
def sharpy_settings(gen, route, name, n_steps):
    """hale_aircraft.py's settings with its DynamicCoupled run for n_steps in the lateral gust."""
    c = sharpy_side.settings(gen, route, name, 20, 5e-3)
    c["SHARPy"]["flow"] = ["BeamLoader", "AerogridLoader", "StaticTrim", "DynamicCoupled"]
    dyn = c["DynamicCoupled"]
    dyn["n_time_steps"] = n_steps
    # the unsteady (d Gamma / dt) force is on in SHARPy's own HALE gust simulation (its generator);
    # hale_aircraft.py turns it off for its single step before the linearisation
    dyn["include_unsteady_force_contribution"] = "on"
    dyn["structural_solver_settings"]["num_steps"] = n_steps
    uvlm = dyn["aero_solver_settings"]
    uvlm["n_time_steps"] = n_steps
    uvlm["velocity_field_generator"] = "GustVelocityField"
    uvlm["velocity_field_input"] = {
        "u_inf": 0.0, "u_inf_direction": [1.0, 0.0, 0.0], "relative_motion": "off",
        "offset": GUST["front_ahead_of_root_m"], "gust_shape": "1-cos",
        "gust_parameters": {"gust_length": GUST["length_m"], "gust_intensity": GUST["amplitude_m_s"],
                            "gust_component": 1}}
    dyn["postprocessors"] = ["WriteVariablesTime"]
    dyn["postprocessors_settings"] = {"WriteVariablesTime": {
        "FoR_variables": ["for_pos", "for_vel", "quat"], "FoR_number": [0],
        "structure_variables": ["pos"], "structure_nodes": [RIGHT_TIP_NODE, LEFT_TIP_NODE]}}
    for k in ("Modal", "LinearAssembler", "AsymptoticStability"):
        c.pop(k, None)
    return c


def quat_to_C_GA(q):
    """SHARPy's quaternion (w, x, y, z) of the A frame -> rotation matrix C_GA (A components to G)."""
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def sharpy_histories(for_vel, quat, pos_right, pos_left, alpha):
    """Flight-mechanics body-axis histories from SHARPy's A-frame states: for_vel (n, 6: V, W in A
    components), quat (n, 4), tip positions in A (n, 3 each); alpha the trim angle of attack (the A
    frame's pitch in G at trim). Bank angle phi: the rotation of A about its own x from its trim
    attitude, from C_A0A = C_GA0^T C_GA (Tait-Bryan z-y-x in flight axes, x forward)."""
    sign_v = np.array([-1.0, 1.0, -1.0])       # A (x aft, y right, z up) -> body (x fwd, y right, z down)
    V = for_vel[:, :3] * sign_v
    W = for_vel[:, 3:6] * sign_v
    C0 = quat_to_C_GA(quat[0])
    phi, theta, psi = [], [], []
    for q in quat:
        C = C0.T @ quat_to_C_GA(q)              # A at t in A at trim
        D = np.diag(sign_v) @ C @ np.diag(sign_v)   # in flight axes
        # D = C_b0 b (body components -> trim-body components) = Rz(psi) Ry(theta) Rx(phi)
        theta.append(-np.arcsin(np.clip(D[2, 0], -1, 1)))
        phi.append(np.arctan2(D[2, 1], D[2, 2]))
        psi.append(np.arctan2(D[1, 0], D[0, 0]))
    tip = 0.5 * (pos_right[:, 2] - pos_left[:, 2])
    return {"v": V[:, 1], "p": W[:, 0], "r": W[:, 2], "phi": np.array(phi), "psi": np.array(psi),
            "theta_change": np.array(theta), "u": V[:, 0], "w": V[:, 2], "q": W[:, 1],
            "tip_antisymmetric": tip - tip[0]}


def read_wvt(folder, name):
    """A WriteVariablesTime file: rows (time step, values...)."""
    a = np.loadtxt(folder / name, ndmin=2)
    return a[:, 0].astype(int), a[:, 1:]


def run_inside(job):
    import sharpy.sharpy_main
    route = Path(job["route"])
    route.mkdir(parents=True, exist_ok=True)
    gen = sharpy_side.generate_model(route, 1, 4)
    name = gen["case_name"]
    c = sharpy_settings(gen, route, name, job["n_steps"])
    sharpy_side.write_config(c, route / f"{name}.sharpy")
    t0 = time.perf_counter()
    sharpy.sharpy_main.main(["", str(route / f"{name}.sharpy")])
    wall = time.perf_counter() - t0
    return collect(route, name, gen, wall, job["n_steps"])


def collect(route, name, gen, wall, n_steps):
    """The histories from WriteVariablesTime's files (also of a run still going or cut short)."""
    out = route / "output" / name
    alpha, gamma, thrust = np.loadtxt(out / "statictrim" / "trim_values.txt")
    folder = out / "WriteVariablesTime"
    steps, for_vel = read_wvt(folder, "FoR_00_for_vel.dat")
    _, quat = read_wvt(folder, "FoR_00_quat.dat")
    _, for_pos = read_wvt(folder, "FoR_00_for_pos.dat")
    _, pr = read_wvt(folder, f"struct_pos_node{RIGHT_TIP_NODE}.dat")
    _, pl = read_wvt(folder, f"struct_pos_node{LEFT_TIP_NODE}.dat")
    n = min(len(for_vel), len(quat), len(pr), len(pl), len(for_pos))
    h = sharpy_histories(for_vel[:n], quat[:n], pr[:n], pl[:n], alpha)
    dt = float(gen["dt"])
    return {
        "code": "SHARPy 2.4, DynamicCoupled (NonLinearDynamicCoupledStep + StepUvlm) from StaticTrim",
        "trim": {"alpha_deg": float(np.degrees(alpha)), "elevator_deg": float(np.degrees(gamma - alpha)),
                 "thrust_N": float(thrust)},
        "gust": GUST, "dt_s": dt, "n_steps_requested": int(n_steps), "n_steps_written": int(n),
        "t": (steps[:n] * dt).tolist(),
        "histories": {k: np.asarray(v).tolist() for k, v in h.items()},
        "for_pos_G": for_pos[:n, :3].tolist(),
        "wall_time_s": wall,
        "settings_note": "hale_aircraft.settings (20 wake panels, Newmark damping 5e-3) with DynamicCoupled "
                         "for n_steps, include_unsteady_force_contribution on, GustVelocityField",
    }


def project_outputs(ff, C_A0_G):
    """Output functions name -> f(model) of the body-axis lateral quantities (flight axes: x
    forward, y right, z down) and the antisymmetric tip deflection. The body frame A(t) is the
    body node's frame turned from its reference (A at reference = the model frame G: x aft, y right,
    z up, SHARPy's A at trim); C_A0_G: A at the trim state (in G), from which the bank angle is
    measured. Velocities relative to the ambient air (the model flies at rest in the air moving at
    the trim flow velocity; the gust excluded, as SHARPy's for_vel is relative to still air)."""
    import exudyn as exu
    OVT, CFG = exu.OutputVariableType, exu.ConfigurationType
    mbs, body = ff.model.mbs, ff.model.body_node
    right = ff.model.members["right_wing_tip"].nodes[-1]
    left = ff.model.members["left_wing_tip"].nodes[-1]
    C_ref = np.asarray(mbs.GetNodeOutput(body, OVT.RotationMatrix, CFG.Reference)).reshape(3, 3)
    flip = np.array([-1.0, 1.0, -1.0])          # A (x aft, y right, z up) -> flight axes

    def frame(model):
        return np.asarray(model.mbs.GetNodeOutput(body, OVT.RotationMatrix)).reshape(3, 3) @ C_ref.T

    def velocity_A(model):
        V = np.asarray(model.mbs.GetNodeOutput(body, OVT.Velocity)) - np.asarray(ff.coupling.flow.velocity_G, float)
        return frame(model).T @ V

    def omega_A(model):
        return frame(model).T @ np.asarray(model.mbs.GetNodeOutput(body, OVT.AngularVelocity))

    def angles(model):
        D = np.diag(flip) @ (C_A0_G.T @ frame(model)) @ np.diag(flip)
        return (np.arctan2(D[2, 1], D[2, 2]), -np.arcsin(np.clip(D[2, 0], -1, 1)), np.arctan2(D[1, 0], D[0, 0]))

    def tip(model):
        r0 = np.asarray(model.mbs.GetNodeOutput(body, OVT.Position))
        zr = frame(model).T @ (np.asarray(model.mbs.GetNodeOutput(right, OVT.Position)) - r0)
        zl = frame(model).T @ (np.asarray(model.mbs.GetNodeOutput(left, OVT.Position)) - r0)
        return 0.5 * float(zr[2] - zl[2])

    return {"v": lambda m: float(velocity_A(m)[1]), "p": lambda m: float(-omega_A(m)[0]),
            "r": lambda m: float(-omega_A(m)[2]), "phi": lambda m: float(angles(m)[0]),
            "psi": lambda m: float(angles(m)[2]), "u": lambda m: float(-velocity_A(m)[0]),
            "w": lambda m: float(-velocity_A(m)[2]), "q": lambda m: float(omega_A(m)[1]),
            "theta_change": lambda m: float(angles(m)[1]), "tip_antisymmetric": tip}


def side_project(args):
    """flight_response's path (mbs_wing.analyses.flight_response._one_run) at SHARPy's mesh
    (elements = 6, as [analyses.flight_modes]), with the body-axis outputs of project_outputs."""
    from dataclasses import replace
    import exudyn as exu
    from mbs_wing.pipeline import load_case
    from mbs_wing.physics.response import ResponseInputs, flight_response
    from mbs_wing.analyses.gust_response import gust_field
    t0 = time.perf_counter()
    case = load_case(ROOT / "cases" / "hale_aircraft.toml")
    flight = case.flight_spec()
    elements = case.analyses["flight_modes"]["elements"]
    ff = case.free_flight(flight.conditions[0], None, "vlm", elements=elements)
    trim_settings = replace(flight.trim, initial=dict(flight.trim.initial))
    trim = ff.trim(trim_settings)
    trim_settings.initial.update(trim.values())
    mbs, body = ff.model.mbs, ff.model.body_node
    OVT = exu.OutputVariableType
    C_A0 = np.asarray(mbs.GetNodeOutput(body, OVT.RotationMatrix)).reshape(3, 3) @ \
        np.asarray(mbs.GetNodeOutput(body, OVT.RotationMatrix, exu.ConfigurationType.Reference)).reshape(3, 3).T
    e = np.asarray(ff.coupling.flow.velocity_G, float)
    e = e / np.linalg.norm(e)
    r_body = np.asarray(mbs.GetNodeOutput(body, OVT.Position))
    # SHARPy's front: `offset` ahead of its A origin (the body node) along the flow at t = 0
    x_start = float(r_body @ e) - GUST["front_ahead_of_root_m"]
    table = {"type": "one_minus_cosine", "direction": "lateral", "x_start": x_start}
    field, _ = gust_field(ff.coupling, table, GUST["amplitude_m_s"], GUST["length_m"] / 2,
                          direction=np.array([0.0, 1.0, 0.0]))
    outputs = project_outputs(ff, C_A0)
    t_setup = time.perf_counter() - t0
    r = flight_response(ff, trim_settings, ResponseInputs(gust=field, n_chord=4), args.t_end, DT,
                        outputs=outputs, relative_tolerance=1e-7)
    hist = lambda d: {k: (np.asarray(d[k]) - r.static[k]).tolist() for k in outputs}   # noqa: E731
    res = {"code": "mbs-wing flight_response path, VLM (unsteady lattice), elements = %d" % elements,
           "trim": {"alpha_deg": float(np.degrees(r.trim.alpha)), "thrust_N": float(r.trim.thrust),
                    **{f"{k}_deg": float(np.degrees(v)) for k, v in r.trim.controls.items()}},
           "gust": {**GUST, "x_start_m": x_start, "flow_direction_G": e.tolist()},
           "dt_s": DT, "static": r.static,
           "nonlinear": {"t": np.asarray(r.t_nonlinear).tolist(), "histories": hist(r.nonlinear)},
           "linear": {"t": np.asarray(r.t_linear).tolist(), "histories": hist(r.linear)},
           "aero_states": int(r.aero_states["count"]),
           "wall_time_s": {"setup_and_trim": t_setup, "nonlinear": r.wall_time_nonlinear,
                           "linear": r.wall_time_linear, "total": time.perf_counter() - t0}}
    out = RESULTS / ("hale_lateral_gust_project.json" if args.t_end == T_END else
                     f"hale_lateral_gust_project_t{args.t_end:g}.json")
    out.write_text(json.dumps(res))
    print(f"wrote {out} ({res['wall_time_s']['total']:.0f} s)")


#: compared histories, their units and plot scale
QUANTITIES = {"p": ("roll rate p", "rad/s"), "r": ("yaw rate r", "rad/s"), "v": ("lateral velocity v", "m/s"),
              "phi": ("bank angle phi", "rad"), "tip_antisymmetric": ("antisymmetric tip deflection", "m")}
#: the free response is fitted from here: the gust has left the tail (front at -1 m, 20 m long, tail
#: 10.5 m aft: 3.2 s) and the roll subsidence (-3 rad/s) has decayed by e^-4
FIT_START_S = 4.5


def fit_roots(t, signals, guess, fixed=False):
    """Least squares of the free response: every signal y_k(t) = Re(c_k e^{lambda_d t}) + a_k
    e^{lambda_s t} (Dutch roll lambda_d = sigma + i omega, spiral lambda_s real; c_k complex, a_k
    real, per signal, by linear least squares for given roots), the signals scaled by their largest
    value. guess: (sigma, omega, lambda_s). fixed: only the amplitudes (the residual of those roots).
    Returns (sigma, omega, lambda_s), relative RMS residual."""
    from scipy.optimize import least_squares
    tt = t - t[0]
    Y = [y / np.max(np.abs(y)) for y in signals]

    def residual(x):
        sig, om, ls = x
        basis = np.column_stack([np.exp(sig * tt) * np.cos(om * tt), np.exp(sig * tt) * np.sin(om * tt),
                                 np.exp(ls * tt)])
        return np.concatenate([y - basis @ np.linalg.lstsq(basis, y, rcond=None)[0] for y in Y])

    x = np.asarray(guess, float) if fixed else least_squares(residual, guess, x_scale=[0.1, 0.1, 0.1]).x
    norm = np.sqrt(np.mean(np.concatenate(Y) ** 2))
    return [float(a) for a in x], float(np.sqrt(np.mean(residual(x) ** 2)) / norm)


def _rot(axis, a):
    c, s_ = np.cos(a), np.sin(a)
    i, j = [(1, 2), (0, 2), (0, 1)][axis]
    R = np.eye(3)
    R[i, i] = R[j, j] = c
    R[i, j], R[j, i] = (-s_, s_) if axis != 1 else (s_, -s_)
    return R


def earth_angles(phi, theta, psi, alpha_deg):
    """Bank, pitch change and heading (flight axes, Tait-Bryan z-y-x) relative to the earth (level,
    gravity along z) from the body-relative angles of the histories (the rotation from the trim
    attitude, Rz(psi) Ry(theta) Rx(phi)) and the trim pitch attitude alpha (level flight): the
    attitude is Ry(alpha) Rz(psi) Ry(theta) Rx(phi). Without this a heading change about the earth
    vertical reads as a bank angle psi sin(alpha) in the trim body axes."""
    a = np.radians(alpha_deg)
    out = []
    for f, t, p in zip(phi, theta, psi):
        D = _rot(1, a) @ _rot(2, p) @ _rot(1, t) @ _rot(0, f)
        out.append((np.arctan2(D[2, 1], D[2, 2]), -np.arcsin(np.clip(D[2, 0], -1, 1)) - a, np.arctan2(D[1, 0], D[0, 0])))
    return np.array(out).T


def with_earth_bank(histories, alpha_deg):
    """histories with phi the earth-referenced bank angle (earth_angles); the trim-body one kept as phi_body."""
    h = dict(histories)
    h["phi_body"] = h["phi"]
    h["phi"], _, h["heading"] = [list(x) for x in earth_angles(h["phi"], h["theta_change"], h["psi"], alpha_deg)]
    return h


def first_lobe_peak(y):
    """Index of the extremum of the first lobe of y (from where |y| first exceeds 5 % of its
    largest value to its next sign change): the peaks of the two codes compared lobe by lobe."""
    y = np.asarray(y)
    i0 = int(np.argmax(np.abs(y) > 0.05 * np.max(np.abs(y))))
    sign = np.sign(y[i0])
    after = np.flatnonzero(sign * y[i0:] < 0)
    i1 = i0 + (int(after[0]) if after.size else y.size - i0)
    return i0 + int(np.argmax(sign * y[i0:i1]))


def uniform_gust_loads(alpha_deg=3.976, elevator_deg=-1.5, speed=10.0, rho=1.225, v_gust=GUST["amplitude_m_s"]):
    """Quasi-steady loads of a uniform lateral gust v_gust (m/s along +y_G) on the rigid aircraft's
    steady lattice built independently from the neutral model file (tests/independent_rigid_aircraft,
    the aero package's SteadyVLM, 5 m wake along the trim flow; the rigid trim of
    hale_rigid_model.py): 'full', the gust in the boundary condition and in the Kutta-Joukowski
    forces of the loaded lattice (a uniform air velocity: the same as a sideslip of -v_gust / U);
    'normalwash_only', the gust in the boundary condition alone (the circulation it changes, the
    bound segments' velocity without it). Force and moment changes about the centre of mass in G
    (x aft, y right, z up)."""
    sys.path.insert(0, str(ROOT / "tests"))
    from independent_rigid_aircraft import lattice_from_model, rigid_mass_properties
    from aero.vlm_steady import SteadyVLM
    model = json.loads((HERE / "data" / "hale_aircraft.json").read_text())
    _, r_cm, _ = rigid_mass_properties(model)
    a = np.radians(alpha_deg)
    V0 = speed * np.array([np.cos(a), 0.0, np.sin(a)])
    lattice = lattice_from_model(model, np.radians(elevator_deg))
    op = SteadyVLM(lattice, V0, wake_length=5.0)
    seg = op.segments

    def loads(v_boundary, v_segments):
        w = np.einsum("pi,pi->p", np.broadcast_to(v_boundary, lattice.colloc_G.shape), op.normals_G)
        g = op.circulation(w)
        f = rho * seg.net_gamma(g)[:, None] * np.cross(v_segments + op.induced_velocity_at_segments(g), seg.dl_G)
        return f.sum(0), np.cross(seg.mid_G - r_cm, f).sum(0)

    F0, M0 = loads(V0, V0)
    gust = np.array([0.0, v_gust, 0.0])
    out = {}
    for name, (vb, vs) in {"full": (V0 + gust, V0 + gust), "normalwash_only": (V0 + gust, V0)}.items():
        F, M = loads(vb, vs)
        out[name] = {"dF_G_N": (F - F0).tolist(), "dM_G_Nm": (M - M0).tolist()}
    out["normalwash_only_over_full_minus_1"] = {
        "side_force": out["normalwash_only"]["dF_G_N"][1] / out["full"]["dF_G_N"][1] - 1.0,
        "rolling_moment": out["normalwash_only"]["dM_G_Nm"][0] / out["full"]["dM_G_Nm"][0] - 1.0,
        "yawing_moment": out["normalwash_only"]["dM_G_Nm"][2] / out["full"]["dM_G_Nm"][2] - 1.0}
    out["conditions"] = {"alpha_deg": alpha_deg, "elevator_deg": elevator_deg, "speed_m_s": speed, "v_gust_m_s": v_gust}
    return out


def compare(args):
    S = json.loads((RESULTS / "hale_lateral_gust_sharpy.json").read_text())
    P = json.loads((RESULTS / "hale_lateral_gust_project.json").read_text())
    S["histories"] = with_earth_bank(S["histories"], S["trim"]["alpha_deg"])
    for side in ("nonlinear", "linear"):
        P[side]["histories"] = with_earth_bank(P[side]["histories"], P["trim"]["alpha_deg"])
    roots = {"sharpy_linear": json.loads((RESULTS / "hale_aircraft.json").read_text())["flight_modes"],
             "project_linear": json.loads((RESULTS / "hale_project.json").read_text())["variants"]["sharpy_mesh"]
             ["flight_modes"]}
    # SHARPy writes each solved step n at t = n dt; the trim state (t = 0) has no lateral motion
    t = np.concatenate([[0.0], np.asarray(S["t"])])
    series = {"sharpy_nonlinear": {k: np.concatenate([[0.0], S["histories"][k]]) for k in QUANTITIES}}
    t = t[t <= min(t[-1], P["nonlinear"]["t"][-1]) + 1e-9]
    for name, d in (("project_nonlinear", P["nonlinear"]), ("project_linear", P["linear"])):
        series[name] = {k: np.interp(t, d["t"], d["histories"][k]) for k in QUANTITIES}
    series["sharpy_nonlinear"] = {k: v[:t.size] for k, v in series["sharpy_nonlinear"].items()}
    out = {"gust": GUST, "t_end_s": float(t[-1]), "steps_compared": int(t.size - 1), "peaks": {}, "differences": {},
           "fits": {}, "roots_fitted_with_fixed_roots": {}}
    ref = series["sharpy_nonlinear"]
    out["first_lobe_peaks"] = {}
    for name, ser in series.items():
        out["peaks"][name], out["first_lobe_peaks"][name] = {}, {}
        for k, y in ser.items():
            i = int(np.argmax(np.abs(y)))
            out["peaks"][name][k] = {"value": float(y[i]), "time_s": float(t[i])}
            j = first_lobe_peak(y)
            out["first_lobe_peaks"][name][k] = {"value": float(y[j]), "time_s": float(t[j])}
    for a, b in (("project_nonlinear", "sharpy_nonlinear"), ("project_linear", "sharpy_nonlinear"),
                 ("project_linear", "project_nonlinear")):
        out["differences"][f"{a}_vs_{b}"] = {k: {
            "first_lobe_peak_ratio_minus_1": out["first_lobe_peaks"][a][k]["value"]
            / out["first_lobe_peaks"][b][k]["value"] - 1.0,
            "first_lobe_peak_time_shift_s": out["first_lobe_peaks"][a][k]["time_s"]
            - out["first_lobe_peaks"][b][k]["time_s"],
            "peak_ratio_minus_1": out["peaks"][a][k]["value"] / out["peaks"][b][k]["value"] - 1.0,
            "peak_time_shift_s": out["peaks"][a][k]["time_s"] - out["peaks"][b][k]["time_s"],
            "rms_difference_over_rms": float(np.sqrt(np.mean((series[a][k] - series[b][k]) ** 2))
                                             / np.sqrt(np.mean(series[b][k] ** 2)))} for k in QUANTITIES}
    window = t >= FIT_START_S - 1e-9
    fit_keys = ("p", "r", "v", "phi")
    for name, ser in series.items():
        signals = [ser[k][window] for k in fit_keys]
        guesses = [(m["dutch_roll"]["real"], m["dutch_roll"]["imag"], m["spiral"]["real"]) for m in roots.values()]
        best = min((fit_roots(t[window], signals, g) for g in guesses), key=lambda f: f[1])
        (sig, om, ls), res = best
        out["fits"][name] = {"dutch_roll": [sig, om], "spiral": ls, "relative_rms_residual": res}
        out["roots_fitted_with_fixed_roots"][name] = {
            r: fit_roots(t[window], signals, g, fixed=True)[1] for r, g in zip(roots, guesses)}
    out["linear_roots"] = {k: {"dutch_roll": [m["dutch_roll"]["real"], m["dutch_roll"]["imag"]],
                               "spiral": m["spiral"]["real"]} for k, m in roots.items()}
    out["fit_window_s"] = [FIT_START_S, float(t[-1])]
    out["fit_note"] = ("free response after the gust, p, r, v, phi each scaled by its largest value in the window; "
                       "roots_fitted_with_fixed_roots: the relative RMS residual with the Dutch roll and spiral of "
                       "each code's linearisation held fixed (amplitudes fitted)")
    out["wall_time_s"] = {"sharpy": S.get("wall_time_s"), "project": P["wall_time_s"]}
    out["uniform_gust_loads_rigid_lattice"] = uniform_gust_loads()
    out["trim"] = {"sharpy": S["trim"], "project": P["trim"]}
    (RESULTS / "hale_lateral_gust.json").write_text(json.dumps(out, indent=1))
    figure(t, series, RESULTS / "hale_lateral_gust.png")
    for k in QUANTITIES:
        pk = out["first_lobe_peaks"]
        d = out["differences"]["project_nonlinear_vs_sharpy_nonlinear"][k]
        print(f"{k:>18}: first lobe SHARPy {pk['sharpy_nonlinear'][k]['value']:+.4e} at {pk['sharpy_nonlinear'][k]['time_s']:.3f} s, "
              f"project {pk['project_nonlinear'][k]['value']:+.4e} at {pk['project_nonlinear'][k]['time_s']:.3f} s "
              f"(linear {pk['project_linear'][k]['value']:+.4e}); first lobe {100 * d['first_lobe_peak_ratio_minus_1']:+.1f} %, "
              f"RMS difference {100 * d['rms_difference_over_rms']:.1f} %")
    q = out["uniform_gust_loads_rigid_lattice"]["normalwash_only_over_full_minus_1"]
    print("uniform lateral gust, rigid lattice, normalwash only against the full gust: "
          + ", ".join(f"{k} {100 * v:+.1f} %" for k, v in q.items()))
    for name, f in out["fits"].items():
        print(f"fit {name}: Dutch roll {f['dutch_roll'][0]:+.4f} +- {f['dutch_roll'][1]:.4f}i, spiral {f['spiral']:+.4f} "
              f"(residual {100 * f['relative_rms_residual']:.2f} %); with fixed roots: "
              + ", ".join(f"{r} {100 * v:.2f} %" for r, v in out["roots_fitted_with_fixed_roots"][name].items()))


def figure(t, series, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(QUANTITIES), 1, figsize=(8, 11), sharex=True)
    styles = {"sharpy_nonlinear": ("k", "-", "SHARPy, nonlinear"), "project_nonlinear": ("C0", "--", "project, nonlinear"),
              "project_linear": ("C1", ":", "project, linear")}
    for ax, (k, (label, unit)) in zip(axes, QUANTITIES.items()):
        for name, ser in series.items():
            c, ls, lab = styles[name]
            ax.plot(t, ser[k], color=c, ls=ls, label=lab)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[0].set_title("HALE aircraft, lateral 1-cos gust 0.2 m/s, 20 m (flight axes)")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def side_sharpy(args):
    work = Path(args.work or "/tmp/hale_lateral_gust_sharpy")
    work.mkdir(parents=True, exist_ok=True)
    n_steps = int(round(args.t_end / DT))
    job = {"route": str(work / "hale"), "n_steps": n_steps, "result_path": str(RESULTS / "hale_lateral_gust_sharpy.json")}
    (work / "job.json").write_text(json.dumps(job))
    if args.collect:       # histories of a run under way (or cut short) from its files
        res = collect(Path(job["route"]), "simple_HALE", {"dt": DT}, None, n_steps)
        Path(job["result_path"]).write_text(json.dumps(res))
        print(f"collected {res['n_steps_written']} steps")
        return
    python = SHARPY_VENV / "bin" / "python"
    t0 = time.perf_counter()
    proc = subprocess.run([str(python), str(Path(__file__).resolve()), "--inside", str(work / "job.json")],
                          cwd=str(work))
    if proc.returncode != 0:
        raise SystemExit(f"SHARPy failed ({proc.returncode})")
    res = json.loads(Path(job["result_path"]).read_text())
    res["wall_time_total_s"] = time.perf_counter() - t0
    Path(job["result_path"]).write_text(json.dumps(res))
    print(f"wrote {job['result_path']}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--side", choices=("sharpy", "project"))
    ap.add_argument("--compare", action="store_true")
    ap.add_argument("--collect", action="store_true", help="sharpy: read the histories written so far")
    ap.add_argument("--t-end", type=float, default=T_END)
    ap.add_argument("--work", default=None)
    ap.add_argument("--inside", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.inside:
        job = json.loads(Path(args.inside).read_text())
        res = run_inside(job)
        Path(job["result_path"]).write_text(json.dumps(res))
        print("RESULT written")
        return
    if args.side == "sharpy":
        side_sharpy(args)
    elif args.side == "project":
        side_project(args)
    if args.compare:
        compare(args)


if __name__ == "__main__":
    main()
