"""Independent rigid-aircraft flight dynamics (no mbs_wing imports): the classical linear
small-perturbation equations about steady, straight, wings-level flight in stability axes, built
from dimensional stability derivatives, their modes (phugoid, short period, roll subsidence,
spiral, Dutch roll), and the derivatives of a rigid aircraft computed from the `aero` package's
steady vortex lattice by finite differences.

Equations (Etkin & Reid, "Dynamics of Flight: Stability and Control", 3rd ed., Wiley 1996,
eqs. 4.9,18 and 4.9,19, here with X_q, X_wdot and the trim pitch theta0 kept), stability axes S:
x_S forward along the trim velocity u0, y_S right, z_S down; perturbations u, v, w (m/s), p, q, r
(rad/s), Euler angles theta, phi (rad); forces X, Y, Z (N) and moments L, M, N (N m) about the
centre of mass; a derivative X_u = dX/du (N s/m) etc. Inertias in S: Ix, Iy, Iz and the product
Izx = int x z dm (the inertia tensor is [[Ix, 0, -Izx], [0, Iy, 0], [-Izx, 0, Iz]]).

Longitudinal, x = (u, w, q, theta):
    m u' - X_wdot w'          = X_u u + X_w w + X_q q - m g cos(theta0) theta
    (m - Z_wdot) w'           = Z_u u + Z_w w + (Z_q + m u0) q - m g sin(theta0) theta
    Iy q' - M_wdot w'         = M_u u + M_w w + M_q q
    theta'                    = q
Lateral-directional, x = (v, p, r, phi):
    m v'                      = Y_v v + Y_p p + (Y_r - m u0) r + m g cos(theta0) phi
    Ix p' - Izx r'            = L_v v + L_p p + L_r r
    -Izx p' + Iz r'           = N_v v + N_p p + N_r r
    phi'                      = p + tan(theta0) r
(heading psi' = r / cos(theta0) and the positions decouple and add zero roots; left out.)

Frames of the aerodynamic model: the lattice is built in the aero package's frame G (x aft, y
right, z up, the convention of aero.lattice.build_lattice_from_planform). Body axes B of flight
mechanics: x_B = -x_G (forward), y_B = y_G, z_B = -z_G (down). The trim velocity of the aircraft
lies in the x_B-z_B plane at the angle of attack alpha0 below x_B: x_S = cos(alpha0) x_B +
sin(alpha0) z_B, z_S = -sin(alpha0) x_B + cos(alpha0) z_B. Aerodynamic loads of the steady VLM
with the air velocity relative to each collocation point -(v_cm + omega x (r - r_cm)) (quasi-steady:
frozen straight wake along the trim velocity, no w-dot or unsteady terms: X_wdot = Z_wdot = M_wdot
= 0); derivatives by central differences, the loads being linear in the perturbations up to the
Kutta-Joukowski quadratic terms.

A rigid aircraft can also be built from a neutral model file (benchmarks/peers/data/*.json, e.g.
SHARPy's HALE aircraft): rigid_mass_properties (mass, centre of mass, inertia from the beam
elements and point masses), lattice_from_model (one lattice of all lifting surfaces, the elevator
rotating its surfaces as a whole) and trim_model (level-flight trim in angle of attack and elevator).
"""
from dataclasses import dataclass, field

import numpy as np

from aero.lattice import build_lattice_from_sections
from aero.vlm_steady import SteadyVLM, mean_onset


@dataclass
class RigidAircraft:
    """Mass (kg), stability-axis inertias (kg m^2), trim speed u0 (m/s), trim pitch theta0 (rad),
    gravity g (m/s^2)."""
    mass: float
    Ix: float
    Iy: float
    Iz: float
    Izx: float
    u0: float
    theta0: float = 0.0
    g: float = 9.81


@dataclass
class LongitudinalDerivatives:
    X_u: float
    X_w: float
    Z_u: float
    Z_w: float
    Z_q: float
    M_u: float
    M_w: float
    M_q: float
    X_q: float = 0.0
    X_wdot: float = 0.0
    Z_wdot: float = 0.0
    M_wdot: float = 0.0


@dataclass
class LateralDerivatives:
    Y_v: float
    Y_p: float
    Y_r: float
    L_v: float
    L_p: float
    L_r: float
    N_v: float
    N_p: float
    N_r: float


