"""Checks of the independent rigid-aircraft model (tests/independent_rigid_aircraft.py): the
state matrices against a textbook example and an independent nonlinear rigid-body model, and the
VLM-derived derivatives of a planar wing against lifting-line theory."""
import json
from pathlib import Path

import numpy as np
import pytest

from aero.lattice import ControlSurface, build_lattice_from_planform, build_lattice_from_sections
from independent_rigid_aircraft import (R_GB, LateralDerivatives, LongitudinalDerivatives, RigidAircraft,
                                        VLMRigidAircraft, flight_modes, lateral_matrix, longitudinal_matrix,
                                        lateral_modes, longitudinal_modes, rigid_mass_properties, stability_axes_inertia,
                                        trim_level_flight, trim_model)

FT = 0.3048

# Etkin & Reid, "Dynamics of Flight: Stability and Control", 3rd ed. (Wiley, 1996), sec. 6.2,
# the Boeing 747 in cruise (40 000 ft, u0 = 774 ft/s = 235.9 m/s, W = 2.83176e6 N,
# Iy = 0.449e8 kg m^2), dimensional derivatives of its Table 6.1 (SI, stability axes).
B747 = RigidAircraft(mass=2.83176e6 / 9.81, Ix=0.0, Iy=0.449e8, Iz=0.0, Izx=0.0, u0=235.9, g=9.81)
B747_LON = LongitudinalDerivatives(X_u=-1.982e3, X_w=4.025e3, Z_u=-2.595e4, Z_w=-9.030e4, Z_q=-4.524e5,
                                   Z_wdot=1.909e3, M_u=1.593e4, M_w=-1.563e5, M_q=-1.521e7, M_wdot=-1.702e4)
# its state matrix as printed there (English units: ft, s; rows u, w, q, theta)
B747_A_PRINTED = np.array([[-0.006868, 0.01395, 0, -32.2],
                           [-0.09055, -0.3151, 773.98, 0],
                           [0.0001187, -0.001026, -0.4285, 0],
                           [0, 0, 1, 0]])
# and its roots: short period -0.3719 +- 0.8875 i, phugoid -0.003289 +- 0.06723 i
B747_SHORT_PERIOD = complex(-0.3719, 0.8875)
B747_PHUGOID = complex(-0.003289, 0.06723)


def to_feet(A_SI):
    """The longitudinal matrix in the units of the printed one: rows/columns u, w in ft/s."""
    s = np.diag([1 / FT, 1 / FT, 1.0, 1.0])
    return s @ A_SI @ np.linalg.inv(s)


def test_b747_longitudinal_matrix_matches_the_printed_one():
    # Entries from the table's 4-digit derivatives agree with the printed matrix to 0.13 %
    # (largest: M_w row, -0.0010247 against -0.001026); tolerance 0.3 %.
    A = to_feet(longitudinal_matrix(B747, B747_LON))
    nz = B747_A_PRINTED != 0
    rel = np.abs(A[nz] / B747_A_PRINTED[nz] - 1)
    assert rel.max() < 3e-3, rel
    assert np.all(A[~nz] == 0)


def test_b747_longitudinal_roots_match_the_published_roots():
    modes = longitudinal_modes(longitudinal_matrix(B747, B747_LON))
    sp, ph = modes["short_period"].eigenvalue, modes["phugoid"].eigenvalue
    # measured from the table: short period -0.37168 +- 0.88692 i (0.06 % / 0.07 %), phugoid
    # -0.0032889 +- 0.067202 i (0.003 % / 0.04 %); tolerance 0.2 % (rounding of the table)
    for got, ref in ((sp, B747_SHORT_PERIOD), (ph, B747_PHUGOID)):
        assert got.real == pytest.approx(ref.real, rel=2e-3)
        assert got.imag == pytest.approx(ref.imag, rel=2e-3)
    # the printed matrix itself gives the printed roots to their last digit
    printed = longitudinal_modes(B747_A_PRINTED)
    assert printed["short_period"].eigenvalue.real == pytest.approx(-0.3719, abs=6e-5)
    assert printed["short_period"].eigenvalue.imag == pytest.approx(0.8875, abs=6e-5)
    assert printed["phugoid"].eigenvalue.real == pytest.approx(-0.003289, abs=6e-7)
    assert printed["phugoid"].eigenvalue.imag == pytest.approx(0.06723, abs=6e-6)


