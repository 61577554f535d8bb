"""Steady VLM against lifting-line / lifting-surface references and invariance properties."""
import numpy as np
import pytest

from aero.lattice import build_lattice_from_planform, build_lattice_from_sections
from aero.vlm_steady import SteadyVLM, solve_steady
from aero_reference import horseshoe_vlm_lift_slope, lifting_line_rectangular

ALPHA = np.radians(1.0)
V_ALPHA = np.array([np.cos(ALPHA), 0.0, np.sin(ALPHA)])


def elliptic(AR, N, M, b=8.0, spacing="cosine"):
    """Elliptic planform of span b with a straight quarter-chord line; returns (lattice, S)."""
    c0 = 4 * b / (np.pi * AR)
    y = b / 2 * np.cos(np.linspace(np.pi, 0, N + 1)) if spacing == "cosine" else np.linspace(-b / 2, b / 2, N + 1)
    chord = np.maximum(c0 * np.sqrt(np.maximum(1 - (2 * y / b) ** 2, 0.0)), 1e-4 * c0)
    lat = build_lattice_from_planform(y, chord, M, le_x=0.25 * (c0 - chord))
    return lat, np.pi * b * c0 / 4, (lambda yy: max(c0 * np.sqrt(max(1 - (2 * yy / b) ** 2, 0)), 1e-4 * c0)), c0


def cl_alpha(lat, S_ref=None):
    co = solve_steady(lat, V_ALPHA, 1.0).coefficients(S_ref=S_ref)
    return co["CL"] / ALPHA, co


def test_elliptic_AR8_span_efficiency_and_lifting_surface_slope():
    """Elliptic AR 8 wing. Span efficiency against the closed form of an elliptic loading,
    e = 1 (lifting-line theory): the discrete Trefftz-plane drag gives e = 1.0146 (measured
    error 0.0146, two-sided tolerance 0.03). Lift slope against an independent horseshoe-vortex
    lattice (tests/aero_reference.py, same M, uniform stations): measured 0.08 %, tolerance 0.3 %."""
    lat, S, cfun, c0 = elliptic(8, 80, 4)
    cla, co = cl_alpha(lat, S)
    e = co["CL"] ** 2 / (np.pi * 8 * co["CDi_trefftz"])
    assert e == pytest.approx(1.0, abs=0.03)    # elliptic loading e = 1; measured 1.0146
    # independent lifting-surface computation (horseshoe VLM, uniform stations, same M)
    y = np.linspace(-4, 4, 81)
    ref = horseshoe_vlm_lift_slope(y, cfun, lambda yy: 0.25 * (c0 - cfun(yy)), 4, S)
    assert cla == pytest.approx(ref, rel=3e-3)   # two discretisations of lifting-surface theory
    # lifting-line theory 2 pi / (1 + 2/AR) = 5.0265 is NOT reached at AR = 8: lifting-surface
    # theory lies ~4.5 % lower (the gap falls like 1/AR^2: 1.6 % at AR 16, 0.5 % at AR 32);
    # measured cla / ll = 0.958 (a bracket, not a verification: the horseshoe reference above is)
    ll = 2 * np.pi / (1 + 2 / 8)
    assert 0.94 < cla / ll < 0.97


@pytest.mark.verification
def test_elliptic_AR32_lifting_line():
    lat, S, _, _ = elliptic(32, 120, 4)
    cla, co = cl_alpha(lat, S)
    ll = 2 * np.pi / (1 + 2 / 32)          # lifting line is exact for AR -> infinity
    # closed form of lifting-line theory for the elliptic wing: measured -0.47 %, tolerance 1 %
    assert cla == pytest.approx(ll, rel=0.01)
    # span efficiency of the elliptic loading, e = 1 (closed form): measured 1.0102, tolerance 0.03
    assert co["CL"] ** 2 / (np.pi * 32 * co["CDi_trefftz"]) == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize("AR", [4, 8, 32])