def longitudinal_matrix(ac: RigidAircraft, d: LongitudinalDerivatives):
    """State matrix (4, 4) for x = (u, w, q, theta)."""
    m, g, th = ac.mass, ac.g, ac.theta0
    E = np.array([[m, -d.X_wdot, 0, 0],
                  [0, m - d.Z_wdot, 0, 0],
                  [0, -d.M_wdot, ac.Iy, 0],
                  [0, 0, 0, 1.0]])
    F = np.array([[d.X_u, d.X_w, d.X_q, -m * g * np.cos(th)],
                  [d.Z_u, d.Z_w, d.Z_q + m * ac.u0, -m * g * np.sin(th)],
                  [d.M_u, d.M_w, d.M_q, 0],
                  [0, 0, 1.0, 0]])
    return np.linalg.solve(E, F)


def lateral_matrix(ac: RigidAircraft, d: LateralDerivatives):
    """State matrix (4, 4) for x = (v, p, r, phi)."""
    m, g, th = ac.mass, ac.g, ac.theta0
    E = np.array([[m, 0, 0, 0],
                  [0, ac.Ix, -ac.Izx, 0],
                  [0, -ac.Izx, ac.Iz, 0],
                  [0, 0, 0, 1.0]])
    F = np.array([[d.Y_v, d.Y_p, d.Y_r - m * ac.u0, m * g * np.cos(th)],
                  [d.L_v, d.L_p, d.L_r, 0],
                  [d.N_v, d.N_p, d.N_r, 0],
                  [0, 1.0, np.tan(th), 0]])
    return np.linalg.solve(E, F)


@dataclass
class Mode:
    eigenvalue: complex
    vector: np.ndarray

    @property
    def wn(self):
        return float(abs(self.eigenvalue))

    @property
    def damping_ratio(self):
        return float(-self.eigenvalue.real / abs(self.eigenvalue))


def _upper(vals, vecs):
    keep = vals.imag >= -1e-12 * (1 + np.abs(vals))
    return [Mode(complex(l), vecs[:, k]) for k, l in zip(np.flatnonzero(keep), vals[keep])]


def longitudinal_modes(A_lon):
    """{'phugoid': Mode, 'short_period': Mode}: of the two oscillatory pairs, the lower natural
    frequency is the phugoid. If the short period has split into two real roots, 'short_period'
    is a list of both (the phugoid then is the complex pair); with four real roots both are
    lists, the phugoid the two slower ones."""
    vals, vecs = np.linalg.eig(A_lon)
    modes = _upper(vals, vecs)
    osc = sorted([m for m in modes if abs(m.eigenvalue.imag) > 1e-12], key=lambda m: m.wn)
    real = [m for m in modes if abs(m.eigenvalue.imag) <= 1e-12]
    if len(osc) == 2:
        return {"phugoid": osc[0], "short_period": osc[1]}
    if len(osc) == 1 and len(real) == 2:
        return {"phugoid": osc[0], "short_period": sorted(real, key=lambda m: m.eigenvalue.real)}
    if len(real) == 4:
        real = sorted(real, key=lambda m: abs(m.eigenvalue))
        return {"phugoid": real[:2], "short_period": real[2:]}
    raise ValueError(f"longitudinal roots not of the classical form: {vals}")


def lateral_modes(A_lat):
    """{'roll': Mode, 'spiral': Mode, 'dutch_roll': Mode}: the two real roots are the roll
    subsidence (larger |lambda|) and the spiral (smaller), the oscillatory pair the Dutch roll."""
    vals, vecs = np.linalg.eig(A_lat)
    modes = _upper(vals, vecs)
    osc = [m for m in modes if abs(m.eigenvalue.imag) > 1e-12]
    real = sorted([m for m in modes if abs(m.eigenvalue.imag) <= 1e-12], key=lambda m: abs(m.eigenvalue))
    if len(osc) != 1 or len(real) != 2:
        raise ValueError(f"lateral roots not of the classical form: {vals}")
    return {"spiral": real[0], "roll": real[1], "dutch_roll": osc[0]}


def flight_modes(ac, lon, lat):
    """All five classical modes: dict label -> Mode."""
    out = longitudinal_modes(longitudinal_matrix(ac, lon))
    out.update(lateral_modes(lateral_matrix(ac, lat)))
    return out