# ---------------------------------------------------------------- independent nonlinear rigid body
def nonlinear_rigid_body_rates(ac, lon, lat, X0, Z0):
    """f(x) of the nonlinear 6-DOF rigid body in stability axes (x = u_abs, v, w, p, q, r, phi,
    theta, psi; Newton-Euler in the rotating axes, 3-2-1 Euler angles, gravity along the inertial
    down axis), loaded by the trim forces (X0, Z0) plus forces linear in the perturbations with
    the given derivatives (no w-dot terms): an independent path to the small-perturbation matrices."""
    m, g = ac.mass, ac.g
    J = np.array([[ac.Ix, 0, -ac.Izx], [0, ac.Iy, 0], [-ac.Izx, 0, ac.Iz]])

    def f(x):
        u, v, w, p, q, r, phi, th, psi = x
        du = u - ac.u0
        X = X0 + lon.X_u * du + lon.X_w * w + lon.X_q * q
        Z = Z0 + lon.Z_u * du + lon.Z_w * w + lon.Z_q * q
        M = lon.M_u * du + lon.M_w * w + lon.M_q * q
        Y = lat.Y_v * v + lat.Y_p * p + lat.Y_r * r
        L = lat.L_v * v + lat.L_p * p + lat.L_r * r
        N = lat.N_v * v + lat.N_p * p + lat.N_r * r
        grav = m * g * np.array([-np.sin(th), np.cos(th) * np.sin(phi), np.cos(th) * np.cos(phi)])
        V, W = np.array([u, v, w]), np.array([p, q, r])
        dV = (np.array([X, Y, Z]) + grav) / m - np.cross(W, V)
        dW = np.linalg.solve(J, np.array([L, M, N]) - np.cross(W, J @ W))
        dphi = p + (q * np.sin(phi) + r * np.cos(phi)) * np.tan(th)
        dth = q * np.cos(phi) - r * np.sin(phi)
        dpsi = (q * np.sin(phi) + r * np.cos(phi)) / np.cos(th)
        return np.concatenate([dV, dW, [dphi, dth, dpsi]])
    return f


def test_state_matrices_equal_the_linearised_nonlinear_rigid_body():
    # a climbing aircraft (theta0 = 0.1 rad) with a product of inertia and every derivative set
    ac = RigidAircraft(mass=1200.0, Ix=1500.0, Iy=3000.0, Iz=4000.0, Izx=-150.0, u0=60.0, theta0=0.1)
    lon = LongitudinalDerivatives(X_u=-30.0, X_w=25.0, X_q=-40.0, Z_u=-400.0, Z_w=-3000.0, Z_q=-5000.0,
                                  M_u=20.0, M_w=-800.0, M_q=-9000.0)
    lat = LateralDerivatives(Y_v=-300.0, Y_p=-50.0, Y_r=200.0, L_v=-500.0, L_p=-12000.0, L_r=3000.0,
                             N_v=900.0, N_p=-1500.0, N_r=-5000.0)
    m, g = ac.mass, ac.g
    f = nonlinear_rigid_body_rates(ac, lon, lat, X0=m * g * np.sin(ac.theta0), Z0=-m * g * np.cos(ac.theta0))
    x0 = np.array([ac.u0, 0, 0, 0, 0, 0, 0, ac.theta0, 0.0])
    assert np.max(np.abs(f(x0))) < 1e-12          # steady climb
    J = np.zeros((9, 9))
    for k in range(9):
        e = np.zeros(9)
        e[k] = 1e-6
        J[:, k] = (f(x0 + e) - f(x0 - e)) / 2e-6
    lon_idx = [0, 2, 4, 7]
    lat_idx = [1, 3, 5, 6]
    # decoupled, and each block equal to the small-perturbation matrix (central differences of a
    # smooth function: measured agreement 2e-11 relative; tolerance 1e-7, the step 1e-6)
    assert np.max(np.abs(J[np.ix_(lon_idx, lat_idx)])) < 1e-8
    assert np.max(np.abs(J[np.ix_(lat_idx, lon_idx)])) < 1e-8
    A_lon, A_lat = longitudinal_matrix(ac, lon), lateral_matrix(ac, lat)
    np.testing.assert_allclose(J[np.ix_(lon_idx, lon_idx)], A_lon, rtol=1e-7, atol=1e-7 * np.abs(A_lon).max())
    np.testing.assert_allclose(J[np.ix_(lat_idx, lat_idx)], A_lat, rtol=1e-7, atol=1e-7 * np.abs(A_lat).max())
    modes = flight_modes(ac, lon, lat)
    assert set(modes) == {"phugoid", "short_period", "roll", "spiral", "dutch_roll"}


