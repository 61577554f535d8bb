"""Balanced reduction of aerodynamic state spaces (aero.model_reduction) and its use for the
unsteady VLM's wake states (aero.interface.vlm_operator, [aero.vlm] reduction_tolerance).

References are independent of the code under test: closed-form Gramians of a diagonal system,
the full (unreduced) model evaluated directly, and Glover's a-priori error bound."""
import numpy as np
import pytest

from aero.errors import AeroInputError
from aero.interface import SectionFrames, vlm_operator
from aero.model_reduction import balanced_basis, reduce_operator


def _diagonal_system(n=12, m=3, p=2, seed=3):
    rng = np.random.default_rng(seed)
    a = np.geomspace(0.5, 200.0, n)
    return -np.diag(a), rng.normal(size=(n, m)), rng.normal(size=(p, n)), a


def test_hankel_singular_values_match_the_closed_form_gramians():
    """For A = -diag(a) the Gramians are Cauchy matrices, P_ij = (B B^T)_ij / (a_i + a_j) and
    Q_ij = (C^T C)_ij / (a_i + a_j); the Hankel singular values are sqrt(eig(P Q))."""
    A, B, C, a = _diagonal_system()
    S = a[:, None] + a[None, :]
    P, Q = B @ B.T / S, C.T @ C / S
    hsv_closed = np.sort(np.sqrt(np.abs(np.linalg.eigvals(P @ Q))))[::-1]
    basis = balanced_basis(A, B, C)
    k = basis.T_r.shape[1]
    assert np.allclose(basis.hsv[:k], hsv_closed[:k], rtol=1e-8, atol=1e-14 * hsv_closed[0])
    # the transformation balances: T_l P T_l^T = T_r^T Q T_r = diag(sigma), T_l T_r = I
    assert np.allclose(basis.T_l @ basis.T_r, np.eye(k), atol=1e-8)
    assert np.allclose(basis.T_l @ P @ basis.T_l.T, np.diag(basis.hsv[:k]), atol=1e-9 * basis.hsv[0])
    assert np.allclose(basis.T_r.T @ Q @ basis.T_r, np.diag(basis.hsv[:k]), atol=1e-9 * basis.hsv[0])


def test_sign_function_gramians_match_bartels_stewart_on_a_transport_chain():
    """A non-normal wake-like system (upwind transport chains fed back through a dense row, as
    the VLM's trailing-edge circulation): the Gramians of gramian_factors against scipy's
    Bartels-Stewart solver (an independent algorithm). Measured: 4e-14 / 1.4e-14 relative."""
    from aero.model_reduction import gramian_factors
    import scipy.linalg as sla
    rng = np.random.default_rng(7)
    K, columns = 30, 4
    chain = -np.eye(K) + np.diag(np.ones(K - 1), -1)
    A = 20.0 * np.kron(np.eye(columns), chain)
    A[::K] += 0.3 * rng.normal(size=(columns, K * columns)) / K        # feedback into each chain's first state
    B, C = rng.normal(size=(K * columns, 3)), rng.normal(size=(2, K * columns))
    assert np.max(np.linalg.eigvals(A).real) < 0
    L_c, Z_o = gramian_factors(A, B, C)
    P, Q = sla.solve_continuous_lyapunov(A, -B @ B.T), sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    assert np.abs(L_c @ L_c.T - P).max() <= 1e-10 * np.abs(P).max()
    assert np.abs(Z_o @ Z_o.T - Q).max() <= 1e-10 * np.abs(Q).max()