# ---------------------------------------------------------------- derivatives from the steady VLM
R_GB = np.diag([-1.0, 1.0, -1.0])


def R_BS(alpha0):
    """Stability-axis components -> body-axis components (rotation by alpha0 about y)."""
    c, s = np.cos(alpha0), np.sin(alpha0)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def stability_axes_inertia(J_B, alpha0):
    """(Ix, Iy, Iz, Izx) in stability axes from the inertia tensor J_B (3, 3) in body axes B
    (x forward, y right, z down; products of inertia with the tensor's minus sign)."""
    R = R_BS(alpha0)
    J_S = R.T @ np.asarray(J_B, float) @ R
    return J_S[0, 0], J_S[1, 1], J_S[2, 2], -J_S[0, 2]


@dataclass
class VLMRigidAircraft:
    """A rigid aircraft made of one aero lattice (all its surfaces): loads in stability axes about
    the centre of mass r_cm_G for perturbations of the flight state. rho (kg/m^3), u0 (m/s),
    alpha0 (rad, angle of attack of the body axes), deflections {control: rad} (normals rotated,
    as SteadyVLM applies them), wake_length (m; default SteadyVLM's, 1000 mean chords), wake: the
    straight wake's direction, 'trim' (frozen along the trim velocity: the body-fixed wake of
    a classical stability-derivative lattice) or 'mean_relative_wind' (along the mean onset at
    the collocation points of each perturbed flight state, sideslip and rates included: the
    wake of mbs_wing's nonlinear steady lattice in free flight)."""
    lattice: object
    r_cm_G: np.ndarray
    u0: float
    alpha0: float
    rho: float
    deflections: dict = field(default_factory=dict)
    wake_length: float = None
    wake: str = "trim"

    def __post_init__(self):
        if self.wake not in ("trim", "mean_relative_wind"):
            raise ValueError(f"wake: 'trim' or 'mean_relative_wind', got {self.wake!r}")
        self.r_cm_G = np.asarray(self.r_cm_G, float)
        self.R_GS = R_GB @ R_BS(self.alpha0)
        v_G = self.R_GS @ np.array([self.u0, 0.0, 0.0])
        self.vlm = SteadyVLM(self.lattice, -v_G, wake_length=self.wake_length, deflections=self.deflections)

    def loads_S(self, x):
        """(F_S (3,), M_S (3,)) for the perturbation x = (u, v, w, p, q, r) in S."""
        x = np.asarray(x, float)
        v_G = self.R_GS @ (np.array([self.u0, 0.0, 0.0]) + x[:3])
        w_G = self.R_GS @ x[3:]
        r_cm = self.r_cm_G

        def onset(points_G):
            return -(v_G[None, :] + np.cross(w_G[None, :], points_G - r_cm[None, :]))

        v_onset = onset(self.lattice.colloc_G)
        vlm = self.vlm
        if self.wake == "mean_relative_wind":
            vlm = SteadyVLM(self.lattice, mean_onset(self.lattice, v_onset), wake_length=self.wake_length,
                            deflections=self.deflections)
        res = vlm.solve(v_onset, self.rho, moment_point_G=r_cm, v_ref_G=-v_G)
        return self.R_GS.T @ res.total_force_G, self.R_GS.T @ res.total_moment_G

    def derivatives(self, rel_step=1e-4, length=None):
        """(LongitudinalDerivatives, LateralDerivatives, F0_S, M0_S): central differences with
        velocity steps rel_step * u0 and rate steps rel_step * u0 / length (default: the lattice's
        largest extent)."""
        if length is None:
            pts = self.lattice.colloc_G
            length = float(np.max(pts.max(axis=0) - pts.min(axis=0)))
        h = np.array([1, 1, 1, 1 / length, 1 / length, 1 / length]) * rel_step * self.u0
        D = np.zeros((6, 6))        # rows (X, Y, Z, L, M, N), columns (u, v, w, p, q, r)
        for k in range(6):
            e = np.zeros(6)
            e[k] = h[k]
            Fp, Mp = self.loads_S(e)
            Fm, Mm = self.loads_S(-e)
            D[:, k] = np.concatenate([Fp - Fm, Mp - Mm]) / (2 * h[k])
        F0, M0 = self.loads_S(np.zeros(6))
        X, Y, Z, L, M, N = range(6)
        u, v, w, p, q, r = range(6)
        lon = LongitudinalDerivatives(X_u=D[X, u], X_w=D[X, w], X_q=D[X, q], Z_u=D[Z, u], Z_w=D[Z, w],
                                      Z_q=D[Z, q], M_u=D[M, u], M_w=D[M, w], M_q=D[M, q])
        lat = LateralDerivatives(Y_v=D[Y, v], Y_p=D[Y, p], Y_r=D[Y, r], L_v=D[L, v], L_p=D[L, p],
                                 L_r=D[L, r], N_v=D[N, v], N_p=D[N, p], N_r=D[N, r])
        return lon, lat, F0, M0


