"""Figures of the aero package verification; saves PNGs to results/aero/.

1. spanwise_lift.png   : spanwise lift distribution, elliptic and rectangular AR 8 wings
                         (VLM) vs the elliptic distribution and Prandtl lifting line.
2. wagner.png          : step in incidence, lift / steady lift vs s = V t / b: VLM
                         (AR 1000 and AR 20), strip theory (Jones, 6-lag fit), exact Wagner.
3. theodorsen.png      : plunge lift transfer function / steady lift vs k: VLM for three
                         wake lengths (convergence), strip theory, exact Theodorsen.
4. lattice_3d.png      : wing + tail lattice with the flat wake of the unsteady model.
Also prints the rectangular-wing CL_alpha mesh-convergence table (AR 4, 8, 32).
Run: python cases/aero_figures.py
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))

import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from aero.lattice import build_lattice_from_planform, build_lattice_from_sections  # noqa: E402
from aero.strip import StripTheory  # noqa: E402
from aero.vlm_steady import solve_steady  # noqa: E402
from aero.vlm_unsteady import UnsteadyVLM  # noqa: E402
from aero_reference import lifting_line_rectangular, theodorsen, wagner  # noqa: E402

OUT = os.path.join(os.path.dirname(__file__), "..", "results", "aero")



def _save(fig, name):
    """Lay out, write OUT/name (PNG, 130 dpi) and close the figure."""
    fig.tight_layout()
    fig.savefig(os.path.join(OUT, name), dpi=130)
    plt.close(fig)

def spanwise_lift():
    a = np.radians(2.0)
    V = np.array([np.cos(a), 0.0, np.sin(a)])
    b = 8.0
    fig, ax = plt.subplots(figsize=(6.5, 4))
    # elliptic AR 8
    AR = 8
    c0 = 4 * b / (np.pi * AR)
    y = b / 2 * np.cos(np.linspace(np.pi, 0, 81))
    c = np.maximum(c0 * np.sqrt(np.maximum(1 - (2 * y / b) ** 2, 0)), 1e-4 * c0)
    lat = build_lattice_from_planform(y, c, 6, le_x=0.25 * (c0 - c))
    r = solve_steady(lat, V, 1.0)
    F = r.strip_loads().force_G[:, 2] / lat.strip_width
    eta = 2 * lat.strip_ref_G[:, 1] / b
    L = F.sum() * 0 + np.sum(r.strip_loads().force_G[:, 2])
    ax.plot(eta, F / (L / b), "o", ms=3, label="VLM elliptic AR 8")
    e = np.linspace(-1, 1, 200)
    ax.plot(e, 4 / np.pi * np.sqrt(1 - e ** 2), "k-", lw=1, label="elliptic: (4/pi) sqrt(1-eta^2)")
    # rectangular AR 8
    y = 4 * np.cos(np.linspace(np.pi, 0, 81))
    lat = build_lattice_from_planform(y, 1.0, 6)
    r = solve_steady(lat, V, 1.0)
    F = r.strip_loads().force_G[:, 2] / lat.strip_width
    L = np.sum(r.strip_loads().force_G[:, 2])
    ax.plot(2 * lat.strip_ref_G[:, 1] / 8, F / (L / 8), "s", ms=3, label="VLM rectangular AR 8")
    # lifting line (Glauert) for the rectangular wing
    th = np.linspace(0, np.pi / 2, 201)[1:]
    n = 2 * np.arange(200) + 1
    mu = 2 * np.pi / (4 * 8)
    A = np.linalg.solve(np.sin(np.outer(th, n)) * (np.sin(th)[:, None] + n[None] * mu), mu * np.sin(th))
    tt = np.linspace(1e-3, np.pi - 1e-3, 300)
    G = np.sin(np.outer(tt, n)) @ A
    ax.plot(-np.cos(tt), G / (np.pi / 4 * A[0]) / 1.0, "r--", lw=1, label="lifting line, rectangular AR 8")
    ax.set_xlabel("2y/b")
    ax.set_ylabel("L'(y) / (L / b)")
    ax.legend(fontsize=8)
    ax.set_title("Spanwise lift distribution")
    _save(fig, "spanwise_lift.png")


def _vlm(AR, Nh=8, M=16, wake_chords=100.0):
    y = AR / 2 * np.cos(np.linspace(np.pi / 2, 0, Nh + 1))
    lat = build_lattice_from_planform(y, 1.0, M, ref_fraction=0.25, mirror_plane="xz")
    return lat, UnsteadyVLM(lat, np.array([1.0, 0, 0]), 1.0, wake_length_chords=wake_chords, wake_growth=1.03)


def wagner_fig():
    b, V = 0.5, 1.0
    s_ref = np.linspace(0.05, 15, 120)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(s_ref, [wagner(s) for s in s_ref], "k-", lw=1.5, label="Wagner (exact, from C(k))")
    for AR, st in ((1000.0, "b-"), (20.0, "g-.")):
        lat, uv = _vlm(AR, Nh=6, wake_chords=60 if AR < 100 else 100)
        ss = uv.state_space(inputs="kinematics")
        S = lat.n_strips
        u0 = np.zeros(2 * S)
        u0[:S] = 0.01
        Ls = (ss.steady_gain() @ u0)[:S].sum()
        dt = 0.05 * b / V
        t = np.arange(0.0, 15 * b / V + dt / 2, dt)
        U = np.tile(u0, (t.size, 1))
        _, Y = ss.simulate(t, U, du_dt=np.zeros_like(U))
        ax.plot(t[1:] * V / b, Y[1:, :S].sum(1) / Ls, st, label=f"VLM state space, AR {AR:g}")
    for model, st in (("jones", "r--"), ("fit", "m:")):
        strip = StripTheory(np.array([[0, 0, 0.], [0, 1, 0]]), np.tile([1.0, 0, 0], (2, 1)),
                            np.tile([0, 0, 1.0], (2, 1)), 1.0, 0.25, unsteady=model, added_mass=False)
        ss = strip.state_space(V, 1.0)
        lam, X = np.linalg.eig(ss.A)
        u = np.array([0.01, 0.0])
        Ls = (ss.steady_gain() @ u)[0]
        vals = [((ss.C @ (X @ np.diag((np.exp(lam * s * b / V) - 1) / lam) @ np.linalg.solve(X, ss.B @ u))).real
                 + ss.D @ u)[0] / Ls for s in s_ref]
        ax.plot(s_ref, vals, st, label=f"strip theory ({model})")
    ax.set_xlabel("s = V t / b")
    ax.set_ylabel("L(t) / L_steady")
    ax.set_ylim(0.4, 1.02)
    ax.legend(fontsize=8)
    ax.set_title("Indicial lift: step in incidence")
    _save(fig, "wagner.png")


def theodorsen_fig():
    b, V = 0.5, 1.0
    ks = np.geomspace(0.02, 1.2, 18)
    ref = theodorsen(ks) + 1j * ks / 2
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True)
    kk = np.geomspace(0.01, 1.5, 200)
    r = theodorsen(kk) + 1j * kk / 2
    a1.plot(kk, np.abs(r), "k-", lw=1.5, label="Theodorsen C(k) + ik/2")
    a2.plot(kk, np.degrees(np.angle(r)), "k-", lw=1.5)
    print("VLM plunge, AR 1000, M 16: max |error| over k = 0.05..1 vs wake length")
    for Lw, st in ((10.0, "c--"), (30.0, "g-."), (100.0, "b-")):
        lat, uv = _vlm(1000.0, Nh=6, wake_chords=Lw)
        S = lat.n_strips
        u = np.zeros(2 * S)
        u[:S] = 1.0
        Y = uv.frequency_response(np.concatenate([[1e-9j], 1j * ks * V / b]), inputs="kinematics", u=u)
        L = Y[:, :S].sum(1)
        rat = L[1:] / L[0]
        sel = (ks >= 0.05) & (ks <= 1.0)
        print(f"  wake {Lw:5.0f} chords: magnitude {100 * np.max(np.abs(np.abs(rat[sel]) / np.abs(ref[sel]) - 1)):.2f} %,"
              f" phase {np.max(np.abs(np.degrees(np.angle(rat[sel] / ref[sel])))):.2f} deg")
        a1.plot(ks, np.abs(rat), st, label=f"VLM, wake {Lw:g} chords")
        a2.plot(ks, np.degrees(np.angle(rat)), st)
    strip = StripTheory(np.array([[0, 0, 0.], [0, 1, 0]]), np.tile([1.0, 0, 0], (2, 1)),
                        np.tile([0, 0, 1.0], (2, 1)), 1.0, 0.25)
    ss = strip.state_space(V, 1.0)
    Ls = (ss.steady_gain() @ np.array([1.0, 0]))[0]
    rj = np.array([(ss.frequency_response(1j * k * V / b) @ np.array([1.0, 0]))[0] for k in ks]) / Ls
    a1.plot(ks, np.abs(rj), "r^", ms=4, label="strip theory (Jones)")
    a2.plot(ks, np.degrees(np.angle(rj)), "r^", ms=4)
    a1.set_xscale("log")
    a1.set_ylabel("|L / L_steady|")
    a2.set_ylabel("phase (deg)")
    a2.set_xlabel("k = omega b / V")
    a1.legend(fontsize=8)
    a1.set_title("Plunge: lift transfer function")
    _save(fig, "theodorsen.png")


def lattice_fig():
    y = np.linspace(0, 8, 9)
    c = 1.4 - 0.08 * y
    rw = np.stack([0.15 * y + 0.35 * c, y, 0.06 * y], 1)
    n = 5
    rt = np.stack([7.0 + 0.2 * np.linspace(0, 2, n), np.linspace(0, 2, n), 0.5 + 0 * np.linspace(0, 2, n)], 1)
    ec = lambda k: np.tile([1.0, 0, 0], (k, 1))
    en = lambda k: np.tile([0, 0, 1.0], (k, 1))
    lat = build_lattice_from_sections([rw, rt], [ec(9), ec(n)], [en(9), en(n)], [c, 0.7 * np.ones(n)],
                                      [0.35, 0.25], [6, 4], mirror_plane="xz", name=["wing", "tail"])
    uv = UnsteadyVLM(lat, np.array([30.0, 0, 0]), 1.0, wake_length_chords=12, wake_growth=1.08)
    fig = plt.figure(figsize=(8, 5))
    ax = fig.add_subplot(111, projection="3d")
    for s, wg in zip(lat.surfaces, uv.wake_grids):
        for grid, col, lw in ((s.panel_grid_G, "k", 0.6), (s.ring_grid_G, "b", 0.3), (wg, "0.6", 0.3)):
            for sign in (1, -1):
                g = grid.copy()
                g[..., 1] *= sign
                for i in range(g.shape[0]):
                    ax.plot(g[i, :, 0], g[i, :, 1], g[i, :, 2], color=col, lw=lw)
                for j in range(g.shape[1]):
                    ax.plot(g[:, j, 0], g[:, j, 1], g[:, j, 2], color=col, lw=lw)
    ax.scatter(*lat.colloc_G.T, s=2, c="r")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect((np.ptp(uv.wake_grids[0][..., 0]) + 2, 16, 3))
    ax.set_title("Wing + tail lattice (black: panels, blue: vortex rings, red: collocation) with wake")
    _save(fig, "lattice_3d.png")


def convergence_table():
    a = np.radians(1.0)
    V = np.array([np.cos(a), 0.0, np.sin(a)])
    print("Rectangular flat wings, CL_alpha (1/rad), cosine span stations, half model:")
    print("  AR   M x N      CL_alpha   e (Trefftz)   lifting line (Glauert)")
    for AR in (4, 8, 32):
        ll, ell = lifting_line_rectangular(AR)
        cl = []
        for M, N in ((4, 20), (8, 40), (16, 80)):
            y = AR / 2 * np.cos(np.linspace(np.pi / 2, 0, N // 2 + 1))
            lat = build_lattice_from_planform(y, 1.0, M, mirror_plane="xz")
            co = solve_steady(lat, V, 1.0).coefficients()
            e = co["CL"] ** 2 / (np.pi * AR * co["CDi_trefftz"])
            cl.append(co["CL"] / a)
            print(f"  {AR:3d}  {M:2d} x {N:3d}   {co['CL'] / a:8.4f}   {e:8.4f}      {ll:.4f} (e {ell:.4f})")
        # first-order convergence (h halved): Richardson estimate of the lifting-surface limit
        print(f"  {AR:3d}  Richardson  {2 * cl[2] - cl[1]:8.4f}   (ratio of differences "
              f"{(cl[0] - cl[1]) / (cl[1] - cl[2]):.2f}, 2 for first order)")


def main():
    os.makedirs(OUT, exist_ok=True)
    convergence_table()
    spanwise_lift()
    wagner_fig()
    theodorsen_fig()
    lattice_fig()
    print("figures written to", os.path.abspath(OUT))


if __name__ == "__main__":
    main()