def test_low_rank_adi_gramians_of_the_vlm_match_bartels_stewart_and_the_dense_basis():
    """The unsteady VLM's state matrix as sparse transport plus trailing-edge feedback
    (UnsteadyVLM.state_matrix_structure): its Gramians by low-rank ADI
    (structured_gramian_factors) against scipy's Bartels-Stewart solver (an independent
    algorithm), and the balanced basis against the dense sign-function path (Hankel singular
    values, reduced order). Rectangular half wing, 4 x 8 panels, 456 wake states. Measured:
    Gramians 4e-14 (P) / 5e-12 (Q, the ADI residual tolerance 1e-11) of their largest entry,
    Hankel singular values 1.8e-8 of sigma_1 (the smallest of the first 60), the same order."""
    import scipy.linalg as sla
    from aero.model_reduction import structured_gramian_factors
    from aero.vlm_unsteady import UnsteadyVLM
    lattice = vlm_operator(_wing(), n_chordwise=4, mirror_plane="xz").lattice
    model = UnsteadyVLM(lattice, np.array([1.0, 0.0, 0.0]), 1.0)
    ss = model.state_space("normalwash", "section")
    structure = model.state_matrix_structure()
    assert np.abs(structure.S.toarray() + structure.U @ structure.W - ss.A).max() <= 1e-14 * np.abs(ss.A).max()
    Z_c, Z_o = structured_gramian_factors(structure, ss.B, ss.C)
    P = sla.solve_continuous_lyapunov(ss.A, -ss.B @ ss.B.T)
    Q = sla.solve_continuous_lyapunov(ss.A.T, -ss.C.T @ ss.C)
    assert np.abs(Z_c @ Z_c.T - P).max() <= 1e-10 * np.abs(P).max()
    assert np.abs(Z_o @ Z_o.T - Q).max() <= 1e-10 * np.abs(Q).max()
    dense, adi = balanced_basis(ss.A, ss.B, ss.C), balanced_basis(ss.A, ss.B, ss.C, structure)
    k = min(60, adi.hsv.size)
    assert np.abs(adi.hsv[:k] - dense.hsv[:k]).max() <= 5e-8 * dense.hsv[0]
    assert adi.order_for(1e-4) == dense.order_for(1e-4)


def test_low_rank_adi_falls_back_to_the_dense_iteration_for_an_unstable_matrix():
    """An unstable A given as SparsePlusLowRank: no ADI shifts in the left half plane, so the
    dense iteration decides and names the instability."""
    import scipy.sparse as sp
    from aero.model_reduction import SparsePlusLowRank
    A, B, C, _ = _diagonal_system()
    with pytest.raises(AeroInputError, match="not stable"):
        balanced_basis(-A, B, C, SparsePlusLowRank(sp.csc_matrix(-A), np.zeros((A.shape[0], 1)),
                                                   np.zeros((1, A.shape[0]))))


def _frequency_error(A, B, C, D, Ar, Br, Cr, Dr, omegas):
    err = 0.0
    for w in omegas:
        G = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
        Gr = Cr @ np.linalg.solve(1j * w * np.eye(Ar.shape[0]) - Ar, Br) + Dr
        err = max(err, np.linalg.norm(G - Gr, 2))
    return err


@pytest.mark.parametrize("method", ["residualise", "truncate"])
def test_error_within_glovers_bound_and_the_steady_gain_of_residualisation(method):
    A, B, C, _ = _diagonal_system(n=20, m=2, p=2)
    D = np.zeros((2, 2))
    omegas = np.concatenate([[0.0], np.logspace(-2, 4, 200)])
    for order in (2, 4, 8):
        rom = reduce_operator(A, B, C, order=order, method=method)
        Ar, Br, Cr, Dr = rom.matrices(B, D)
        err = _frequency_error(A, B, C, D, Ar, Br, Cr, Dr, omegas)
        assert err <= rom.error_bound * (1 + 1e-9)
        dc = np.abs((D - C @ np.linalg.solve(A, B)) - (Dr - Cr @ np.linalg.solve(Ar, Br))).max()
        if method == "residualise":
            assert dc < 1e-10 * np.abs(C @ np.linalg.solve(A, B)).max()


def test_bad_inputs_are_named():
    A, B, C, _ = _diagonal_system()
    with pytest.raises(AeroInputError, match="not stable"):
        balanced_basis(-A, B, C)
    with pytest.raises(AeroInputError, match="method"):
        reduce_operator(A, B, C, method="modal")
    with pytest.raises(AeroInputError, match="tolerance"):
        reduce_operator(A, B, C, tolerance=-1.0)


