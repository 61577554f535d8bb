"""Rigid limit of the full-span Helios flying wing: its linear flight modes with the section
stiffness x 1e4 (quasi-steady strip theory without added mass) against the classical rigid-aircraft
stability-derivative model of tests/independent_rigid_aircraft.py (Etkin & Reid's small-perturbation
equations, verified there against the 747), whose derivatives come from an independent quasi-steady
strip model written here from the case file's numbers (no mbs_wing code): geometry, mass
properties, strip loads, pod drag, thrust and the level-flight trim."""
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from independent_rigid_aircraft import (R_BS, R_GB, RigidAircraft, VLMRigidAircraft, lateral_matrix, lateral_modes,
                                        longitudinal_matrix, longitudinal_modes, stability_axes_inertia)

CASE = Path(__file__).resolve().parents[1] / "cases" / "flying_wing.toml"
STIFFNESS_FACTOR = 1e4
MIRROR = np.diag([1.0, -1.0, 1.0])


# ---------------------------------------------------------------- independent model of the case file's aircraft
def _axis(raw):
    """Full-span nodes (n, 3) and node frames (n, 3, 3) [axis, toward the leading edge, normal]:
    the half member's straight segments mirrored (left tip -> right tip), bisector tangents at
    kinks."""
    m = raw["members"]["half_wing"]
    points, directions = [np.zeros(3)], []
    for seg in m["segments"]:
        d = np.asarray(seg["direction_G"], float)
        d /= np.linalg.norm(d)
        for _ in range(seg["elements"]):
            points.append(points[-1] + d * seg["length"] / seg["elements"])
            directions.append(d)
    right, d_right = np.array(points), np.array(directions)
    nodes = np.vstack([(right[::-1] @ MIRROR)[:-1], right])
    element_dir = np.vstack([-(d_right[::-1] @ MIRROR), d_right])
    tangents = np.vstack([element_dir[:1], element_dir[:-1] + element_dir[1:], element_dir[-1:]])
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    chord = np.asarray(m["chord_direction_G"], float)
    y = -(chord - (tangents @ chord)[:, None] * tangents)
    y /= np.linalg.norm(y, axis=1)[:, None]
    return nodes, np.stack([tangents, y, np.cross(tangents, y)], axis=2)


class StripRigidAircraft:
    """Quasi-steady strip theory of a rigid aircraft: per strip (element) lift
    1/2 rho |v_p|^2 c a0 (alpha - alpha0 + tau delta) normal to the in-plane relative velocity v_p
    with alpha from the normalwash at the 3/4-chord point (pitch rate about the strip axis),
    profile drag along v_p, cm0 + cm_delta delta about the quarter chord; pod drag
    1/2 rho |v| S cd v at the pod points; loads about the centre of mass in stability axes for
    perturbations x = (u, v, w, p, q, r) (the interface of VLMRigidAircraft.derivatives)."""

    def __init__(self, raw, u0, alpha0, flap):
        aero, strip = raw["aero"], raw["aero"]["strip"]
        nodes, C = _axis(raw)
        self.rho, self.u0, self.alpha0, self.flap = aero["density"], u0, alpha0, flap
        self.c = aero["chord"]
        self.a0, self.cm0, self.cd0 = strip["lift_slope"], strip["cm0"], strip["cd0"]
        self.tau, self.cm_delta = strip["flap_effectiveness"], strip["flap_cm"]
        self.r = 0.5 * (nodes[:-1] + nodes[1:])
        self.width = np.linalg.norm(np.diff(nodes, axis=0), axis=1)
        mid = [C[k] @ Rotation.from_rotvec(0.5 * Rotation.from_matrix(C[k].T @ C[k + 1]).as_rotvec()).as_matrix()
               for k in range(len(nodes) - 1)]
        self.e_span = np.array([R[:, 0] for R in mid])
        self.e_chord = -np.array([R[:, 1] for R in mid])            # leading -> trailing edge
        self.e_normal = np.array([R[:, 2] for R in mid])
        # quarter-chord reference axis = aerodynamic centre; 3/4-chord point half a chord aft
        self.xi_rn = 0.5 * self.c
        self.mass, self.r_cm, self.J_G, self.drag_points = mass_properties(raw, nodes, C)
        self.R_GS = R_GB @ R_BS(alpha0)

    def loads_G(self, v_cm_G, omega_G, v_air_G):
        """(F_G, M_G about the centre of mass) of the aerodynamics for a rigid motion."""
        arm = self.r - self.r_cm
        v = v_air_G[None, :] - v_cm_G[None, :] - np.cross(omega_G[None, :], arm)
        vc = np.einsum("si,si->s", v, self.e_chord)
        vn = np.einsum("si,si->s", v, self.e_normal) + self.xi_rn * (self.e_span @ omega_G)
        vp = vc[:, None] * self.e_chord + vn[:, None] * self.e_normal
        speed = np.linalg.norm(vp, axis=1)
        q = 0.5 * self.rho * speed ** 2
        lift = q * self.c * self.a0 * (np.arctan2(vn, vc) + self.tau * self.flap) * self.width
        e_L = np.cross(vp, self.e_span) / speed[:, None]
        F = lift[:, None] * e_L + (q * self.c * self.cd0 * self.width / speed)[:, None] * vp
        M_section = (q * self.c ** 2 * (self.cm0 + self.cm_delta * self.flap) * self.width)[:, None] * self.e_span
        F_total, M_total = F.sum(axis=0), (np.cross(arm, F) + M_section).sum(axis=0)
        for point, area in self.drag_points:
            a = point - self.r_cm
            w = v_air_G - v_cm_G - np.cross(omega_G, a)
            D = 0.5 * self.rho * np.linalg.norm(w) * area * w
            F_total, M_total = F_total + D, M_total + np.cross(a, D)
        return F_total, M_total

    def loads_S(self, x):
        x = np.asarray(x, float)
        v_G = self.R_GS @ (np.array([self.u0, 0.0, 0.0]) + x[:3])    # aircraft velocity
        w_G = self.R_GS @ x[3:]
        F, M = self.loads_G(v_G, w_G, np.zeros(3))     # moving at v_G, rotating at w_G through still air
        return self.R_GS.T @ F, self.R_GS.T @ M


