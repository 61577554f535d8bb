"""Independent quasi-steady strip model of a rigid aircraft with several lifting surfaces, written
from a case's raw tables (no mbs_wing imports): geometry of straight-segment members, mass
properties, strip loads with an optional quasi-steady tail downwash, control-surface deflections,
thrust and the level-flight trim. Its loads in stability axes feed the classical
stability-derivative model of tests/independent_rigid_aircraft.py (VLMRigidAircraft.derivatives).

Strip theory (per beam element of a lifting member, as the case defines it): lift
1/2 rho |v_p|^2 c a0 (alpha - alpha0 + tau delta) w normal to the in-plane relative velocity v_p
and the strip's span axis, alpha from the normalwash at the 3/4-chord point (the pitch rate about
the span axis times half a chord aft of the quarter chord), profile drag along v_p, moment
(cm0 + cm_delta delta) q c^2 w about the quarter chord. The reference axis must be the quarter
chord (ac_fraction) of every surface, so no moment arm is left between the two. Downwash: a
surface with d(epsilon)/d(alpha) = g sees its normalwash reduced by g times the main surface's
width-weighted mean normalwash at the reference axis (quasi-steady, no lag).

Frames: G of the case (x aft, y right, z up); a member's node frame [tangent, y_S, z_S] with
y_S = -(chord direction) made normal to the tangent, z_S = x_S x y_S (bisector tangents at kinks);
an element's frame halfway between its node frames (the rotation vector halved)."""
import numpy as np
from scipy.spatial.transform import Rotation

from independent_rigid_aircraft import R_BS, R_GB


def member_axis(m):
    """Nodes (n, 3) and node frames (n, 3, 3) of a member of straight, untwisted segments."""
    points, directions = [np.asarray(m["start_G"], float)], []
    for seg in m["segments"]:
        assert seg["type"] == "straight" and not np.any(seg.get("twist_deg", [0.0, 0.0]))
        d = np.asarray(seg["direction_G"], float)
        d /= np.linalg.norm(d)
        for _ in range(seg["elements"]):
            points.append(points[-1] + d * seg["length"] / seg["elements"])
            directions.append(d)
    nodes, element_dir = np.array(points), np.array(directions)
    tangents = np.vstack([element_dir[:1], element_dir[:-1] + element_dir[1:], element_dir[-1:]])
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    chord = np.asarray(m["chord_direction_G"], float)
    y = -(chord - (tangents @ chord)[:, None] * tangents)
    y /= np.linalg.norm(y, axis=1)[:, None]
    return nodes, np.stack([tangents, y, np.cross(tangents, y)], axis=2)


def element_frames(C):
    """(n - 1, 3, 3) element frames halfway between the node frames C (n, 3, 3)."""
    return np.array([C[k] @ Rotation.from_rotvec(0.5 * Rotation.from_matrix(C[k].T @ C[k + 1]).as_rotvec()).as_matrix()
                     for k in range(len(C) - 1)])


def mass_properties(raw):
    """(mass kg, centre of mass (3,), inertia about it in G (3, 3)) of the whole aircraft: the beam
    elements of every member (point mass at the element midpoint, slender-rod inertia and the
    section inertia per length in the element frame), point masses (with offset_S in the frame of
    the element after their node) and the body."""
    items = []                                     # (mass, position, inertia about its own centre, G)
    for m in raw["members"].values():
        nodes, C = member_axis(m)
        frames = element_frames(C)
        k = 0
        for seg in m["segments"]:
            sec = raw["sections"][seg["section"]]
            J_S = np.diag([sec["inertia_x"], sec.get("inertia_flat", 0.0), sec.get("inertia_chord", 0.0)])
            for _ in range(seg["elements"]):
                L = np.linalg.norm(nodes[k + 1] - nodes[k])
                t = (nodes[k + 1] - nodes[k]) / L
                mass = sec["mass_per_length"] * L
                J_rod = mass * L ** 2 / 12 * (np.eye(3) - np.outer(t, t))
                items.append((mass, 0.5 * (nodes[k] + nodes[k + 1]), J_rod + frames[k] @ J_S @ frames[k].T * L))
                k += 1
    for p in raw.get("point_masses", []):
        nodes, C = member_axis(raw["members"][p["member"]])
        s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(nodes, axis=0), axis=1))])
        i = int(np.argmin(np.abs(s - p["s"])))
        items.append((p["mass"], nodes[i] + C[i] @ np.asarray(p.get("offset_S", [0.0, 0.0, 0.0]), float),
                      np.zeros((3, 3))))
    root = raw["root"]
    items.append((root["mass"], np.asarray(root["cg_G"], float), np.asarray(root["inertia_G"], float)))
    mass = sum(m for m, _, _ in items)
    r_cm = sum(m * r for m, r, _ in items) / mass
    J = sum(J0 + m * ((r - r_cm) @ (r - r_cm) * np.eye(3) - np.outer(r - r_cm, r - r_cm)) for m, r, J0 in items)
    return mass, r_cm, J


