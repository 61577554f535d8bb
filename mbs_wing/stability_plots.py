"""Figures of aeroelastic stability results, each one call that saves a PNG: V-g / V-f, root
locus, complex mode shape along the span, flutter speed against static deformation."""
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .modes import member_motion  # noqa: E402
from .plots import _save  # noqa: E402


def plot_vg_vf(sweep, path, title="", references=None):
    """V-g (damping ratio g = 2 zeta) and V-f (frequency, rad/s) of a SweepResult's tracked modes.
    references: optional dict label -> (speed, frequency) marked on both panels."""
    lam = sweep.eigenvalues
    fig, (ax_g, ax_f) = plt.subplots(2, 1, figsize=(7, 7), sharex=True)
    for j in range(lam.shape[1]):
        mag = np.abs(lam[:, j])
        g = 2 * -lam[:, j].real / np.where(mag > 0, mag, 1.0)
        ax_g.plot(sweep.speeds, g, ".-", label=sweep.labels[j])
        ax_f.plot(sweep.speeds, lam[:, j].imag, ".-")
    ax_g.axhline(0.0, color="k", lw=0.8)
    for name, point in (("flutter", sweep.flutter), ("divergence", sweep.divergence)):
        if point is not None:
            for ax in (ax_g, ax_f):
                ax.axvline(point.speed, ls="--", color="r" if name == "flutter" else "b", lw=0.8)
            ax_g.text(point.speed, ax_g.get_ylim()[1] * 0.9, f" {name} {point.speed:.2f} m/s", fontsize=8)
    for label, (V, w) in (references or {}).items():
        ax_f.plot([V], [w], "k*", ms=9)
        ax_f.annotate(label, (V, w), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax_g.set_ylabel("damping g = -2 Re/|lambda|")
    ax_f.set_ylabel("frequency Im(lambda), rad/s")
    ax_f.set_xlabel("airspeed, m/s")
    ax_g.legend(fontsize=7, ncol=3)
    ax_g.set_title(title)
    return _save(fig, path)


def plot_root_locus(sweep, path, title=""):
    """Tracked eigenvalues in the complex plane, coloured by speed."""
    fig, ax = plt.subplots(figsize=(7, 5))
    lam = sweep.eigenvalues
    for j in range(lam.shape[1]):
        ax.plot(lam[:, j].real, lam[:, j].imag, "-", lw=0.6, color="0.6")
        sc = ax.scatter(lam[:, j].real, lam[:, j].imag, c=sweep.speeds, s=10, cmap="viridis")
    fig.colorbar(sc, ax=ax, label="airspeed, m/s")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("Re(lambda), 1/s")
    ax.set_ylabel("Im(lambda), rad/s")
    ax.set_title(title)
    return _save(fig, path)


def plot_complex_mode(model, member, system, eigenvalue, path, title=""):
    """Magnitude and phase of flap displacement and twist along the span for the eigenvector of
    a CoupledLinearSystem nearest to eigenvalue (flutter mode shape)."""
    lam, Z = system.eigen()
    j = int(np.argmin(np.abs(lam - eigenvalue)))
    q = system.structure.expand(Z[:system.n_q, j])
    u_re, r_re = member_motion(model, member, q.real)
    u_im, r_im = member_motion(model, member, q.imag)
    flap = u_re[:, 2] + 1j * u_im[:, 2]
    twist = r_re[:, 0] + 1j * r_im[:, 0]
    scale = np.abs(flap).max() or 1.0
    s = model.members[member].axis.s
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    ax_m.plot(s, np.abs(flap) / scale, "o-", label="flap displacement / max")
    ax_m.plot(s, np.abs(twist) / scale, "s-", label="twist (rad) / max flap (m)")
    ax_p.plot(s, np.degrees(np.angle(flap * np.exp(-1j * np.angle(flap[-1])))), "o-", label="flap")
    ax_p.plot(s, np.degrees(np.angle(twist * np.exp(-1j * np.angle(flap[-1])))), "s-", label="twist")
    ax_m.legend(fontsize=8)
    ax_p.legend(fontsize=8)
    ax_m.set_ylabel("magnitude")
    ax_p.set_ylabel("phase to tip flap, deg")
    ax_p.set_xlabel("arc length from root, m")
    ax_m.set_title(title or f"mode lambda = {lam[j].real:.3f} {lam[j].imag:+.3f}i")
    return _save(fig, path)


def plot_flutter_trend(points, path, title="", published=None):
    """Flutter speed against static tip deflection. points: list of dicts with 'tip_deflection'
    (m) and 'flutter_speed' (m/s) (and optional 'root_angle_deg'); published: optional list of
    (tip_deflection, speed, label)."""
    fig, ax = plt.subplots(figsize=(7, 5))
    d = np.array([p["tip_deflection"] for p in points])
    V = np.array([np.nan if p["flutter_speed"] is None else p["flutter_speed"] for p in points])
    ax.plot(d, V, "o-", label="this tool")
    for p in points:
        if "root_angle_deg" in p and p["flutter_speed"] is not None:
            ax.annotate(f"{p['root_angle_deg']:g} deg", (p["tip_deflection"], p["flutter_speed"]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    for dx, v, label in (published or []):
        ax.plot([dx], [v], "k*", ms=9)
        ax.annotate(label, (dx, v), fontsize=7, xytext=(3, -10), textcoords="offset points")
    ax.set_xlabel("static tip deflection at flutter, m")
    ax.set_ylabel("flutter speed, m/s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title)
    return _save(fig, path)


def plot_flight_mode(model, member, system, eigenvalue, path, title="", reference_length=1.0):
    """Flight-mode shape (phugoid, short period, ...) of the eigenvector of a free-flight
    CoupledLinearSystem nearest to eigenvalue: left, the trimmed reference axis seen from ahead
    (y_G, z_G) with the mode's vertical displacement at four phases (scaled to 10 % of the
    member length); right, the body node's forward and vertical displacement and pitch angle
    (x reference_length, m) over two periods (or two time constants), normalised."""
    lam, Z = system.eigen()
    j = int(np.argmin(np.abs(lam - eigenvalue)))
    lam_j = lam[j]
    q = system.structure.expand(Z[:system.n_q, j])
    h = model.members[member]
    r0 = model.node_positions(member)
    u = np.array([q[model.node_coordinate_indices(n)[:3]] for n in h.nodes])
    ib = model.node_coordinate_indices(model.body_node)
    body = np.array([q[ib[0]], q[ib[2]], q[ib[4]] * reference_length])
    scale = 0.1 * h.axis.s[-1] / (np.abs(u[:, 2]).max() or 1.0)
    fig, (ax_f, ax_t) = plt.subplots(1, 2, figsize=(12, 4.5))
    ax_f.plot(r0[:, 1], r0[:, 2], "k-", lw=2, label="trimmed")
    for phase in (0, 90, 180, 270):
        z = (u[:, 2] * np.exp(1j * np.deg2rad(phase))).real * scale
        ax_f.plot(r0[:, 1], r0[:, 2] + z, "--", label=f"phase {phase} deg")
    ax_f.set_xlabel("y_G [m]")
    ax_f.set_ylabel("z_G [m]")
    ax_f.set_aspect("equal", adjustable="datalim")
    ax_f.legend(fontsize=7)
    period = 2 * np.pi / lam_j.imag if lam_j.imag > 1e-9 else 1.0 / max(abs(lam_j.real), 1e-9)
    t = np.linspace(0.0, 2 * period, 400)
    norm = np.abs(body).max() or 1.0
    for k, name in enumerate(("forward x", "vertical z", f"pitch x {reference_length:.3g} m")):
        ax_t.plot(t, (body[k] / norm * np.exp(lam_j * t)).real, label=name)
    ax_t.set_xlabel("t [s]")
    ax_t.set_ylabel("body-node motion (normalised)")
    ax_t.legend(fontsize=8)
    fig.suptitle(title or f"flight mode lambda = {lam_j.real:.4f} {lam_j.imag:+.4f}i")
    return _save(fig, path)