def _wing(n_strips=8, span=8.0, chord=1.0):
    y = np.linspace(0.0, span, n_strips + 1)
    r = np.stack([np.zeros_like(y), y, np.zeros_like(y)], 1)
    e_c = np.tile([1.0, 0.0, 0.0], (y.size, 1))
    e_n = np.tile([0.0, 0.0, 1.0], (y.size, 1))
    return SectionFrames(r, e_c, e_n, np.full(y.size, chord), np.full(y.size, 0.25))


class _Flow:
    def __init__(self, speed, density=1.2):
        self.speed, self.density = speed, density


def test_reduced_vlm_follows_the_full_wake_within_the_bound_and_keeps_its_steady_gain():
    """Rectangular AR 16 half wing (mirror plane), 4 x 8 panels: the reduced kinematics and
    normalwash (gust) operators against the full wake model, over reduced frequencies
    0 ... 3; the basis found at one speed reused at another (the Gramians only scale)
    gives the same operator as a fresh reduction there."""
    sections = _wing()
    full = vlm_operator(sections, n_chordwise=4, mirror_plane="xz")
    red = vlm_operator(sections, n_chordwise=4, mirror_plane="xz", reduction_tolerance=1e-4)
    for V in (20.0, 35.0):
        flow = _Flow(V)
        f, r = full(flow), red(flow)
        assert red.reduction["states"] < 0.2 * f.n_states and red.reduction["full_states"] == f.n_states
        assert red.reduction["relative_error_bound"] <= 1e-4
        omegas = np.concatenate([[0.0], np.linspace(0.01, 3.0, 40) * 2 * V / 1.0])
        ref = max(np.linalg.norm(f.frequency_response(1j * w), 2) for w in omegas)
        for g_full, g_red in ((f, r), (full.normalwash_state_space(flow), red.normalwash_state_space(flow))):
            err = max(np.linalg.norm(g_full.frequency_response(1j * w) - g_red.frequency_response(1j * w), 2)
                      for w in omegas)
            # measured 1.8e-6 (kinematics) / 2.0e-6 (normalwash) of the peak gain, 40 of 456
            # states kept, a-priori bound 8.6e-5 of sigma_1
            assert err <= 1e-5 * ref
        assert np.allclose(r.steady_gain(), f.steady_gain(), rtol=1e-9, atol=1e-9 * np.abs(f.steady_gain()).max())
        assert np.array_equal(red.normalwash_state_space(flow).A, r.A)
    fresh = vlm_operator(sections, n_chordwise=4, mirror_plane="xz", reduction_tolerance=1e-4)(_Flow(35.0))
    reused = red(_Flow(35.0))
    for w in (0.0, 10.0, 70.0):
        assert np.allclose(reused.frequency_response(1j * w), fresh.frequency_response(1j * w), rtol=1e-8, atol=1e-8)