def test_rectangular_against_independent_horseshoe_vlm(AR):
    N, M = 32, 4
    y = np.linspace(-AR / 2, AR / 2, N + 1)
    lat = build_lattice_from_planform(y, 1.0, M, tip_inset=0.0)
    cla, _ = cl_alpha(lat)
    ref = horseshoe_vlm_lift_slope(y, lambda yy: 1.0, lambda yy: 0.0, M, float(AR))
    # classical ring lattice (tip_inset = 0) vs horseshoe lattice (tests/aero_reference.py, an
    # independent solver) on the same mesh: same lifting-surface model, different wake/vortex
    # topology; measured
    # 7.2e-5 (AR 4), 5.6e-5 (AR 8), 5.2e-5 (AR 32), tolerance 3e-4
    assert cla == pytest.approx(ref, rel=3e-4)


@pytest.mark.verification
def test_rectangular_convergence_and_lifting_line_AR32():
    """Mesh convergence (table printed) and the high-AR limit: Prandtl lifting line for the
    rectangular AR 32 wing (Glauert series computed here), expected a little above the
    lifting-surface value (finite-chord tip effects, a modelling difference of lifting-line
    against lifting-surface theory): measured -0.93 % at 16x80, tolerance 1.5 %."""
    vals = []
    for M, N in [(4, 20), (8, 40), (16, 80)]:
        y = 16 * np.cos(np.linspace(np.pi / 2, 0, N // 2 + 1))
        lat = build_lattice_from_planform(y, 1.0, M, mirror_plane="xz")
        vals.append(cl_alpha(lat)[0])
    print("AR 32 CL_alpha (4x20, 8x40, 16x80):", vals)
    d1, d2 = vals[0] - vals[1], vals[1] - vals[2]
    assert abs(d2) < abs(d1)                              # converging
    ll, _ = lifting_line_rectangular(32)
    assert vals[-1] == pytest.approx(ll, rel=0.015)


def test_half_model_with_mirror_equals_full_model():
    n = 9
    y_half = np.linspace(0.0, 4.0, n)
    y_full = np.linspace(-4.0, 4.0, 2 * n - 1)
    chord = lambda y: 1.2 - 0.1 * np.abs(y)
    kw = dict(twist=0.0, sweep_le=np.radians(10), dihedral=np.radians(5), ref_fraction=0.4)
    half = build_lattice_from_planform(y_half, chord(y_half), 5, mirror_plane="xz", **kw)
    full = build_lattice_from_planform(y_full, chord(y_full), 5, **kw)
    V = np.array([20.0, 0.0, 1.5])
    rh = solve_steady(half, V, 1.1)
    rf = solve_steady(full, V, 1.1)
    slh, slf = rh.strip_loads(), rf.strip_loads()
    # right half of the full model: strips n-1 .. 2n-3
    assert np.allclose(slh.force_G, slf.force_G[n - 1:], rtol=0, atol=1e-9 * np.abs(slf.force_G).max())
    assert np.allclose(slh.moment_G, slf.moment_G[n - 1:], rtol=0, atol=1e-9 * np.abs(slf.moment_G).max())
    assert rh.induced_drag_trefftz == pytest.approx(0.5 * rf.induced_drag_trefftz, rel=1e-9)


def _rot(axis, ang):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(ang) * K + (1 - np.cos(ang)) * K @ K


def test_rigid_motion_invariance():
    rng = np.random.default_rng(3)
    n = 7
    r = np.stack([0.1 * rng.normal(size=n), np.linspace(0, 5, n), 0.05 * rng.normal(size=n)], 1)
    ec = np.tile([1.0, 0, 0], (n, 1)) + 0.05 * rng.normal(size=(n, 3))
    ec /= np.linalg.norm(ec, axis=1)[:, None]
    en = np.cross(ec, np.tile([0, 1.0, 0], (n, 1)))
    chord = 1 + 0.2 * rng.random(n)
    v_fun = lambda x: np.array([15.0, 1.0, 2.0]) + 0.3 * x[:, [1, 2, 0]]   # non-uniform onset
    lat = build_lattice_from_sections(r, ec, en, chord, 0.3, 4, spanwise_subdivisions=2)
    res = solve_steady(lat, v_fun, 1.2, wake_direction=[1.0, 0.05, 0.1])
    R = _rot([0.3, -1.0, 0.5], 0.7)
    t = np.array([3.0, -2.0, 7.0])
    lat2 = build_lattice_from_sections(r @ R.T + t, ec @ R.T, en @ R.T, chord, 0.3, 4, spanwise_subdivisions=2)
    v2 = lambda x: v_fun((x - t) @ R) @ R.T
    res2 = solve_steady(lat2, v2, 1.2, wake_direction=R @ np.array([1.0, 0.05, 0.1]))
    s1, s2 = res.strip_loads(), res2.strip_loads()
    sc = np.abs(s1.force_G).max()
    assert np.allclose(s2.force_G, s1.force_G @ R.T, atol=1e-10 * sc)
    assert np.allclose(s2.moment_G, s1.moment_G @ R.T, atol=1e-10 * sc)
    assert np.allclose(res2.gamma, res.gamma, atol=1e-10 * np.abs(res.gamma).max())


def test_station_order_does_not_matter_and_left_wing():
    y = np.linspace(0, 4, 6)
    V = np.array([10.0, 0.0, 0.5])
    a = build_lattice_from_planform(y, 1.0, 4)
    b = build_lattice_from_planform(y[::-1], 1.0, 4)          # tip to root
    la, lb = solve_steady(a, V, 1.0).strip_loads(), solve_steady(b, V, 1.0).strip_loads()
    assert np.allclose(la.force_G, lb.force_G[::-1], atol=1e-12 * np.abs(la.force_G).max())
    assert np.allclose(la.moment_G, lb.moment_G[::-1], atol=1e-12 * np.abs(la.force_G).max())
    left = build_lattice_from_planform(-y[::-1], 1.0, 4)       # left wing, tip to root
    ll = solve_steady(left, V, 1.0).strip_loads()
    mirror = np.array([1.0, -1.0, 1.0])
    assert np.allclose(ll.force_G, (la.force_G * mirror)[::-1], atol=1e-12 * np.abs(la.force_G).max())
    assert np.all(ll.force_G[:, 2] > 0)                        # lift up on the left wing too


def test_strip_loads_sum_to_totals_and_subdivisions_consistent():
    y = np.linspace(0, 6, 7)
    lat1 = build_lattice_from_planform(y, 1.0, 4, spanwise_subdivisions=1, mirror_plane="xz")
    lat3 = build_lattice_from_planform(y, 1.0, 4, spanwise_subdivisions=3, mirror_plane="xz")
    V = np.array([10.0, 0.0, 0.7])
    r1, r3 = solve_steady(lat1, V, 1.0), solve_steady(lat3, V, 1.0)
    s1, s3 = r1.strip_loads(), r3.strip_loads()
    assert np.allclose(s1.force_G.sum(0), r1.total_force_G, rtol=1e-12)
    assert s1.force_G.shape == s3.force_G.shape == (6, 3)
    # a finer lattice gives nearly the same strip loads: total within 3 % (measured 2.4 %),
    # inboard strips within 3 % (measured 0.3-1.0 %; the tip strip carries the mesh effect,
    # ~13 % at this mesh)
    assert s3.force_G[:, 2].sum() == pytest.approx(s1.force_G[:, 2].sum(), rel=0.03)
    assert np.allclose(s3.force_G[:4, 2], s1.force_G[:4, 2], rtol=0.03)
    # moment about the strip reference point: total moment consistent
    Mtot = s1.moment_G.sum(0) + np.cross(lat1.strip_ref_G - r1.moment_point_G, s1.force_G).sum(0)
    assert np.allclose(Mtot, r1.total_moment_G, atol=1e-10 * np.abs(r1.total_moment_G).max())


def test_fast_path_repeated_solves():
    lat = build_lattice_from_planform(np.linspace(0, 5, 11), 1.0, 4, mirror_plane="xz")
    V = np.array([12.0, 0.0, 0.4])
    op = SteadyVLM(lat, V)
    r1 = op.solve(V, 1.2)
    r2 = solve_steady(lat, V, 1.2)
    assert np.allclose(r1.gamma, r2.gamma, rtol=1e-12)
    # linear in the normalwash: doubling the perturbation doubles the circulation
    w = lat.normal_G @ V
    assert np.allclose(op.circulation(2 * w), 2 * op.circulation(w), rtol=1e-12)


def test_control_surface_increases_lift_and_derivative():
    from aero.lattice import ControlSurface
    y = np.linspace(0, 20, 11)                     # AR 40 half model: nearly 2D mid-span
    cs = ControlSurface("flap", 0.75, (0, 10))     # full-span 25 % flap
    lat = build_lattice_from_planform(y, 1.0, 16, control_surfaces=[cs], mirror_plane="xz")
    V = np.array([10.0, 0.0, 0.0])
    L = lambda d: solve_steady(lat, V, 1.0, deflections={"flap": d}).total_force_G[2]
    assert L(0.0) == pytest.approx(0.0, abs=1e-10)
    assert L(np.radians(2)) > 0
    # analytic normal derivative vs central difference
    h = 1e-6
    dn_fd = (lat.normals_G({"flap": h}) - lat.normals_G({"flap": -h})) / (2 * h)
    assert np.allclose(dn_fd, lat.dnormal_ddeflection("flap"), atol=1e-8)
    # thin-airfoil flap effectiveness tau = 1 - (th - sin th)/pi, cos th = 1 - 2 x_h/c
    # (Glauert 1927; Abbott & von Doenhoff): 0.609 for x_h = 0.75 c. Ratio of root-strip lifts
    # flap/incidence converges from below (M = 8, 16, 32: 0.576, 0.592, 0.601); at M = 16
    # measured 0.5924 (-2.7 %, the discretisation error), tolerance 4 %
    th = np.arccos(1 - 2 * 0.75)
    tau = 1 - (th - np.sin(th)) / np.pi
    a = np.radians(1)
    la = solve_steady(lat, np.array([10 * np.cos(a), 0, 10 * np.sin(a)]), 1.0).strip_loads().force_G[0, 2]
    lf = solve_steady(lat, V, 1.0, deflections={"flap": a}).strip_loads().force_G[0, 2]
    assert lf / la == pytest.approx(tau, rel=0.04)


def test_linear_deflection_derivative():
    """Linearised deflection input on the frozen AIC equals the derivative of the full
    (rotated-normal) solution at delta = 0 (central differences); at zero incidence the
    AIC-normal change does not contribute (Gamma_0 = 0), so both agree to FD accuracy."""
    from aero.lattice import ControlSurface
    lat = build_lattice_from_planform(np.linspace(0, 4, 9), 1.0, 8, mirror_plane="xz",
                                      control_surfaces=[ControlSurface("ail", 0.7, (4, 8))])
    V = np.array([15.0, 0.0, 0.0])
    h = 1e-6
    full = lambda d: solve_steady(lat, V, 1.0, deflections={"ail": d}).strip_loads().force_G[:, 2]
    op = SteadyVLM(lat, V)
    lin = lambda d: op.solve(V, 1.0, deflections_linear={"ail": d}).strip_loads().force_G[:, 2]
    d_full = (full(h) - full(-h)) / (2 * h)
    d_lin = (lin(h) - lin(-h)) / (2 * h)
    assert np.all(d_full[4:] > 0)
    assert np.allclose(d_lin, d_full, rtol=1e-5, atol=1e-6 * np.abs(d_full).max())


def test_mixed_precision_solve_matches_double():
    lat = build_lattice_from_planform(np.linspace(0, 5, 21), 1.0, 6, mirror_plane="xz")
    V = np.array([12.0, 0.0, 0.8])
    g_d = SteadyVLM(lat, V, precision="double").solve(V, 1.0).gamma
    g_m = SteadyVLM(lat, V, precision="mixed").solve(V, 1.0).gamma
    assert np.allclose(g_m, g_d, rtol=0, atol=1e-12 * np.abs(g_d).max())


@pytest.mark.verification
def test_circular_wing_exact_lifting_surface():
    """Circular planform (AR = 4/pi): exact lifting-surface solution CL_alpha = 1.790
    (Kinner 1937; value as commonly quoted, e.g. Jordan 1973, AIAA J. 11). The lattice
    converges first order in 1/N (M proportional to N, checked by the ratio of successive
    differences = 3.0 for N = 40, 80, 120: measured 2.963, i.e. 1.2 %, tolerance 5 %);
    Richardson extrapolation from N = 80, 120 within 0.3 % of the exact value (measured 1.7918:
    0.10 %; the reference is quoted to 4 digits, +-0.03 %)."""
    vals = []
    for N, M in ((40, 8), (80, 16), (120, 24)):
        y = np.cos(np.linspace(np.pi / 2, 0, N // 2 + 1))
        h = np.sqrt(np.maximum(1 - y ** 2, 0))
        lat = build_lattice_from_planform(y, np.maximum(2 * h, 1e-4), M, le_x=-np.maximum(h, 0.5e-4),
                                          chord_spacing="cosine", mirror_plane="xz")
        vals.append(cl_alpha(lat, np.pi / 2)[0])
    ratio = (vals[0] - vals[1]) / (vals[1] - vals[2])
    assert ratio == pytest.approx(3.0, rel=0.05)         # first-order convergence
    rich = vals[2] + (vals[2] - vals[1]) / (120 / 80 - 1)
    print("circular wing CL_alpha:", vals, "Richardson:", rich)
    assert rich == pytest.approx(1.790, rel=3e-3)


def test_trefftz_drag_per_strip_follows_the_elliptic_loading():
    """Elliptic AR 8 wing: the downwash in the Trefftz plane is uniform, so each strip's induced
    drag is its lift times the induced angle CL / (pi AR) (closed form of lifting-line theory):
    D_j / L_j within 3 % of CL / (pi AR) over the inner 70 % of the span (measured 0.97-1.02;
    towards the cosine-spaced tips the attribution of the trailing-edge panel's Gamma w to its
    strip deviates, the total keeps e = 1.015), and the strips sum to the total Trefftz drag."""
    lat, S, _, _ = elliptic(8, 80, 4)
    res = solve_steady(lat, V_ALPHA, 1.0)
    co = res.coefficients(S_ref=S)
    d = res.induced_drag_trefftz_strips
    assert d.sum() == pytest.approx(res.induced_drag_trefftz, rel=1e-12)
    e_L = np.array([-np.sin(ALPHA), 0.0, np.cos(ALPHA)])
    lift = res.strip_loads().force_G @ e_L
    y = lat.strip_ref_G[:, 1]
    inner = np.abs(y) < 0.35 * 8.0
    ratio = d[inner] / lift[inner]
    np.testing.assert_allclose(ratio, co["CL"] / (np.pi * 8), rtol=0.03)


def _arc_stations(n, radius=12.0, span_angle=0.6):
    """Stations of a wing bent upward on a circular arc in the yz plane (a deformed wing: the
    normal turns with the arc), chord 1 m along +x, reference axis at 40 % chord."""
    phi = np.linspace(0.0, span_angle, n + 1)
    r = np.column_stack([np.zeros_like(phi), radius * np.sin(phi), radius * (1 - np.cos(phi))])
    e_n = np.column_stack([np.zeros_like(phi), -np.sin(phi), np.cos(phi)])
    return r, np.tile([1.0, 0.0, 0.0], (n + 1, 1)), e_n, np.ones(n + 1), np.full(n + 1, 0.4)


@pytest.mark.parametrize("mirror", [None, "xz"])
def test_curved_wing_split_into_joined_surfaces_has_the_one_surface_loads(mirror):
    """A curved wing as one surface and as two surfaces joined at a station (coinciding edges):
    the steady strip loads (Kutta-Joukowski with induced velocities) and the linear section-load
    gain equal the one-surface lattice's, since the chordwise vortex segments at the junction are
    one vortex line shared by the two end strips. On a curved wing these segments carry a normal
    force (rho Gamma V x dl has a component along the tilted normals): kept one-sided, the end
    strips' normal forces would be off by 0.42 % of the largest. Independent reference: the same
    lattice as one surface. Measured 9.6e-15 of the largest force; tolerance 1e-12."""
    from aero.vlm_steady_gain import steady_normalwash_gain
    from aero.vlm_steady import joined_edges
    st = _arc_stations(8)
    one = build_lattice_from_sections(*st, 3, mirror_plane=mirror, tip_inset=0.25)
    two = build_lattice_from_sections(*[[a[:4], a[3:]] for a in st], 3, mirror_plane=mirror, tip_inset=0.25,
                                      name=["inner", "outer"])
    assert joined_edges(two) == [[(0, 1), (1, 0)]]
    panels = np.arange(3 * 8).reshape(3, 8)
    order = np.concatenate([panels[:, :3].ravel(), panels[:, 3:].ravel()])   # one's panels in two's order
    np.testing.assert_allclose(two.colloc_G, one.colloc_G[order], rtol=0, atol=1e-14)
    loads = [solve_steady(lat, V_ALPHA * 30.0, 1.2).strip_loads() for lat in (one, two)]
    scale = np.abs(loads[0].force_G).max()
    np.testing.assert_allclose(loads[1].force_G, loads[0].force_G, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(loads[1].moment_G, loads[0].moment_G, rtol=0, atol=1e-12 * scale)
    gains = [steady_normalwash_gain(one, V_ALPHA)[:, order], steady_normalwash_gain(two, V_ALPHA)]
    np.testing.assert_allclose(gains[1], gains[0], rtol=0, atol=1e-12 * np.abs(gains[0]).max())


def test_t_junction_pairs_the_two_tail_halves():
    """A fin (xz plane) under a tail plane made of two halves, all three meeting at the fin tip's
    chord line: the tail halves (parallel normals) share their junction segments as one surface
    does, the fin keeps its own. Reference: the tail plane as one surface on the same fin, in a
    sideslipping flow (the fin loaded). Tolerance 1e-12 of the largest strip force (round-off)."""
    from aero.vlm_steady import bound_segments, joined_edges
    n = 4
    z = np.linspace(0.0, 2.0, n + 1)
    fin = (np.column_stack([np.zeros_like(z), np.zeros_like(z), z]), np.tile([1.0, 0, 0], (n + 1, 1)),
           np.tile([0, -1.0, 0], (n + 1, 1)), np.ones(n + 1), np.full(n + 1, 0.4))
    y = np.linspace(0.0, 2.0, n + 1)

    def half(sign):
        return (np.column_stack([np.zeros_like(y), sign * y, np.full_like(y, 2.0)]), np.tile([1.0, 0, 0], (n + 1, 1)),
                np.tile([0, 0, sign * 1.0], (n + 1, 1)), np.ones(n + 1), np.full(n + 1, 0.4))
    y_full = np.linspace(-2.0, 2.0, 2 * n + 1)
    tail = (np.column_stack([np.zeros_like(y_full), y_full, np.full_like(y_full, 2.0)]),
            np.tile([1.0, 0, 0], (2 * n + 1, 1)), np.tile([0, 0, 1.0], (2 * n + 1, 1)), np.ones(2 * n + 1),
            np.full(2 * n + 1, 0.4))
    # no tip inset: the fin's tip is joined in one lattice and free in the other
    three = build_lattice_from_sections(*[list(a) for a in zip(fin, half(1.0), half(-1.0))], 2,
                                        name=["fin", "right", "left"], tip_inset=0.0)
    two = build_lattice_from_sections(*[list(a) for a in zip(fin, tail)], 2, name=["fin", "tail"], tip_inset=0.0)
    assert sorted(map(sorted, joined_edges(three))) == [[(0, 1), (1, 0), (2, 0)]]
    seg = bound_segments(three)
    assert seg.joined.shape == (2, 2)   # the two chordwise rows of the tail halves' root segments
    assert set(three.strip_surface[seg.strip[seg.joined[:, 0]].ravel()]) == {1, 2}
    V = np.array([30.0, 2.0, 1.0])   # with sideslip: the fin and the junction segments load
    f3 = solve_steady(three, V, 1.2).strip_loads().force_G
    f2 = solve_steady(two, V, 1.2).strip_loads().force_G
    # strips: fin 0-3; right half 4-7 (root first); left half 8-11 (root first) vs tail 4-11 (left tip first)
    tail_order = np.r_[np.arange(4), 4 + 4 + np.arange(4), 4 + np.arange(4)[::-1]]
    np.testing.assert_allclose(f3, f2[tail_order], rtol=0, atol=1e-12 * np.abs(f2).max())