STRIP_DEFAULTS = {"lift_slope": 2 * np.pi, "alpha0_deg": 0.0, "cm0": 0.0, "cd0": 0.0, "flap_effectiveness": 0.0,
                  "flap_cm": 0.0, "ac_fraction": 0.25}


class StripAircraft:
    """The case's rigid aircraft in strip theory: strips of the [aero] member and of every
    [aero.surfaces.<name>], control gains of [controls.<name>] (gearing on the strips whose centre
    lies in s_range), mass properties, thrust of [[flight.propulsors]] (direction_S in the frame
    of the propulsor's node)."""

    def __init__(self, raw):
        aero = raw["aero"]
        self.rho = aero["density"]
        surfaces = [(aero["member"], aero, aero.get("strip", {}), 0.0)]
        surfaces += [(t["member"], t, t.get("strip") or aero.get("strip", {}), t.get("downwash_gradient", 0.0))
                     for t in aero.get("surfaces", {}).values()]
        columns = {k: [] for k in ("r", "e_span", "e_chord", "e_normal", "width", "chord", "a0", "alpha0", "cm0",
                                   "cd0", "tau", "cm_delta", "gradient", "s", "member")}
        for member, table, strip, gradient in surfaces:
            strip = {**STRIP_DEFAULTS, **strip}
            assert table["reference_axis_chord"] == strip["ac_fraction"]    # the reference axis at the ac
            nodes, C = member_axis(raw["members"][member])
            frames = element_frames(C)
            n = len(frames)
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(nodes, axis=0), axis=1))])
            for key, value in (("r", 0.5 * (nodes[:-1] + nodes[1:])), ("e_span", frames[:, :, 0]),
                               ("e_chord", -frames[:, :, 1]), ("e_normal", frames[:, :, 2]),
                               ("width", np.linalg.norm(np.diff(nodes, axis=0), axis=1)),
                               ("chord", np.full(n, table["chord"])), ("a0", np.full(n, strip["lift_slope"])),
                               ("alpha0", np.full(n, np.radians(strip["alpha0_deg"]))), ("cm0", np.full(n, strip["cm0"])),
                               ("cd0", np.full(n, strip["cd0"])), ("tau", np.full(n, strip["flap_effectiveness"])),
                               ("cm_delta", np.full(n, strip["flap_cm"])), ("gradient", np.full(n, gradient)),
                               ("s", 0.5 * (s[:-1] + s[1:])), ("member", [member] * n)):
                columns[key].append(np.asarray(value))
        for key, parts in columns.items():
            setattr(self, key, np.concatenate(parts))
        self.n_main = int(np.sum(self.member == aero["member"]))
        self.main_weights = self.width[:self.n_main] / self.width[:self.n_main].sum()
        self.gains = {}
        for name, c in (raw.get("controls") or {}).items():
            lo, hi = c["s_range"]
            on = (self.member == c["member"]) & (self.s >= lo) & (self.s <= hi)
            self.gains[name] = np.where(on, c.get("gearing", 1.0), 0.0)
        self.mass, self.r_cm, self.J_G = mass_properties(raw)
        self.thrust_lines = []
        for p in raw["flight"].get("propulsors", []):
            nodes, C = member_axis(raw["members"][p["member"]])
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(nodes, axis=0), axis=1))])
            i = int(np.argmin(np.abs(s - p["s"])))
            d = C[i] @ np.asarray(p.get("direction_S", [0.0, 1.0, 0.0]), float)
            self.thrust_lines.append((nodes[i] + C[i] @ np.asarray(p.get("offset_S", [0.0, 0.0, 0.0]), float),
                                      p.get("share", 1.0) * d / np.linalg.norm(d)))
        self.deflections = {}

    def strip_deflection(self, deflections):
        return sum((self.gains[k] * v for k, v in deflections.items()), np.zeros(self.r.shape[0]))

    def loads_G(self, v_cm_G, omega_G, v_air_G, deflections=None):
        """(F_G, M_G about the centre of mass) of the aerodynamics for a rigid motion, controls at
        `deflections` (name -> rad; default self.deflections)."""
        delta = self.strip_deflection(self.deflections if deflections is None else deflections)
        arm = self.r - self.r_cm
        v = v_air_G[None, :] - v_cm_G[None, :] - np.cross(omega_G[None, :], arm)
        vc = np.einsum("si,si->s", v, self.e_chord)
        vn = np.einsum("si,si->s", v, self.e_normal)
        vn = vn - self.gradient * (self.main_weights @ vn[:self.n_main])          # downwash
        vn = vn + 0.5 * self.chord * (self.e_span @ omega_G)                       # 3/4-chord normalwash
        vp = vc[:, None] * self.e_chord + vn[:, None] * self.e_normal
        speed = np.linalg.norm(vp, axis=1)
        q = 0.5 * self.rho * speed ** 2
        lift = q * self.chord * self.a0 * (np.arctan2(vn, vc) - self.alpha0 + self.tau * delta) * self.width
        e_L = np.cross(vp, self.e_span) / speed[:, None]
        F = lift[:, None] * e_L + (q * self.chord * self.cd0 * self.width / speed)[:, None] * vp
        M_section = (q * self.chord ** 2 * (self.cm0 + self.cm_delta * delta) * self.width)[:, None] * self.e_span
        return F.sum(axis=0), (np.cross(arm, F) + M_section).sum(axis=0)

    def thrust_G(self, thrust):
        """(F_G, M_G about the centre of mass) of every propulsor at `thrust` N each."""
        F, M = np.zeros(3), np.zeros(3)
        for point, d in self.thrust_lines:
            F, M = F + thrust * d, M + np.cross(point - self.r_cm, thrust * d)
        return F, M

    def trim(self, u0, g, control, guess=(0.03, 0.0, 10.0)):
        """Level flight (alpha0 rad, `control` deflection rad, thrust N per propulsor): zero force
        and pitching moment about the centre of mass, gravity turned with the attitude."""
        def residual(x):
            alpha, delta, thrust = x
            F, M = self.loads_G(np.zeros(3), np.zeros(3), u0 * np.array([np.cos(alpha), 0.0, np.sin(alpha)]),
                                {control: delta})
            F_t, M_t = self.thrust_G(thrust)
            F = F + F_t + self.mass * g * np.array([np.sin(alpha), 0.0, -np.cos(alpha)])
            return np.array([F[0], F[2], (M + M_t)[1]]) / (self.mass * g)

        x = np.array(guess, float)
        for _ in range(30):
            f = residual(x)
            if np.max(np.abs(f)) < 1e-13:
                return x
            J = np.column_stack([(residual(x + e) - residual(x - e)) / 2e-7 for e in np.eye(3) * 1e-7])
            x = x - np.linalg.solve(J, f)
        raise RuntimeError(f"independent trim did not converge: {f}")

    def at_trim(self, u0, alpha0, deflections):
        """Fix the trim state for loads_S (stability axes of alpha0, controls at deflections)."""
        self.u0, self.trim_alpha, self.deflections = u0, alpha0, dict(deflections)
        self.R_GS = R_GB @ R_BS(alpha0)
        return self

    def loads_S(self, x):
        """(F_S, M_S) for the perturbation x = (u, v, w, p, q, r) in stability axes (the interface
        of VLMRigidAircraft.derivatives): moving at v_G, rotating at w_G through still air."""
        x = np.asarray(x, float)
        v_G = self.R_GS @ (np.array([self.u0, 0.0, 0.0]) + x[:3])
        w_G = self.R_GS @ x[3:]
        F, M = self.loads_G(v_G, w_G, np.zeros(3))
        return self.R_GS.T @ F, self.R_GS.T @ M