def test_patil_flutter_and_gust_response_with_the_reduced_wake_match_the_full_wake():
    """The case default (reduction_tolerance 1e-4) against the full wake (0), Patil wing VLM
    (4 x 8 panels: 264 wake states, 51 kept):
    flutter and divergence speeds of one sweep, and the 1-cos gust response (linear and
    nonlinear peak tip deflection). Measured: flutter 2.4e-6, divergence 1e-12, linear peak
    1e-8, nonlinear 1.7e-5 relative (the nonlinear difference is mostly Newton's tolerance:
    the full wake keeps its Jacobian across steps, the reduced one refreshes it)."""
    from pathlib import Path

    from aero.gust import OneMinusCosineGust
    from mbs_wing.physics.response import gust_response
    from mbs_wing.physics.stability import sweep
    from mbs_wing.pipeline import load_case

    case = load_case(Path(__file__).resolve().parents[1] / "cases" / "patil_hale_wing.toml")
    assert case.aero_spec("aero").vlm.reduction_tolerance == 1e-4
    results = {}
    for tol in (0.0, 1e-4):
        mesh = {"reduction_tolerance": tol, "n_chordwise": 4, "spanwise_subdivisions": 1}   # 264 wake states
        cp = case.coupling("vlm", vlm_overrides=mesh)
        sw = sweep(cp, np.linspace(20.0, 45.0, 11))
        cp = case.coupling("vlm", speed=25.0, vlm_overrides=mesh)
        r = gust_response(cp, OneMinusCosineGust(1.0, 20.0, x_start=-1.0), t_end=2.0, step_size=0.01)
        peak = {k: np.abs(getattr(r, k)["tip_deflection"] - r.static["tip_deflection"]).max()
                for k in ("linear", "nonlinear")}
        results[tol] = (sw.flutter.speed, sw.divergence.speed, peak, cp.ss.n_states)
    full, red = results[0.0], results[1e-4]
    assert red[3] < 0.25 * full[3]
    assert red[0] == pytest.approx(full[0], rel=2e-5)
    assert red[1] == pytest.approx(full[1], rel=1e-9)
    assert red[2]["linear"] == pytest.approx(full[2]["linear"], rel=1e-6)
    assert red[2]["nonlinear"] == pytest.approx(full[2]["nonlinear"], rel=1e-4)


def test_low_rank_sum_of_geometrically_shrinking_blocks_matches_the_product():
    """_LowRankSum against Z Z^T formed directly (an independent product): blocks of a factor
    of rank 12 whose norms shrink like a converging ADI iteration's (1 to 1e-14), so that the
    later ones lie in the kept span to below the drop floor (and skip its second pass).
    Measured 1.4e-15 of ||Z Z^T|| (13 of the 15 blocks skip it); tolerance 1e-12 (the skipped
    pass changes the kept part by at most the floor rtol = 1e-10 times the block's norm)."""
    from aero.model_reduction import _LowRankSum
    rng = np.random.default_rng(3)
    basis = np.linalg.qr(rng.standard_normal((200, 12)))[0]
    blocks = [basis @ rng.standard_normal((12, 8)) * 10.0 ** (-k) for k in range(15)]
    total = _LowRankSum(200, rtol=1e-10)
    for V in blocks:
        total.add(V)
    Z = np.hstack(blocks)
    F = total.factor()
    assert F.shape[1] == 12
    assert np.abs(F @ F.T - Z @ Z.T).max() <= 1e-12 * np.abs(Z @ Z.T).max()


def test_structured_cache_key_follows_the_scale_of_the_whole_state_matrix():
    """The balanced-basis cache key of a SparsePlusLowRank A = S + U W (_structure_key) against
    its definition through the dense A: equal for c A (any split of c between U and W, and the
    unsteady VLM at another speed, built here), different for S + c U W (not a multiple of A);
    and the reduced operator from the parts (A T_r from S and U W) against the dense product:
    balanced A within 1e-10 of its largest entry (measured 3e-12 on this wing: round-off of the
    directions with the smallest Hankel singular values, whose basis vectors carry 1 / sqrt(sigma))."""
    import scipy.sparse as sp
    from aero.model_reduction import SparsePlusLowRank, _structure_key
    from aero.vlm_unsteady import UnsteadyVLM
    lattice = vlm_operator(_wing(), n_chordwise=4, mirror_plane="xz").lattice
    slow, fast = (UnsteadyVLM(lattice, np.array([V, 0.0, 0.0]), 1.0) for V in (1.0, 7.3))
    a, b = slow.state_matrix_structure(), fast.state_matrix_structure()
    assert _structure_key(a) == _structure_key(b)
    assert _structure_key(a) == _structure_key(SparsePlusLowRank(3.0 * a.S, 1.5 * a.U, 2.0 * a.W))
    assert _structure_key(a) != _structure_key(SparsePlusLowRank(a.S, 2.0 * a.U, a.W))
    assert _structure_key(a) != _structure_key(SparsePlusLowRank(a.S + sp.identity(a.S.shape[0]), a.U, a.W))
    ss = slow.state_space("normalwash", "section")
    dense = reduce_operator(ss.A, ss.B, ss.C, 1e-4)
    parts = reduce_operator(ss.A, ss.B, ss.C, 1e-4, basis=dense.basis, structure=a)
    assert np.abs(parts.A_b - dense.A_b).max() <= 1e-10 * np.abs(dense.A_b).max()


