"""Balanced reduction of linear aerodynamic state spaces (the wake states of the unsteady VLM).

The unsteady VLM carries one state per wake ring (hundreds for a coupled wing), most of which
are barely controllable from the normalwash or observable in the section loads. Balanced
reduction keeps the few states that matter, with an a-priori bound on the error of the
transfer function:

    sup_w || G(iw) - G_r(iw) ||_2  <=  2 (sigma_{r+1} + ... + sigma_n)

(sigma_i the Hankel singular values; Glover 1984, the bound holds for truncation and for the
singular-perturbation approximation alike). The singular-perturbation approximation
(residualisation: the discarded states follow the kept ones quasi-statically; Liu & Anderson,
Int. J. Control 50, 1989) keeps the steady gain D - C A^-1 B exact, so static and trimmed
states, and a time run started from them, are the same as with the full model; truncation
keeps the high-frequency limit instead. Square-root algorithm (Laub et al., IEEE TAC 32, 1987;
Tombs & Postlethwaite 1987) on low-rank Gramian factors. For the unsteady VLM, whose state
matrix is a sparse wake transport plus a low-rank trailing-edge feedback (SparsePlusLowRank),
they come from the low-rank ADI iteration (structured_gramian_factors: sparse solves, O(n) per
step; measured, one core: 1.2 / 2.0 s of CPU time for the 1472 / 1888 wake states of the bundled
Goland and Patil wings, where the dense iteration takes 7.8 / 16 s, with the same reduced order and
Hankel singular values within 2e-8 of the largest); otherwise (or if ADI fails) from the factored
sign-function iteration (gramian_factors: O(n^3) in matrix products).

Only A, B and C are reduced; the feedthrough D (changed by residualisation) and the rate term
E are the model's. Several input matrices that share the states (e.g. the kinematic and the
gust inputs of one VLM) are reduced in one basis by balancing for their union.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from ._blas import limited
from .errors import AeroInputError

METHODS = ("residualise", "truncate")


@dataclass
class BalancedBasis:
    """Balancing transformation of a stable (A, B, C): x ~ T_r x_b, x_b = T_l x.

    hsv: Hankel singular values (n_min,), descending; T_r (n, k), T_l (k, n) with T_l T_r = I,
    k the states above round-off (sigma > 1e-14 sigma_1); balanced A_b = T_l A T_r."""
    hsv: np.ndarray
    T_r: np.ndarray
    T_l: np.ndarray

    def order_for(self, tolerance):
        """Smallest order r whose error bound 2 sum_{i>r} sigma_i is <= tolerance x sigma_1
        (a relative bound: sigma_1 <= ||G - D||_inf)."""
        if not (np.isfinite(tolerance) and tolerance >= 0):
            raise AeroInputError(f"reduction tolerance: must be >= 0, got {tolerance!r}")
        s = self.hsv[: self.T_r.shape[1]]
        tail = 2.0 * np.concatenate([np.cumsum(s[::-1])[::-1], [0.0]])   # tail[r] = 2 sum_{i >= r}
        return int(np.argmax(tail <= tolerance * s[0])) if s.size else 0

    def error_bound(self, order):
        """A-priori bound 2 sum_{i > order} sigma_i of ||G - G_r||_inf (absolute)."""
        return float(2.0 * np.sum(self.hsv[order:]))


def _compress(Z, rtol=1e-13):
    """A factor with Z Z^T unchanged up to rtol of its largest singular value, with the fewest
    columns (thin QR, then the SVD of R)."""
    Q, R = np.linalg.qr(Z, mode="reduced")
    U, s, _ = np.linalg.svd(R, full_matrices=False)
    keep = s > rtol * s[0] if s.size and s[0] > 0 else np.zeros(s.size, bool)
    return Q @ (U[:, keep] * s[keep][None, :])


def gramian_factors(A, B, C, tolerance=1e-10, max_iterations=100):
    """Factors (L_c, Z_o) of the controllability and observability Gramians, P = L_c L_c^T
    (A P + P A^T + B B^T = 0) and Q = Z_o Z_o^T (A^T Q + Q A + C^T C = 0).

    Sign-function iteration with determinant scaling (Roberts 1980; Benner & Quintana-Orti
    1999): A_{k+1} = (g A_k + (g A_k)^-1) / 2 tends to sign(A) = -I for a Hurwitz A, carrying
    P_{k+1} = (g P_k + A_k^-1 P_k A_k^-T / g) / 2 (dense: the wake's transport excites every
    state, P has full rank) and Q in low-rank factored form (Z_{k+1} = [g^1/2 Z_k,
    g^-1/2 A_k^-T Z_k] / 2^1/2, compressed: the section loads see a few hundred directions).
    Both share one LU and inverse per step (~9 steps); matrix products only, several times faster
    than Bartels-Stewart for the ~10^3 states of a wake. L_c from the eigen-decomposition of P
    (Cholesky fails on its numerically rank-deficient part). Raises AeroInputError when A is
    not stable (the iteration then does not reach -I)."""
    n = A.shape[0]
    identity = np.eye(n)
    A_k, P, Z_o = np.array(A, float), B @ B.T, np.array(C, float).T.copy()
    for _ in range(max_iterations):
        lu = sla.lu_factor(A_k, check_finite=False)
        diag = np.abs(np.diag(lu[0]))
        if not np.all(diag > 0):
            raise AeroInputError("balanced reduction: A is singular (a non-decaying aerodynamic state)")
        g = float(np.exp(-np.mean(np.log(diag))))           # |det A_k|^(-1/n)
        A_inv = sla.lu_solve(lu, identity, check_finite=False)
        P = 0.5 * (g * P + (A_inv @ P @ A_inv.T) / g)
        r = np.sqrt(g)
        Z_o = _compress(np.hstack([r * Z_o, (A_inv.T @ Z_o) / r]) / np.sqrt(2.0))
        A_next = 0.5 * (g * A_k + A_inv / g)
        change = np.linalg.norm(A_next - A_k, 1) / np.linalg.norm(A_next, 1)
        A_k = A_next
        if change < tolerance:
            break
    if not np.allclose(A_k, -identity, rtol=0.0, atol=1e-6):
        raise AeroInputError("balanced reduction: A is not stable (its matrix sign is not -I); "
                             "balanced reduction needs decaying aerodynamic states")
    P = 0.25 * (P + P.T)                                    # the limit is 2 P
    w, V = np.linalg.eigh(P)
    return V * np.sqrt(np.clip(w, 0.0, None))[None, :], Z_o / np.sqrt(2.0)


@dataclass
class SparsePlusLowRank:
    """A state matrix A = S + U W with S sparse (scipy.sparse, n x n) and U (n, r), W (r, n)
    dense, r << n: the unsteady VLM's (S the wake's transport, U W the feedback of the
    trailing-edge circulation into the first wake rings). Solves with A + p I cost one sparse
    LU and an r x r capacitance matrix (Sherman-Morrison-Woodbury)."""
    S: object
    U: np.ndarray
    W: np.ndarray

    def matvec(self, x):
        return self.S @ x + self.U @ (self.W @ x)

    def shifted_solver(self, p, transpose=False):
        """x -> (A + p I)^-1 x (or (A^T + p I)^-1 x), x (n,) or (n, k), p real or complex."""
        import scipy.sparse as sp
        import scipy.sparse.linalg as spla
        S, U, W = (self.S.T, self.W.T, self.U.T) if transpose else (self.S, self.U, self.W)
        dtype = complex if np.iscomplexobj(p) else float
        n = S.shape[0]
        lu = spla.splu(sp.csc_matrix(S + p * sp.identity(n, dtype=dtype, format="csc")))
        Y = lu.solve(np.asarray(U, dtype))
        capacitance = sla.lu_factor(np.eye(U.shape[1]) + W @ Y, check_finite=False)

        def solve(x):
            X = lu.solve(np.asarray(x, np.result_type(x, dtype)))
            return X - Y @ sla.lu_solve(capacitance, W @ X, check_finite=False)

        return solve


def _ritz_values(apply, v, steps):
    """Eigenvalues of the Arnoldi Hessenberg matrix of `apply` from v (at most `steps`)."""
    n = v.size
    Q = np.zeros((n, steps + 1))
    H = np.zeros((steps + 1, steps))
    Q[:, 0] = v / np.linalg.norm(v)
    k = steps
    for j in range(steps):
        w = apply(Q[:, j])
        for _ in range(2):                                # classical Gram-Schmidt, twice
            h = Q[:, :j + 1].T @ w
            H[:j + 1, j] += h
            w = w - Q[:, :j + 1] @ h
        H[j + 1, j] = np.linalg.norm(w)
        if H[j + 1, j] <= 1e-12 * np.linalg.norm(H[:j + 2, j]):
            k = j + 1
            break
        Q[:, j + 1] = w / H[j + 1, j]
    return np.linalg.eigvals(H[:k, :k])


def adi_shifts(structure, v, count=20, steps_a=40, steps_inverse=30):
    """ADI shifts for a stable A (SparsePlusLowRank): Penzl's heuristic (SIAM J. Sci. Comput.
    21, 2000) on the Ritz values of A and of A^-1 from v: the set, closed under conjugation,
    that greedily minimises the largest ADI rational factor over the Ritz values. None when a
    Ritz value is not in the open left half plane (then A may not be stable)."""
    inverse = structure.shifted_solver(0.0)
    ritz = np.concatenate([_ritz_values(structure.matvec, v, steps_a),
                           1.0 / _ritz_values(inverse, v, steps_inverse)])
    ritz = np.where(np.abs(ritz.imag) <= 1e-8 * np.abs(ritz), ritz.real + 0j, ritz)
    if not np.all(ritz.real < 0):
        return None

    def pair(p):
        return [p] if p.imag == 0 else [p, np.conj(p)]

    def factor(shifts):
        shifts = np.asarray(shifts)
        return np.abs(np.prod((shifts[None, :] - ritz[:, None]) / (shifts[None, :] + ritz[:, None]), axis=1))

    chosen = pair(ritz[np.argmin([factor(pair(p)).max() for p in ritz])])
    while len(chosen) < count:
        chosen += pair(ritz[np.argmax(factor(chosen))])
    return np.array(chosen)


class _LowRankSum:
    """Z Z^T accumulated as Q M Q^T (Q orthonormal, n x r; M symmetric, r x r) from column blocks
    V (Z = [Z, V]): each block is split into its part in span(Q) and an orthonormal remainder,
    directions below rtol x the factor's Frobenius norm dropped: O(n r b) per block of b
    columns for a factor of rank r, instead of a QR of the whole growing factor."""

    def __init__(self, n, rtol=1e-13):
        self.Q, self.M, self.rtol, self.trace = np.zeros((n, 0)), np.zeros((0, 0)), rtol, 0.0

    def add(self, V):
        Q = self.Q
        coef = Q.T @ V
        rest = V - Q @ coef
        self.trace += float(np.sum(V * V))                # ||Z||_F^2, the scale of the dropped directions
        floor = self.rtol * np.sqrt(self.trace)
        if np.linalg.norm(rest) <= floor:
            # no direction of the remainder can reach the floor (its singular values are at most
            # its Frobenius norm, which the second pass only lowers): the block lies in span(Q)
            # to rtol; the second pass would change coef by at most that norm (the converging
            # ADI's later half of the blocks: half the compression's cost)
            self.M = self.M + coef @ coef.T
            return
        again = Q.T @ rest                                # re-orthogonalisation (Gram-Schmidt twice)
        rest -= Q @ again
        coef += again
        U, s, Vt = np.linalg.svd(rest, full_matrices=False)
        keep = s > floor
        K = np.vstack([coef, s[keep, None] * Vt[keep]])
        r = Q.shape[1]
        M = np.zeros((r + int(keep.sum()),) * 2)
        M[:r, :r] = self.M
        self.M = M + K @ K.T
        self.Q = np.hstack([Q, U[:, keep]])

    def factor(self):
        w, X = np.linalg.eigh(0.5 * (self.M + self.M.T))
        keep = w > (self.rtol ** 2) * (w.max() if w.size else 0.0)
        return self.Q @ (X[:, keep] * np.sqrt(w[keep])[None, :])


def low_rank_adi(structure, F, shifts, transpose=False, tolerance=1e-11, max_steps=600, compress=False):
    """Factor Z with Z Z^T the solution X of A X + X A^T + F F^T = 0 (A^T in place of A with
    transpose), by the low-rank ADI iteration in its real form for complex shift pairs (Benner,
    Kuerschner & Saak, ETNA 43, 2014), cycling through `shifts`; stopped when the Lyapunov
    residual ||R||_2 = ||W^T W||_2 (W the residual factor) is below tolerance x ||F^T F||_2.
    compress: accumulate Z in compressed form (_LowRankSum: for a factor of low numerical
    rank). Returns None when it does not converge within max_steps."""
    W = np.array(F, float)
    scale = np.linalg.norm(W.T @ W, 2)
    if scale == 0:
        return np.zeros((W.shape[0], 0))
    solvers = {}
    blocks = []
    # directions of the factor below 1e-10 of its norm change Z Z^T by 1e-20 relative, far below
    # the iteration's accuracy (~tolerance): dropped (the dense iteration's _compress keeps 1e-13)
    total = _LowRankSum(W.shape[0], rtol=1e-10) if compress else None
    i = 0
    for _ in range(max_steps):
        j = i % len(shifts)
        p = shifts[j]
        if j not in solvers:
            solvers[j] = structure.shifted_solver(p.real if p.imag == 0 else p, transpose)
        V = solvers[j](W)
        if p.imag == 0:
            V = V.real
            new = [np.sqrt(-2.0 * p.real) * V]
            W = W - 2.0 * p.real * V
            i += 1
        else:                                             # p and its conjugate (the next shift) at once
            gamma, delta = 2.0 * np.sqrt(-p.real), p.real / p.imag
            X = V.real + delta * V.imag
            new = [gamma * X, gamma * np.sqrt(delta ** 2 + 1.0) * V.imag]
            W = W + gamma ** 2 * X
            i += 2
        if total is None:
            blocks += new
        else:
            total.add(np.hstack(new))
        if np.linalg.norm(W.T @ W, 2) <= tolerance * scale:
            return np.hstack(blocks) if total is None else total.factor()
    return None


def structured_gramian_factors(structure, B, C, tolerance=1e-11):
    """Factors (Z_c, Z_o) of the Gramians, P = Z_c Z_c^T, Q = Z_o Z_o^T, of (A, B, C) with A a
    SparsePlusLowRank, by low-rank ADI (O(n) per step instead of the dense iteration's O(n^3):
    the wake's Gramians converge in about 30-80 steps), or None when the shifts or the iteration
    fail (then the dense gramian_factors decides). The controllability factor is not
    compressed (its Gramian has nearly full rank); B is compressed to its rank first."""
    Bf = _compress(np.asarray(B, float))
    v = Bf.sum(axis=1) + 1e-3 * np.linalg.norm(Bf) * np.cos(np.arange(Bf.shape[0]))
    shifts = adi_shifts(structure, v)
    if shifts is None:
        return None
    Z_c = low_rank_adi(structure, Bf, shifts, tolerance=tolerance)
    Z_o = None if Z_c is None else low_rank_adi(structure, np.asarray(C, float).T, shifts, transpose=True,
                                                tolerance=tolerance, compress=True)
    return None if Z_o is None else (Z_c, Z_o)


@limited
def balanced_basis(A, B, C, structure=None) -> BalancedBasis:
    """Balancing transformation of dx/dt = A x + B u, y = C x (A Hurwitz; square-root method
    on the Gramian factors). structure: A as a SparsePlusLowRank (the unsteady VLM's), whose
    Gramians come from low-rank ADI (structured_gramian_factors); without it, or if that fails,
    from the dense sign-function iteration (gramian_factors). Raises AeroInputError if A is not
    stable."""
    A = np.asarray(A, float)
    B = np.atleast_2d(np.asarray(B, float))
    C = np.atleast_2d(np.asarray(C, float))
    n = A.shape[0]
    if A.shape != (n, n) or B.shape[0] != n or C.shape[1] != n:
        raise AeroInputError(f"balanced_basis: A {A.shape}, B {B.shape}, C {C.shape} do not fit")
    factors = None if structure is None else structured_gramian_factors(structure, B, C)
    Lc, Lo = factors if factors is not None else gramian_factors(A, B, C)
    Q, R = np.linalg.qr((Lo.T @ Lc).T)      # Lc may have many more columns than Lo: SVD of its R
    U, s, Vt = np.linalg.svd(R.T, full_matrices=False)
    Vt = Vt @ Q.T
    k = int(np.sum(s > 1e-14 * s[0])) if s.size and s[0] > 0 else 0
    S = 1.0 / np.sqrt(s[:k])
    T_r = Lc @ Vt[:k].T * S[None, :]
    T_l = (S[:, None] * U[:, :k].T) @ Lo.T
    return BalancedBasis(s, T_r, T_l)


_BASES = {}          # content key -> BalancedBasis (the last few; see cached_balanced_basis)
_BASES_KEPT = 4


def _scale_free_key(*matrices, digits=6):
    """A hash of the matrices, each divided by its largest entry and rounded to `digits`
    significant digits: equal for models that differ only by scale factors (and round-off)."""
    import hashlib
    h = hashlib.sha1()
    for M in matrices:
        M = np.asarray(M, float)
        scale = float(np.max(np.abs(M))) if M.size else 1.0
        h.update(np.array(M.shape, np.int64).tobytes())
        h.update(np.round(M / (scale or 1.0), digits).tobytes())
    return h.hexdigest()


def _structure_key(structure, digits=6):
    """A hash of A = S + U W from its parts, equal exactly when _scale_free_key(A) would be (up to
    round-off): S, U and W each divided by its largest entry, and the ratio of the scale of S to
    those of U W (A and c A give the same key; A and S + c U W do not). The parts hold a few
    per cent of the dense A's entries (the VLM wake: 130 000 of 3.6 million)."""
    import hashlib
    S = structure.S.tocsr()
    S.sort_indices()
    scales = [float(np.max(np.abs(M))) if M.size else 1.0 for M in (S.data, structure.U, structure.W)]
    h = hashlib.sha1()
    h.update(np.array(S.shape, np.int64).tobytes())
    h.update(S.indptr.astype(np.int64).tobytes())
    h.update(S.indices.astype(np.int64).tobytes())
    ratio = scales[0] / ((scales[1] * scales[2]) or 1.0)
    h.update(np.array([float(f"{ratio:.{digits}g}")]).tobytes())
    h.update(_scale_free_key(S.data, structure.U, structure.W, digits=digits).encode())
    return h.hexdigest()


def cached_balanced_basis(A, B, C, structure=None) -> BalancedBasis:
    """balanced_basis(A, B, C), kept for the last few models: a model that differs from a kept
    one only by scale factors of A, B and C (the unsteady VLM of the same lattice and flow
    direction at another speed or density, e.g. every coupling of a gust family or a speed
    sweep) reuses its basis (it balances it up to a constant state scaling). With structure (A
    as a SparsePlusLowRank) the key of A comes from its parts (_structure_key)."""
    key = (_scale_free_key(A, B, C) if structure is None
           else _structure_key(structure) + _scale_free_key(B, C))
    basis = _BASES.get(key)
    if basis is None:
        basis = balanced_basis(A, B, C, structure)
        while len(_BASES) >= _BASES_KEPT:
            _BASES.pop(next(iter(_BASES)))
        _BASES[key] = basis
    return basis


@dataclass
class ReducedOperator:
    """A reduction of order r of a model with states x (n): the reduced system of each input
    set is reduce(B, D) -> (A_r, B_r, C_r, D_r); for the steady start x_r0 = -A_r^-1 B_r u0."""
    basis: BalancedBasis
    order: int
    method: str
    A_b: np.ndarray       # balanced A (k, k)
    C_b: np.ndarray       # balanced C (p, k)

    @property
    def error_bound(self):
        """2 sum of the discarded Hankel singular values (absolute, output units per input unit)."""
        return self.basis.error_bound(self.order)

    @property
    def relative_error_bound(self):
        s1 = self.basis.hsv[0] if self.basis.hsv.size else 1.0
        return self.error_bound / s1 if s1 > 0 else 0.0

    def matrices(self, B, D):
        """(A_r, B_r, C_r, D_r) of the reduced model for the full input matrix B (n, m) and
        feedthrough D (p, m)."""
        r, k = self.order, self.A_b.shape[0]
        B_b = self.basis.T_l @ B
        A11, C1, B1 = self.A_b[:r, :r], self.C_b[:, :r], B_b[:r]
        if self.method == "truncate" or r == k:
            return A11, B1, C1, D
        A12, A21, A22 = self.A_b[:r, r:], self.A_b[r:, :r], self.A_b[r:, r:]
        B2, C2 = B_b[r:], self.C_b[:, r:]
        lu = sla.lu_factor(A22)
        X_A, X_B = sla.lu_solve(lu, A21), sla.lu_solve(lu, B2)      # A22^-1 [A21, B2]
        return A11 - A12 @ X_A, B1 - A12 @ X_B, C1 - C2 @ X_A, D - C2 @ X_B


def reduce_operator(A, B, C, tolerance=1e-5, order=None, method="residualise", basis=None,
                    structure=None) -> ReducedOperator:
    """Balanced reduction of (A, B, C) (B: the union of every input set that shares the states).

    tolerance: relative error bound 2 sum_{i>r} sigma_i / sigma_1 that fixes the order r (used
    when ``order`` is None); order: the order directly (clipped to the states above round-off).
    method: 'residualise' (singular-perturbation approximation, exact steady gain; default)
    or 'truncate'. basis: a BalancedBasis to reuse for a model that differs from the one it
    balanced only by scale factors of A, B and C (the unsteady VLM at another speed or density:
    A and B scale with the speed, C with density x speed, so the Gramians scale and the basis
    balances it up to a constant state scaling, which neither truncation nor residualisation
    sees); default: cached_balanced_basis(A, B, C, structure) (structure: A as a
    SparsePlusLowRank, see balanced_basis)."""
    if method not in METHODS:
        raise AeroInputError(f"reduction method: must be one of {METHODS}, got {method!r}")
    if basis is None:
        basis = cached_balanced_basis(A, B, C, structure)
    k = basis.T_r.shape[1]
    if order is None:
        r = basis.order_for(tolerance)
    else:
        if int(order) < 0:
            raise AeroInputError(f"reduction order: must be >= 0, got {order!r}")
        r = min(int(order), k)
    # A T_r from the sparse-plus-low-rank parts when given (the dense product is O(n^2 k))
    A_T_r = structure.matvec(basis.T_r) if structure is not None else np.asarray(A, float) @ basis.T_r
    A_b = basis.T_l @ A_T_r
    C_b = np.asarray(C, float) @ basis.T_r
    return ReducedOperator(basis, r, method, A_b, C_b)


def mirror_coordinates(p_x):
    """Orthonormal sparse bases (V_s, V_a) of the states that a mirror permutation p_x (an
    involution: state i of the mirrored system is state p_x[i]) leaves unchanged and reverses:
    (e_i + e_p(i)) / sqrt 2 and (e_i - e_p(i)) / sqrt 2 per pair, e_i for a state on the plane."""
    import scipy.sparse as sp
    p_x = np.asarray(p_x, dtype=int)
    n = p_x.size
    if not np.array_equal(p_x[p_x], np.arange(n)):
        raise AeroInputError("mirror permutation: must be an involution")
    i = np.arange(n)
    pairs = i[i < p_x]
    fixed = i[i == p_x]
    c = 1.0 / np.sqrt(2.0)
    n_s = pairs.size + fixed.size
    rows = np.concatenate([pairs, p_x[pairs], fixed])
    cols = np.concatenate([np.arange(pairs.size), np.arange(pairs.size), pairs.size + np.arange(fixed.size)])
    V_s = sp.csc_matrix((np.r_[np.full(2 * pairs.size, c), np.ones(fixed.size)], (rows, cols)), shape=(n, n_s))
    V_a = sp.csc_matrix((np.r_[np.full(pairs.size, c), np.full(pairs.size, -c)],
                         (np.r_[pairs, p_x[pairs]], np.r_[np.arange(pairs.size), np.arange(pairs.size)])),
                        shape=(n, pairs.size))
    return V_s, V_a


@dataclass
class MirrorReducedOperator(ReducedOperator):
    """A ReducedOperator of a mirror-symmetric model whose symmetric and antisymmetric parts were
    balanced and truncated separately (reduce_mirror_symmetric); parts: their (order, error bound
    2 sum sigma_discarded, sigma_1)."""
    parts: tuple = ()

    @property
    def error_bound(self):
        # the parts are decoupled in symmetric / antisymmetric inputs and outputs: the larger
        return max((b for _, b, _ in self.parts), default=0.0)

    @property
    def relative_error_bound(self):
        s1 = max((s for _, _, s in self.parts), default=0.0)
        return self.error_bound / s1 if s1 > 0 else 0.0


def reduce_mirror_symmetric(A, B, C, p_x, tolerance=1e-5, method="residualise", structure=None):
    """Balanced reduction of a mirror-symmetric (A, B, C) (p_x its state permutation: A and the
    input and output maps commute with the mirror) in its symmetric and antisymmetric states
    (mirror_coordinates), each part balanced for itself and truncated to the relative bound
    `tolerance` of its own sigma_1. The two parts are decoupled (A is block diagonal in them,
    symmetric inputs reach only symmetric outputs), so the model's error is the larger of the
    parts' and stays within tolerance x sigma_1 of the whole; and the symmetric part is the
    model a half lattice with its mirror image has (the same Hankel singular values), reduced
    the same way: a full-span model reduces to its half model's symmetric response plus its
    antisymmetric one. Reducing the whole model at once keeps another basis: its order follows
    the sum of both parts' discarded values, so its symmetric part is truncated elsewhere.

    The kept states are [symmetric, antisymmetric]; the basis projects the whole (A, C) (a
    round-off asymmetry is kept, not dropped). structure: A as a SparsePlusLowRank."""
    if method not in METHODS:
        raise AeroInputError(f"reduction method: must be one of {METHODS}, got {method!r}")
    A = np.asarray(A, float)
    B = np.asarray(B, float)
    C = np.asarray(C, float)
    kept_r, kept_l, rest_r, rest_l, hsv_kept, hsv_rest, parts = [], [], [], [], [], [], []
    for V in mirror_coordinates(p_x):
        if V.shape[1] == 0:
            continue
        A_p = np.asarray(V.T @ np.asarray(V.T @ A.T).T)
        B_p = np.asarray(V.T @ B)
        C_p = np.asarray(V.T @ C.T).T
        part_structure = None
        if structure is not None:
            part_structure = SparsePlusLowRank((V.T @ structure.S @ V).tocsc(), np.asarray(V.T @ structure.U),
                                               np.asarray(V.T @ structure.W.T).T)
        basis = cached_balanced_basis(A_p, B_p, C_p, part_structure)
        r = basis.order_for(tolerance)
        k = basis.T_r.shape[1]
        kept_r.append(V @ basis.T_r[:, :r])
        rest_r.append(V @ basis.T_r[:, r:k])
        kept_l.append(np.asarray((V @ basis.T_l[:r].T).T))
        rest_l.append(np.asarray((V @ basis.T_l[r:k].T).T))
        hsv_kept.append(basis.hsv[:r])
        hsv_rest.append(basis.hsv[r:k])
        parts.append((r, basis.error_bound(r), float(basis.hsv[0]) if basis.hsv.size else 0.0))
    T_r = np.hstack(kept_r + rest_r)
    T_l = np.vstack(kept_l + rest_l)
    A_T_r = structure.matvec(T_r) if structure is not None else A @ T_r
    basis = BalancedBasis(np.concatenate(hsv_kept + hsv_rest), T_r, T_l)
    return MirrorReducedOperator(basis, sum(r for r, _, _ in parts), method, T_l @ A_T_r, C @ T_r,
                                 parts=tuple(parts))