def test_stability_axes_inertia_rotation():
    # a body inertia tensor rotated into stability axes by alpha: Ix + Iz and Iy are invariant,
    # and rotating back recovers the tensor (independent check through the rotation matrix)
    J_B = np.array([[1500.0, 0, 120.0], [0, 3000.0, 0], [120.0, 0, 4000.0]])
    a = 0.08
    Ix, Iy, Iz, Izx = stability_axes_inertia(J_B, a)
    assert Ix + Iz == pytest.approx(1500.0 + 4000.0)
    assert Iy == 3000.0
    c, s = np.cos(a), np.sin(a)
    R = np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])
    J_S = np.array([[Ix, 0, -Izx], [0, Iy, 0], [-Izx, 0, Iz]])
    np.testing.assert_allclose(R @ J_S @ R.T, J_B, atol=1e-9)


# ---------------------------------------------------------------- VLM derivatives of a planar wing
def elliptic_wing(aspect_ratio, span=10.0, n_stations=61, n_chordwise=4):
    """Elliptic planform, straight quarter-chord line, cosine-spaced stations (the tip chords
    clipped at 1e-3 of the root chord, the lattice needing a positive chord)."""
    c0 = 4 * span / (np.pi * aspect_ratio)
    y = 0.5 * span * np.cos(np.linspace(np.pi, 0, n_stations))
    c = np.maximum(c0 * np.sqrt(np.clip(1 - (2 * y / span) ** 2, 0, None)), 1e-3 * c0)
    lattice = build_lattice_from_planform(y, c, n_chordwise, le_x=0.25 * (c0 - c), ref_fraction=0.25)
    return lattice, c0, np.pi * span * c0 / 4


def wing_coefficients(aspect_ratio, span=10.0):
    lattice, c0, S = elliptic_wing(aspect_ratio, span)
    u0, rho = 10.0, 1.2
    q = 0.5 * rho * u0 ** 2
    lon, lat, F0, M0 = VLMRigidAircraft(lattice, [0.25 * c0, 0, 0], u0, 0.0, rho).derivatives()
    CL_alpha = -lon.Z_w * u0 / (q * S)                   # alpha = w / u0, lift = -Z
    Cl_p = lat.L_p * (2 * u0 / span) / (q * S * span)    # per p b / (2 u0)
    return CL_alpha, Cl_p, lon, lat