def _straight_wing_half_and_full(n=9):
    """A swept flat wing of constant chord as a half lattice with its image and as the full
    lattice mirrored (built independently, no images)."""
    y = np.linspace(0.0, 10.0, n)
    r = np.c_[0.1 * y, y, 0.0 * y]
    e_chord, e_normal = np.tile([1.0, 0.0, 0.0], (n, 1)), np.tile([0.0, 0.0, 1.0], (n, 1))
    chord, ref = np.full(n, 1.2), np.full(n, 0.25)

    def both(a, mirror=(1.0, -1.0, 1.0)):
        a = np.asarray(a, float)
        return np.concatenate([(a * np.asarray(mirror) if a.ndim == 2 else a)[::-1][:-1], a])
    half = SectionFrames(r, e_chord, e_normal, chord, ref)
    full = SectionFrames(both(r), both(e_chord), both(e_normal), both(chord), both(ref))
    return half, full


def test_mirror_symmetric_lattice_reduces_its_symmetric_part_as_the_half_lattice_with_its_image():
    """A full-span lattice is reduced in its symmetric and antisymmetric wake states apart
    (reduce_mirror_symmetric): its response to symmetric kinematics then carries the reduction
    error of the half lattice with its image, reduced to the same tolerance, a different model
    (half the states, images in the influences). Independent reference: both unreduced models,
    which agree to 1e-12 under symmetric inputs. Measured: the two reduction errors (relative to
    the response) agree to 3e-9 at tolerances 1e-3 to 1e-6, while the errors themselves are
    2e-6 to 1e-5 at 1e-3; reducing the full lattice at once their difference was 1e-6 to 9e-6
    at 1e-3 (its order follows the sum of both parts' discarded values). Tolerance 2e-8."""
    half, full = _straight_wing_half_and_full()

    class Flow:
        speed, density, velocity_G = 10.0, 1.2, np.array([10.0, 0.0, 0.0])
    S = half.chord.size - 1
    u = np.random.default_rng(1).normal(size=2 * S)
    u_full = np.concatenate([u[:S][::-1], u[:S], u[S:][::-1], u[S:]])

    def right(g):
        return np.concatenate([g[S:2 * S], g[3 * S:]])
    half_0 = vlm_operator(half, 4, mirror_plane="xz")(Flow())
    full_0 = vlm_operator(full, 4)(Flow())
    for tol in (1e-3, 1e-5):
        op_half = vlm_operator(half, 4, mirror_plane="xz", reduction_tolerance=tol)
        op_full = vlm_operator(full, 4, reduction_tolerance=tol)
        ss_half, ss_full = op_half(Flow()), op_full(Flow())
        assert op_full.reduction["mirror_symmetric"] and not op_half.reduction["mirror_symmetric"]
        assert op_half.reduction["states"] < op_full.reduction["states"] < 2 * op_half.reduction["states"]
        assert op_full.reduction["relative_error_bound"] <= tol
        for w in (0.3, 3.0):
            g = half_0.frequency_response(1j * w) @ u
            assert np.abs(right(full_0.frequency_response(1j * w) @ u_full) - g).max() < 1e-10 * np.abs(g).max()
            err_half = ss_half.frequency_response(1j * w) @ u - g
            err_full = right(ss_full.frequency_response(1j * w) @ u_full) - g
            assert np.abs(err_half).max() > 1e-9 * np.abs(g).max()          # a reduction took place
            assert np.abs(err_full - err_half).max() < 2e-8 * np.abs(g).max()