def trim_level_flight(lattice, r_cm_G, mass, u0, rho, elevator, g=9.81, alpha_guess=0.05, tol=1e-9):
    """Angle of attack alpha0 (rad) and elevator deflection (rad, control named `elevator`) with
    lift = weight and zero pitching moment about r_cm_G (thrust through the centre of mass,
    drag left unbalanced: the steady VLM has induced drag only). Newton iteration with
    finite-difference Jacobian; returns (alpha0, delta_e, VLMRigidAircraft at trim)."""
    x = np.array([alpha_guess, 0.0])

    def residual(x):
        ac = VLMRigidAircraft(lattice, r_cm_G, u0, x[0], rho, deflections={elevator: x[1]})
        F, M = ac.loads_S(np.zeros(6))
        return np.array([(F[2] + mass * g) / (mass * g), M[1] / (mass * g * 1.0)]), ac

    for _ in range(30):
        f, ac = residual(x)
        if np.max(np.abs(f)) < tol:
            return x[0], x[1], ac
        J = np.zeros((2, 2))
        for k in range(2):
            e = np.zeros(2)
            e[k] = 1e-6
            J[:, k] = (residual(x + e)[0] - residual(x - e)[0]) / 2e-6
        x = x - np.linalg.solve(J, f)
    raise RuntimeError(f"trim did not converge: residual {f}")


# ---------------------------------------------------------------- a rigid aircraft from a neutral model file
def rigid_mass_properties(model):
    """(mass kg, r_cm (3,) m, J (3, 3) kg m^2 about the centre of mass) in the model's frame from
    the neutral model data (benchmarks/peers/data/*.json): straight elements of uniform mass per
    length between their end nodes (5-point Gauss along each), their sectional inertia per length
    (B frame, rotated to the model frame) and the lumped masses (point masses at their nodes plus
    their own inertia)."""
    nodes = np.asarray(model["nodes_A_m"], float)
    el = model["elements"]
    conn = np.asarray(el["connectivity"], int)
    mass_B = np.asarray(el["mass_per_length_B"], float)
    delta = np.asarray(el["frame_of_reference_delta_A"], float)
    xg, wg = np.polynomial.legendre.leggauss(5)
    xg, wg = 0.5 * (xg + 1), 0.5 * wg
    points, masses, J = [], [], np.zeros((3, 3))
    for e, (n1, n2, _) in enumerate(conn):
        r1, r2 = nodes[n1], nodes[n2]
        L = np.linalg.norm(r2 - r1)
        m_bar = mass_B[e, 0, 0]
        for x, w in zip(xg, wg):
            points.append(r1 + x * (r2 - r1))
            masses.append(m_bar * L * w)
        x_B = (r2 - r1) / L
        y_B = delta[e, 0] - np.dot(delta[e, 0], x_B) * x_B
        y_B /= np.linalg.norm(y_B)
        C = np.column_stack([x_B, y_B, np.cross(x_B, y_B)])
        J += C @ mass_B[e, 3:, 3:] @ C.T * L
    for lm in model["lumped_masses"]:
        points.append(nodes[lm["node"]] + np.asarray(lm["position_B_m"], float))
        masses.append(lm["mass_kg"])
        J += np.asarray(lm["inertia_B_kgm2"], float)
    points, masses = np.array(points), np.array(masses)
    m = masses.sum()
    r_cm = masses @ points / m
    d = points - r_cm
    J += np.einsum("k,kij->ij", masses, np.einsum("ki,ki->k", d, d)[:, None, None] * np.eye(3)
                   - np.einsum("ki,kj->kij", d, d))
    return float(m), r_cm, J