@pytest.mark.parametrize("aspect_ratio, tol_cla, tol_clp", [(40.0, 6e-3, 1.6e-2), (80.0, 2e-3, 6e-3)])
def test_planar_wing_derivatives_tend_to_lifting_line(aspect_ratio, tol_cla, tol_clp):
    """Prandtl's lifting line on an elliptic wing with the thin-aerofoil slope 2 pi (Fourier
    solution, e.g. Anderson, Fundamentals of Aerodynamics, sec. 5.3): CL_alpha = 2 pi A / (A + 2);
    antisymmetric incidence p y / u0 excites only the second sine term, A_2 = -p_hat / (A + 4)
    (p_hat = p b / 2 u0), so Cl_p = -pi A / (4 (A + 4)). The lattice is a lifting-surface model,
    below lifting line by a chord effect that vanishes as A grows: measured CL_alpha -0.27 % /
    -0.087 %, Cl_p -0.81 % / -0.27 % at A = 40 / 80 (-0.95 % / -2.5 % at A = 20); tolerances
    about twice these."""
    A = aspect_ratio
    CL_alpha, Cl_p, lon, lat = wing_coefficients(A)
    assert CL_alpha == pytest.approx(2 * np.pi * A / (A + 2), rel=tol_cla)
    assert Cl_p == pytest.approx(-np.pi * A / (4 * (A + 4)), rel=tol_clp)
    # symmetric planar wing at zero incidence: no side force or yaw from sideslip or yaw rate
    assert abs(lat.Y_v) < 1e-9 and abs(lat.N_r) < 1e-9


def test_rolling_equals_antisymmetric_twist():
    """Quasi-steady roll rate p is the same normalwash as a linear antisymmetric twist p y / u0:
    the rolling moment from the rate path equals that of a twisted wing (geometry path) to first
    order (measured 0.07 % at p_hat = 1e-3, the twisted normals' chordwise tilt; tolerance 0.3 %)."""
    A, span, u0, rho = 20.0, 10.0, 10.0, 1.2
    lattice, c0, S = elliptic_wing(A, span)
    p = 1e-3 * 2 * u0 / span
    rate = VLMRigidAircraft(lattice, [0.25 * c0, 0, 0], u0, 0.0, rho).loads_S([0, 0, 0, p, 0, 0])[1][0]
    y = 0.5 * span * np.cos(np.linspace(np.pi, 0, 61))
    c = np.maximum(c0 * np.sqrt(np.clip(1 - (2 * y / span) ** 2, 0, None)), 1e-3 * c0)
    # twist nose-up positive; p > 0 (right wing down) raises the incidence of the right wing (y > 0)
    twisted = build_lattice_from_planform(y, c, 4, le_x=0.25 * (c0 - c), ref_fraction=0.25, twist=p * y / u0)
    geo = VLMRigidAircraft(twisted, [0.25 * c0, 0, 0], u0, 0.0, rho).loads_S(np.zeros(6))[1][0]
    assert rate < 0
    assert rate == pytest.approx(geo, rel=3e-3)


def test_yaw_rate_on_a_distant_fin_follows_pistolesi():
    """A fin alone, its quarter-chord line 10 m behind the centre of mass: a yaw rate r moves it
    sideways at r x, varying along its chord; by Pistolesi's theorem (thin aerofoil: the lift of a
    linearly varying normalwash is that of its value at the 3/4-chord point; Katz & Plotkin, Low-Speed
    Aerodynamics, 2nd ed., sec. 5.4) Y_r / Y_v = -x_3/4, and the load acts at the quarter chord,
    N_v / Y_v = -x_1/4 (flight axes: the fin aft at x = -x). Measured 0.05 % / 0.06 % (finite span);
    tolerance 0.3 %."""
    chord, height, n = 0.5, 2.5, 11
    r_ref = np.stack([np.full(n, 10.0), np.zeros(n), np.linspace(0.0, height, n)], axis=1)
    lattice = build_lattice_from_sections(r_ref, np.tile([1.0, 0, 0], (n, 1)), np.tile([0, 1.0, 0], (n, 1)),
                                          np.full(n, chord), 0.25, 4, tip_inset=0.0)
    lon, lat, F0, M0 = VLMRigidAircraft(lattice, [0.0, 0.0, height / 2], 10.0, 0.0, 1.225).derivatives()
    assert lat.Y_r / lat.Y_v == pytest.approx(-(10.0 + 0.5 * chord), rel=3e-3)
    assert lat.N_v / lat.Y_v == pytest.approx(-10.0, rel=3e-3)