def mass_properties(raw, nodes, C):
    """(mass kg, centre of mass (3,), inertia about it in G (3, 3), pod drag points [(r_G, S cd)])
    of the full-span aircraft: beam elements (rod + section inertia), pods, body."""
    sec = raw["sections"]["wing"]
    J_S = np.diag([sec["inertia_x"], sec["inertia_flat"], sec["inertia_chord"]])
    items = []                                                 # (mass, position, inertia about own cg in G)
    for k in range(len(nodes) - 1):
        L = np.linalg.norm(nodes[k + 1] - nodes[k])
        t = (nodes[k + 1] - nodes[k]) / L
        m = sec["mass_per_length"] * L
        R = C[k] @ Rotation.from_rotvec(0.5 * Rotation.from_matrix(C[k].T @ C[k + 1]).as_rotvec()).as_matrix()
        J_rod = m * L ** 2 / 12 * (np.eye(3) - np.outer(t, t))
        items.append((m, 0.5 * (nodes[k] + nodes[k + 1]), J_rod + R @ J_S @ R.T * L))
    down = np.array([0.0, 0.0, -0.9144])                      # the pods hang 3 ft below the axis (case comments)
    n_mid = len(nodes) // 2
    side = [i for i in range(len(nodes)) if abs(abs(nodes[i, 1]) - 24.384) < 1e-9]
    pods = {p["name"]: p["mass"] for p in raw["point_masses"]}
    items.append((2 * pods["centre_pod"], nodes[n_mid] + down, np.zeros((3, 3))))
    items += [(pods["side_pod"], nodes[i] + down, np.zeros((3, 3))) for i in side]
    root = raw["root"]
    items.append((2 * root["mass"], nodes[n_mid], 2 * np.asarray(root["inertia_G"], float)))
    mass = sum(m for m, _, _ in items)
    r_cm = sum(m * r for m, r, _ in items) / mass
    J = sum(J0 + m * ((r - r_cm) @ (r - r_cm) * np.eye(3) - np.outer(r - r_cm, r - r_cm)) for m, r, J0 in items)
    area = {round(d["s"], 3): d["area"] * d["cd"] for d in raw["flight"]["drag_points"]}
    drags = [(nodes[n_mid] + down, area[0.0])] + [(nodes[i] + down, area[24.384]) for i in side]
    return mass, r_cm, J, drags


def trim(raw, u0, g, aircraft=StripRigidAircraft):
    """Level flight: (alpha0, flap, thrust per propeller) with zero force and pitching moment about
    the centre of mass; 5 propellers along -x_G on the reference axis (z_G = 0: the flat part).
    aircraft: the class of the aerodynamic model (StripRigidAircraft's constructor and loads_G)."""
    props = 5

    def residual(x):
        alpha, flap, thrust = x
        ac = aircraft(raw, u0, alpha, flap)
        F, M = ac.loads_G(np.zeros(3), np.zeros(3), u0 * np.array([np.cos(alpha), 0.0, np.sin(alpha)]))
        F = F + ac.mass * g * np.array([np.sin(alpha), 0.0, -np.cos(alpha)]) + props * thrust * np.array([-1.0, 0, 0])
        M = M + np.cross(np.array([0.0, 0.0, 0.0]) - ac.r_cm, props * thrust * np.array([-1.0, 0, 0]))
        return np.array([F[0], F[2], M[1]]) / (ac.mass * g)

    x = np.array([0.05, 0.1, 37.0])
    for _ in range(30):
        f = residual(x)
        if np.max(np.abs(f)) < 1e-12:
            return x
        J = np.column_stack([(residual(x + e) - residual(x - e)) / 2e-7 for e in np.eye(3) * 1e-7])
        x = x - np.linalg.solve(J, f)
    raise RuntimeError(f"independent trim did not converge: {f}")