def lattice_from_model(model, elevator_rad=0.0, n_chordwise=None, tip_inset=0.0):
    """Rigid lattice (aero frame G = the model frame: x aft, y right, z up) of the model's lifting
    surfaces: stations at the surface's beam nodes in span order, flat sections with the chord
    along +x, the surface's normal +z (+y for a vertical surface), the reference axis at the
    elastic-axis fraction. The control surface named 'elevator...' rotates its surfaces as a whole
    (all-moving) about the hinge line by elevator_rad, positive trailing edge down."""
    nodes = np.asarray(model["nodes_A_m"], float)
    hinge = {}
    for cs in model["control_surfaces"]:
        if cs["name"].startswith("elevator"):
            for s in cs["surfaces"]:
                hinge[s] = cs["hinge_coord_from_elastic_axis_over_chord"]
    rs, ecs, ens, cs_, rfs, Ms, names = [], [], [], [], [], [], []
    for surf in model["lifting_surfaces"]:
        r = nodes[surf["span_nodes"]]
        span_dir = r[-1] - r[0]
        vertical = abs(span_dir[2]) > abs(span_dir[1])
        order = np.argsort(r[:, 2] if vertical else r[:, 1])
        r = r[order]
        n = r.shape[0]
        c, f = surf["chord_m"], surf["elastic_axis_fraction"]
        e_c = np.tile([1.0, 0.0, 0.0], (n, 1))
        if vertical:
            e_n = np.tile([0.0, 1.0, 0.0], (n, 1))
        else:
            # section normal perpendicular to the local span in the y-z plane (dihedral)
            t = np.gradient(r, axis=0)
            t[:, 0] = 0.0
            t /= np.linalg.norm(t, axis=1)[:, None]
            e_n = np.cross(np.array([1.0, 0.0, 0.0])[None, :], t)
            e_n *= np.sign(e_n[:, 2])[:, None]
        if surf["name"] in hinge and elevator_rad:
            h = r + (hinge[surf["name"]] * c) * e_c          # hinge points on the chord line
            ca, sa = np.cos(elevator_rad), np.sin(elevator_rad)
            e_c_new = ca * e_c - sa * e_n                    # trailing edge down
            e_n = sa * e_c + ca * e_n
            r = h + np.einsum("ij,ij->i", r - h, e_c)[:, None] * e_c_new
            e_c = e_c_new
        rs.append(r)
        ecs.append(e_c)
        ens.append(e_n)
        cs_.append(np.full(n, c))
        rfs.append(np.full(n, f))
        Ms.append(int(n_chordwise or surf["chordwise_panels"]))
        names.append(surf["name"])
    return build_lattice_from_sections(rs, ecs, ens, cs_, rfs, Ms, name=names, tip_inset=tip_inset)


def trim_model(model, u0, rho, g=9.81, wake_length=None, tol=1e-10, wake="trim"):
    """Level-flight trim of the rigid model: angle of attack and all-moving elevator for
    lift = weight and zero pitching moment about the centre of mass (thrust through the centre
    of mass, drag not balanced); wake: VLMRigidAircraft's. Returns (alpha0, elevator,
    VLMRigidAircraft, mass, r_cm, J)."""
    mass, r_cm, J = rigid_mass_properties(model)
    x = np.array([0.05, 0.0])

    def residual(x):
        ac = VLMRigidAircraft(lattice_from_model(model, x[1]), r_cm, u0, x[0], rho, wake_length=wake_length,
                              wake=wake)
        F, M = ac.loads_S(np.zeros(6))
        return np.array([(F[2] + mass * g) / (mass * g), M[1] / (mass * g)]), ac

    for _ in range(30):
        f, ac = residual(x)
        if np.max(np.abs(f)) < tol:
            return x[0], x[1], ac, mass, r_cm, J
        Jac = np.zeros((2, 2))
        for k in range(2):
            e = np.zeros(2)
            e[k] = 1e-6
            Jac[:, k] = (residual(x + e)[0] - residual(x - e)[0]) / 2e-6
        x = x - np.linalg.solve(Jac, f)
    raise RuntimeError(f"trim did not converge: residual {f}")