# ---------------------------------------------------------------- a conventional rigid aircraft
def small_aircraft_lattice():
    """Wing (span 10 m, chord 1 m, 3 deg dihedral), tail plane 5 m aft (span 3 m, chord 0.6 m,
    elevator aft of 70 % chord), fin above the tail root (height 1.5 m, chord 0.8 m); frame G
    (x aft, y right, z up), reference axes at the quarter chords, one lattice."""
    dihedral = np.radians(3.0)
    y_w = np.linspace(-5.0, 5.0, 21)
    gam = dihedral * np.sign(y_w)
    wing_r = np.stack([np.full(21, 0.25), y_w, np.abs(y_w) * np.tan(dihedral)], axis=1)
    wing_n = np.stack([np.zeros(21), -np.sin(gam), np.cos(gam)], axis=1)
    y_t = np.linspace(-1.5, 1.5, 9)
    tail_r = np.stack([np.full(9, 5.15), y_t, np.zeros(9)], axis=1)
    fin_r = np.stack([np.full(7, 5.2), np.zeros(7), np.linspace(0.0, 1.5, 7)], axis=1)
    along_x = [np.tile([1.0, 0, 0], (n, 1)) for n in (21, 9, 7)]
    return build_lattice_from_sections(
        [wing_r, tail_r, fin_r], along_x,
        [wing_n, np.tile([0, 0, 1.0], (9, 1)), np.tile([0, 1.0, 0], (7, 1))],
        [np.full(21, 1.0), np.full(9, 0.6), np.full(7, 0.8)],
        [0.25, 0.25, 0.25], [4, 4, 4], name=["wing", "tail", "fin"],
        control_surfaces=[ControlSurface("elevator", 0.7, (0, 8), surface=1)])


def test_conventional_aircraft_modes_are_classical():
    """Trimmed rigid wing + tail plane + fin: its VLM derivatives have the signs of a statically
    stable aircraft (Etkin & Reid ch. 2, 5: M_w < 0, N_v > 0, L_v < 0 with dihedral, damping in
    p, q, r), the longitudinal and lateral sets decouple (mirror symmetry), and the five modes come
    out in their classical form with the known dominant content."""
    lattice = small_aircraft_lattice()
    mass, u0, rho = 150.0, 20.0, 1.225
    r_cm = np.array([0.45, 0.0, 0.0])
    alpha0, delta_e, ac_vlm = trim_level_flight(lattice, r_cm, mass, u0, rho, "elevator")
    assert 0.0 < alpha0 < np.radians(10)
    lon, lat, F0, M0 = ac_vlm.derivatives()
    assert F0[2] == pytest.approx(-mass * 9.81, rel=1e-6) and abs(M0[1]) < 1e-6 * mass * 9.81
    assert lon.M_w < 0 and lon.M_q < 0 and lon.Z_w < 0
    assert lat.N_v > 0 and lat.L_v < 0 and lat.L_p < 0 and lat.N_r < 0 and lat.Y_v < 0
    # symmetry: longitudinal perturbations give no lateral loads and vice versa
    F_u, M_u = ac_vlm.loads_S([1e-3, 0, 0, 0, 0, 0])
    F_v, M_v = ac_vlm.loads_S([0, 1e-3, 0, 0, 0, 0])
    assert abs(F_u[1]) + abs(M_u[0]) + abs(M_u[2]) < 1e-9 * mass * 9.81
    assert abs(F_v[0] - F0[0]) + abs(F_v[2] - F0[2]) + abs(M_v[1] - M0[1]) < 1e-6 * mass * 9.81
    Ix, Iy, Iz, Izx = stability_axes_inertia(np.diag([400.0, 300.0, 650.0]), alpha0)
    ac = RigidAircraft(mass=mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=u0)
    modes = flight_modes(ac, lon, lat)
    for name in ("short_period", "roll", "dutch_roll"):
        assert modes[name].eigenvalue.real < 0, name
    # phugoid: speed and pitch attitude at nearly constant incidence; short period: incidence
    # and pitch rate at nearly constant speed (eigenvectors of (u, w, q, theta))
    ph, sp = modes["phugoid"].vector, modes["short_period"].vector
    assert abs(ph[0]) / u0 > 3 * abs(ph[1]) / u0 and abs(ph[3]) > 3 * abs(ph[1]) / u0
    assert abs(sp[1]) > 5 * abs(sp[0])
    assert modes["phugoid"].wn < modes["short_period"].wn / 5
    roll = modes["roll"].vector
    assert abs(roll[1]) > abs(roll[0]) / u0 and abs(roll[1]) > abs(roll[2])