@pytest.fixture(scope="module")
def independent():
    raw = tomllib.loads(CASE.read_text())
    u0, g = raw["flight"]["conditions"][0]["speed"], raw["flight"]["gravity"]
    alpha0, flap, thrust = trim(raw, u0, g)
    ac = StripRigidAircraft(raw, u0, alpha0, flap)
    span = np.ptp(ac.r[:, 1])
    lon, lat, _, _ = VLMRigidAircraft.derivatives(ac, rel_step=1e-5, length=span)
    J_B = R_GB.T @ ac.J_G @ R_GB
    Ix, Iy, Iz, Izx = stability_axes_inertia(J_B, alpha0)
    # theta0: the pitch of the stability axes (x_S along the flight path) above the horizon, the
    # flight-path angle: 0 in level flight (not the body's pitch attitude alpha0)
    rigid = RigidAircraft(mass=ac.mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=u0, theta0=0.0, g=g)
    modes = longitudinal_modes(longitudinal_matrix(rigid, lon))
    modes.update(lateral_modes(lateral_matrix(rigid, lat)))
    return {"alpha": alpha0, "flap": flap, "thrust": thrust,
            "modes": {k: m if isinstance(m, list) else m.eigenvalue for k, m in modes.items()}}


@pytest.fixture(scope="module")
def stiffened():
    from mbs_wing.analyses.flight_modes import flight_point
    from mbs_wing.pipeline import load_case
    case = load_case(CASE).with_strip_unsteady("quasi_steady", "test")
    case.data["aero"]["strip"]["added_mass"] = False
    full = case.for_analysis({"full_span": True})
    return flight_point(full, full.flight_spec().conditions[0], {"max_frequency": 50.0},
                        stiffness_factor=STIFFNESS_FACTOR)


def _error(independent, stiffened, mode):
    lam = independent["modes"][mode]
    if mode == "short_period":
        # overdamped: two real roots (-11.35 and -0.706 1/s). The slower one has more forward speed
        # than pitch / plunge in its kinetic energy, so mbs-wing labels no short period: compare
        # the nearest eigenvalues of the stiffened aircraft
        assert stiffened["modes"]["short_period"] is None
        eig = np.array([complex(e[0], e[1]) for e in stiffened["eigenvalues"]])
        return max(np.min(np.abs(eig - m.eigenvalue)) / abs(m.eigenvalue) for m in lam)
    got = stiffened["modes"][mode]
    assert got is not None, mode
    return abs(complex(*got) - lam) / abs(lam)


def test_independent_and_stiffened_trims_agree(independent, stiffened):
    # measured alpha 4e-5, flap 4e-4, thrust 1e-4 (the same at stiffness x 1e3: not the wing's
    # bending, tip 0.02 mm at x 1e4)
    t = stiffened["trim"]
    assert t["alpha"] == pytest.approx(independent["alpha"], rel=2e-3)
    assert t["flap"] == pytest.approx(independent["flap"], rel=2e-3)
    assert t["thrust"] == pytest.approx(independent["thrust"], rel=2e-3)


# measured errors at stiffness x 1e4 (x 1e3 in brackets): phugoid 0.032 % (0.024 %), short period
# (the worse of its two real roots) 0.013 % (0.010 %), roll subsidence 0.017 % (0.014 %), spiral
# 0.002 % (0.017 %), Dutch roll 0.001 % (0.004 %). The linearisation's rigid-body columns are those
# of the trimmed state in equilibrium (linear.rigid_body_tangent): the stiff trim is left with a
# nodal residual of 1.1 N (the static Newton's tolerance on a stiff structure), which a rigid
# motion would turn into 0.3 % of the rolling stiffness on the rigid motions (then the phugoid
# 0.24 %, the spiral 0.50 %). Tolerances a few times those.
TOLERANCE = {"phugoid": 1e-3, "short_period": 5e-4, "roll": 5e-4, "spiral": 1e-4, "dutch_roll": 5e-5}


@pytest.mark.parametrize("mode", list(TOLERANCE))
def test_rigid_limit_flight_modes_within_1_percent(independent, stiffened, mode):
    # acceptance: within 1 % of the rigid-aircraft stability-derivative model
    assert _error(independent, stiffened, mode) < TOLERANCE[mode]
