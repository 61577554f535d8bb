"""Heading invariance of the linearised HALE aircraft: a rotation of the trimmed aircraft about the
vertical, with the air velocity relative to it turned the same way, leaves every force unchanged
(gravity is along the axis, the aerodynamic loads and the thrust turn with the aircraft), so its
linearised generalised forces on the six rigid-body motions must vanish and the heading root must
be zero. The residual of the linearised system measures how consistent its position and velocity
derivatives of the loads are; the slow spiral root is very sensitive to it.

    PYTHONPATH=$PWD python benchmarks/peers/hale_heading_residual.py [--variants sharpy_mesh_stiff_qs ...]

For each hale_project variant (trim, linearisation; a '_qs' variant quasi-steady): the heading
motion per radian (rotation about the vertical through the body node: roll and yaw components in G;
body velocity minus the change of the air velocity), the rigid-body generalised forces of its
position part, of its velocity part and their sum; the roots of the aircraft frozen in its trimmed
shape (the six rigid-body motions, translations neutral) as linearised, and with the heading residual
taken out of the yaw and roll position columns (a diagnosis, not a correction the project applies).
Writes results/hale_heading_residual.json.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sl

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import hale_project  # noqa: E402

#: rigid_body_modes columns of a full-span model: x, z translations, pitch, y translation, roll, yaw
X, Z, PITCH, Y, ROLL, YAW = range(6)


def frozen_roots(Fq, Fv, M_rigid, limit=5.0):
    Fq = Fq.copy()
    Fq[:, [X, Z, Y]] = 0.0          # no force depends on the position
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [Fq, Fv]])
    lam = sl.eig(A, sl.block_diag(np.eye(6), M_rigid), right=False)
    lam = lam[np.isfinite(lam) & (np.abs(lam) > 1e-7) & (np.abs(lam) < limit) & (lam.imag >= 0)]
    return [[float(v.real), float(v.imag)] for v in np.sort_complex(lam)]


def heading_residual(name):
    case, elements = hale_project.variant_case(name)
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0], hale_project.stiffness_factor(name), "vlm", elements=elements)
    trim = ff.trim(flight.trim)
    system = ff.linearise(trim.state)
    if name.endswith("_qs"):
        system = system.quasi_steady()
    n = system.n_q
    R = ff.rigid_body_modes(system)
    M = system.E[n:2 * n, n:2 * n]
    columns = ff.rigid_position_columns(system)
    Fq = R.T @ (system.A[n:2 * n, :n] @ R if columns is None else columns[n:2 * n])
    Fv = R.T @ system.A[n:2 * n, n:2 * n] @ R
    V = np.asarray(ff.coupling.flow.velocity_G, dtype=float)
    up_G = np.array([-V[2], 0.0, V[0]]) / np.linalg.norm(V)   # level flight: normal to the air velocity
    dV_G = np.cross(up_G, V)
    position = np.zeros(6)
    position[ROLL], position[YAW] = up_G[0], up_G[2]
    velocity = np.zeros(6)
    velocity[X], velocity[Z], velocity[Y] = -dV_G[0], -dV_G[2], -dV_G[1]
    f_q, f_v = Fq @ position, Fv @ velocity
    residual = f_q + f_v
    corrected = Fq - np.outer(residual, position) / (position @ position)
    M_rigid = R.T @ M @ R
    names = ("x", "z", "pitch", "y", "roll", "yaw")
    return {"trim_alpha_deg": float(np.degrees(trim.alpha)),
            "forces_per_rad": {k: {"position_part": float(a), "velocity_part": float(b), "residual": float(a + b)}
                               for k, a, b in zip(names, f_q, f_v)},
            "frozen_shape_roots": frozen_roots(Fq, Fv, M_rigid),
            "frozen_shape_roots_heading_residual_removed": frozen_roots(corrected, Fv, M_rigid)}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--variants", nargs="+", default=["sharpy_mesh_stiff_qs"])
    ap.add_argument("--out", default=str(HERE / "results"))
    args = ap.parse_args(argv)
    path = Path(args.out) / "hale_heading_residual.json"
    result = json.loads(path.read_text()) if path.exists() else {}
    for name in args.variants:
        result[name] = heading_residual(name)
        path.write_text(json.dumps(result, indent=1))
        r = result[name]
        print(name, "yaw moment", r["forces_per_rad"]["yaw"], "\n  frozen", r["frozen_shape_roots"],
              "\n  residual removed", r["frozen_shape_roots_heading_residual_removed"], flush=True)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