# ---------------------------------------------------------------- SHARPy's HALE aircraft, rigid
HALE_DATA = Path(__file__).resolve().parent.parent / "benchmarks" / "peers" / "data" / "hale_aircraft.json"


def hale_model():
    return json.loads(HALE_DATA.read_text())


def test_hale_model_data_follow_the_generator():
    """The neutral export against the parameters of SHARPy's generator
    (sharpy/cases/coupled/simple_HALE/generate_hale.py): half span 16 m (12 m straight, 4 m at
    20 deg dihedral), 0.75 kg/m; fuselage 10 m, 0.2 kg/m; fin 2.5 m and tail plane 2 x 2.5 m,
    0.3 kg/m; 50 kg at the wing root; wing stiffness 1.5 x (EA 1e7, GA 1e5, GJ 1e4, EI 2e4 / 4e6)."""
    model = hale_model()
    mass, r_cm, J = rigid_mass_properties(model)
    assert mass == pytest.approx(0.75 * 32 + 0.2 * 10 + 0.3 * 7.5 + 50, rel=1e-12)
    assert model["totals"]["mass_kg"] == pytest.approx(mass, rel=1e-12)
    np.testing.assert_allclose(model["totals"]["centre_of_mass_A_m"], r_cm, atol=1e-12)
    tip = next(s for s in model["lifting_surfaces"] if s["name"] == "right_wing")["tip_node_position_A_m"]
    np.testing.assert_allclose(tip, [0, 12 + 4 * np.cos(np.radians(20)), 4 * np.sin(np.radians(20))], atol=1e-12)
    wing = next(m for m in model["members"] if m["name"] == "right_wing")
    np.testing.assert_allclose(wing["stiffness_diag_B"], 1.5 * np.array([1e7, 1e5, 1e5, 1e4, 2e4, 4e6]))
    assert wing["length_m"] == pytest.approx(16.0)
    # the 50 kg point mass on the wing's beam axis, 0.415 m ahead of the centre of mass
    assert r_cm[0] == pytest.approx((0.2 * 10 * 5 + 0.3 * 7.5 * 10) / mass, rel=1e-12)


