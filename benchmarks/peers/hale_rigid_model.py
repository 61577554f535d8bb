"""The classical rigid-aircraft model of SHARPy's HALE aircraft beside SHARPy's own rigid limit.

    PYTHONPATH=$PWD python benchmarks/peers/hale_rigid_model.py [--out benchmarks/peers/results]

Builds the rigid aircraft from the neutral model file benchmarks/peers/data/hale_aircraft.json
(written by hale_aircraft.py) with the independent test-side code tests/independent_rigid_aircraft.py
(the `aero` package's steady vortex lattice on the five lifting surfaces, quasi-steady stability
derivatives by finite differences, the small-perturbation equations of Etkin & Reid in stability
axes), trims it in level flight at 10 m/s (angle of attack and all-moving elevator) and computes
its five classical modes, with the wake as long as SHARPy's (20 panels of 0.25 m: 5 m) and with a
long wake (1000 mean chords), the wake along the mean relative wind of each perturbed state as
mbs_wing's steady lattice has it, and with the 5 m wake frozen along the trim velocity (the
classical body-fixed wake: the spiral -0.0193 rad/s instead of -0.0181). Beside it: SHARPy's trim and modes with every stiffness x 1e4
(results/hale_aircraft_stiffness10000.json, from `hale_aircraft.py --stiffness-factor 1e4`).
Writes <out>/hale_aircraft_rigid_model.json and prints both.

    ... hale_rigid_model.py --deformed [--out benchmarks/peers/results]

builds the same classical model on SHARPy's trimmed, deformed shape instead (its node positions
at trim in its A frame, results/hale_sharpy_deformation.json: the lattice's stations on the
deformed beam axes, flat sections, their normals perpendicular to the deformed local span, the
mass properties of the deformed elements), re-trimmed as a rigid body (alpha, elevator): a third,
independent estimate of the frozen-shape roots of both codes (hale_aircraft.py
--modal-projection 0, hale_project.truncated_roots(..., 0)). Writes
<out>/hale_aircraft_rigid_model_deformed.json.
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent.parent / "tests"))

from independent_rigid_aircraft import (R_GB, RigidAircraft, flight_modes, lateral_matrix,  # noqa: E402
                                        lateral_modes, stability_axes_inertia, trim_model)

U0, RHO = 10.0, 1.225
#: the straight wake's direction of mbs_wing's nonlinear steady lattice in free flight (the mean
#: relative wind of each perturbed state): 'wake_5m' and 'wake_long' use it, the same aerodynamics
#: as the project's; 'wake_5m_along_trim_velocity' has the classical body-fixed wake beside them
MBS_WING_WAKE = "mean_relative_wind"


def sharpy_euler_kinematics(A_lat, theta_body):
    """The lateral state matrix (v, p, r, phi; stability axes) with the bank-angle kinematics of
    SHARPy 2.4's linearised rigid-body equations: its algebra.deuler_dt gives, in body axes pitched
    by theta_body, phi_dot = p_b - tan(theta) r_b where the rotation matrix it is used with
    (algebra.euler2rot) gives phi_dot = p_b + tan(theta) r_b; the difference -2 tan(theta) r_b with
    r_b = sin(theta) p_s + cos(theta) r_s is added to the phi row. A diagnostic, no parameter."""
    A = np.array(A_lat, float)
    t = np.tan(theta_body)
    A[3, 1] += -2.0 * t * np.sin(theta_body)
    A[3, 2] += -2.0 * t * np.cos(theta_body)
    return A


def rigid_model(model, wake_length, linear_gravity=9.81, sharpy_kinematics_theta=None, wake="trim"):
    t0 = time.perf_counter()
    alpha0, elevator, ac, mass, r_cm, J_A = trim_model(model, U0, RHO, wake_length=wake_length, wake=wake)
    lon, lat, F0, M0 = ac.derivatives()
    Ix, Iy, Iz, Izx = stability_axes_inertia(R_GB.T @ J_A @ R_GB, alpha0)
    air = RigidAircraft(mass=mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=U0, g=linear_gravity)
    modes = flight_modes(air, lon, lat)
    if sharpy_kinematics_theta is not None:
        modes.update(lateral_modes(sharpy_euler_kinematics(lateral_matrix(air, lat), sharpy_kinematics_theta)))
    out = {"wake_length_m": wake_length, "wake": wake, "alpha_deg": float(np.degrees(alpha0)),
           "elevator_deg": float(np.degrees(elevator)), "induced_drag_N": float(-F0[0]),
           "mass_kg": mass, "centre_of_mass_A_m": r_cm.tolist(),
           "inertia_stability_axes_kgm2": {"Ix": Ix, "Iy": Iy, "Iz": Iz, "Izx": Izx},
           "longitudinal_derivatives": {k: float(v) for k, v in vars(lon).items()},
           "lateral_derivatives": {k: float(v) for k, v in vars(lat).items()}, "modes": {}}
    for name, m in modes.items():
        for i, mm in enumerate(m if isinstance(m, list) else [m]):
            key = name if not isinstance(m, list) else f"{name}_{i + 1}"
            out["modes"][key] = {"real": mm.eigenvalue.real, "imag": mm.eigenvalue.imag, "wn_rad_s": mm.wn,
                                 "damping_ratio": mm.damping_ratio if abs(mm.eigenvalue) > 0 else None}
    out["wall_time_s"] = time.perf_counter() - t0
    return out


def sharpy_alpha(out_dir, suffix):
    """SHARPy's trim angle of attack (deg) at the test's mesh (suffix '' flexible, '_stiffness10000')."""
    return json.loads((out_dir / f"hale_aircraft{suffix}.json").read_text())["trim"]["alpha_deg"]


def main_deformed(model, out_dir):
    shape = json.loads((out_dir / "hale_sharpy_deformation.json").read_text())["sharpy"]
    deformed = dict(model, nodes_A_m=shape["deformed_pos_A_m"])
    result = {"model": "SHARPy HALE aircraft as a rigid body in SHARPy's trimmed shape "
                       "(benchmarks/peers/data/hale_aircraft.json, nodes from results/hale_sharpy_deformation.json)",
              "u_inf_m_s": U0, "rho_kg_m3": RHO,
              "independent": {"wake_5m": rigid_model(deformed, 5.0), "undeformed_wake_5m": rigid_model(model, 5.0),
                              "wake_5m_no_gravity_terms": rigid_model(deformed, 5.0, linear_gravity=0.0),
                              "undeformed_wake_5m_no_gravity_terms": rigid_model(model, 5.0, linear_gravity=0.0),
                              "wake_5m_sharpy_euler_kinematics": rigid_model(
                                  deformed, 5.0, sharpy_kinematics_theta=np.radians(sharpy_alpha(out_dir, ""))),
                              "undeformed_wake_5m_sharpy_euler_kinematics": rigid_model(
                                  model, 5.0, sharpy_kinematics_theta=np.radians(sharpy_alpha(out_dir, "_stiffness10000")))},
              "note": "wake_5m_no_gravity_terms: the same trim, the small-perturbation equations without "
                      "their weight terms (g = 0), as SHARPy's LinearBeam with gravity off"}
    out = out_dir / "hale_aircraft_rigid_model_deformed.json"
    out.write_text(json.dumps(result, indent=1))
    for label, r in result["independent"].items():
        print(f"independent, {label}: alpha {r['alpha_deg']:.3f} deg, elevator {r['elevator_deg']:.3f} deg")
        for k, m in r["modes"].items():
            print(f"  {k:>14}: {m['real']:+.4f} {m['imag']:+.4f}j rad/s")
    print(f"wrote {out}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(HERE / "results"))
    ap.add_argument("--deformed", action="store_true", help="on SHARPy's deformed shape at trim")
    args = ap.parse_args()
    model = json.loads((HERE / "data" / "hale_aircraft.json").read_text())
    if args.deformed:
        return main_deformed(model, Path(args.out))
    result = {"model": "SHARPy HALE aircraft as a rigid body (benchmarks/peers/data/hale_aircraft.json)",
              "u_inf_m_s": U0, "rho_kg_m3": RHO,
              "independent": {"wake_5m": rigid_model(model, 5.0, wake=MBS_WING_WAKE),
                              "wake_long": rigid_model(model, None, wake=MBS_WING_WAKE),
                              "wake_5m_along_trim_velocity": rigid_model(model, 5.0)}}
    sharpy_path = Path(args.out) / "hale_aircraft_stiffness10000.json"
    if sharpy_path.exists():
        sh = json.loads(sharpy_path.read_text())
        trim = {k: sh["trim"][k] for k in ("alpha_deg", "elevator_deg", "thrust_N")}
        modes = {k: {"real": v["real"], "imag": v["imag"]} for k, v in sh["flight_modes"].items()}
        result["sharpy_stiffness_x1e4"] = {"trim": trim, "modes": modes}
    out = Path(args.out) / "hale_aircraft_rigid_model.json"
    out.write_text(json.dumps(result, indent=1))
    for label, r in result["independent"].items():
        print(f"independent, {label}: alpha {r['alpha_deg']:.3f} deg, elevator {r['elevator_deg']:.3f} deg")
        for k, m in r["modes"].items():
            print(f"  {k:>14}: {m['real']:+.4f} {m['imag']:+.4f}j rad/s")
    if "sharpy_stiffness_x1e4" in result:
        sh = result["sharpy_stiffness_x1e4"]
        print(f"SHARPy x1e4: alpha {sh['trim']['alpha_deg']:.3f} deg, elevator {sh['trim']['elevator_deg']:.3f} deg")
        for k, m in sh["modes"].items():
            print(f"  {k:>14}: {m['real']:+.4f} {m['imag']:+.4f}j rad/s")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