def test_hale_rigid_trim_and_phugoid_match_sharpy_rigid_limit():
    """The rigid aircraft of the neutral export (steady lattice on its five surfaces, wake 5 m as
    SHARPy's 20 wake panels) against SHARPy 2.4 on the same model with every stiffness x 1e4
    (benchmarks/peers/hale_aircraft.py --stiffness-factor 1e4: trim alpha 3.976 deg, elevator
    -1.500 deg; phugoid -0.0582 +- 0.2222 i rad/s). Predicted, then compared: alpha 3.979 deg
    (+0.003), elevator -1.506 deg (-0.006), phugoid -0.0571 +- 0.2227 i (1.9 % / 0.2 %).
    Tolerances: 0.02 deg, 0.05 deg, 5 % / 1 %."""
    alpha0, elevator, ac, mass, r_cm, J_A = trim_model(hale_model(), 10.0, 1.225, wake_length=5.0)
    assert np.degrees(alpha0) == pytest.approx(3.976, abs=0.02)
    assert np.degrees(elevator) == pytest.approx(-1.500, abs=0.05)
    lon, lat, F0, M0 = ac.derivatives()
    Ix, Iy, Iz, Izx = stability_axes_inertia(R_GB.T @ J_A @ R_GB, alpha0)
    modes = flight_modes(RigidAircraft(mass=mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=10.0), lon, lat)
    ph = modes["phugoid"].eigenvalue
    assert ph.real == pytest.approx(-0.0582, rel=0.05)
    assert ph.imag == pytest.approx(0.2222, rel=0.01)


def test_hale_rigid_lateral_modes_against_sharpy_with_either_euler_propagation():
    """SHARPy 2.4's rigid limit (every stiffness x 1e4), quasi-steady (its coupled system
    residualised on the lattice and wake states; benchmarks/peers/hale_aircraft.py
    --stiffness-factor 1e4 --nodal-variant --also-euler-ned,
    results/hale_aircraft_stiffness10000_linear_variants_eulerNED.json), beside this classical
    model of the same lattice and mass:
    - with SHARPy's linear Euler-angle propagation as it is (algebra.deuler_dt, which in the body
      axes pitched by the trim angle theta gives phi_dot = p - tan(theta) r where its rotation
      matrix algebra.euler2rot gives p + tan(theta) r): Dutch roll -1.1022 +- 0.6994i, spiral
      -0.1430 rad/s. The classical model with that kinematics (the phi row changed by
      -2 tan(theta) r_body, nothing else) predicts -1.0991 +- 0.7093i (+0.2 % in frequency, -0.5 %
      in damping ratio) and -0.1414 (-1.1 %);
    - with algebra.deuler_dt_NED swapped in (consistent with algebra.euler2rot): -1.1637 +- 0.7881i
      and -0.0199; the classical model as it is: -1.1602 +- 0.7961i (+0.1 % / -0.4 %) and -0.0193
      (-3 %).
    Tolerances 1 % (frequency), 2 % (damping ratio), 3 % / 6 % (spiral)."""
    alpha0, elevator, ac, mass, r_cm, J_A = trim_model(hale_model(), 10.0, 1.225, wake_length=5.0)
    lon, lat, F0, M0 = ac.derivatives()
    Ix, Iy, Iz, Izx = stability_axes_inertia(R_GB.T @ J_A @ R_GB, alpha0)
    A = lateral_matrix(RigidAircraft(mass=mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=10.0), lat)
    theta = np.radians(3.976)               # SHARPy's trim angle of attack at x 1e4 (body axes pitch)
    A_sharpy = A.copy()
    A_sharpy[3, 1] += -2 * np.tan(theta) * np.sin(theta)      # r_body = sin(theta) p_s + cos(theta) r_s
    A_sharpy[3, 2] += -2 * np.tan(theta) * np.cos(theta)
    for matrix, dutch_roll, spiral, tol_spiral in ((A_sharpy, -1.1022 + 0.6994j, -0.1430, 0.03),
                                                   (A, -1.1637 + 0.7881j, -0.0199, 0.06)):
        modes = lateral_modes(matrix)
        lam = modes["dutch_roll"].eigenvalue
        assert abs(lam) == pytest.approx(abs(dutch_roll), rel=0.01)
        assert -lam.real / abs(lam) == pytest.approx(-dutch_roll.real / abs(dutch_roll), rel=0.02)
        assert modes["spiral"].eigenvalue.real == pytest.approx(spiral, rel=tol_spiral)
