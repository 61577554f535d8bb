"""Stability sweeps over flight speed: static aeroelastic state, coupled linearisation and
eigenvalues at each speed, mode tracking by eigenvector correlation (MAC with assignment, not
frequency sorting), flutter (first oscillatory mode crossing into Re > 0) and divergence (the
steady aeroelastic tangent stiffness losing positive definiteness), each refined by bisection.

Only eigenvalues that belong to the structure can continue a structural mode: each eigenvalue's
structural share is the part of its participation factors (Perez-Arriaga, Verghese & Schweppe,
IEEE Trans. PAS-101, 1982) carried by the structural states [q, q_t]: about 1 for a structural
mode, about 0 for an aerodynamic lag or wake eigenvalue. Candidates for a structural branch need a
share >= STRUCTURAL_SHARE and are assigned by MAC x share, at the first speed and from speed to
speed, so a wake eigenvalue whose structural part resembles a structural mode is never taken for
it. A sweep whose first speed is already unstable reports the
unstable eigenvalues there (SweepResult.unstable_at_start) instead of a flutter point.
"""
from dataclasses import dataclass, field, replace
import time

import numpy as np
import scipy.linalg as sl
from scipy.optimize import linear_sum_assignment

from .aeroelastic import static_aeroelastic, linearise_coupled
from .static import StaticSettings
from .modes import complex_member_motion
from .mode_tracking import mac_matrix
from .linear import LinearStructure
from ..errors import SolverError, InputError


@dataclass
class StabilityPoint:
    """Flutter or divergence point: speed (m/s), frequency_rad_s (0 for divergence), mode
    (index of the tracked mode or -1), eigenvalue at the crossing; for flutter also state
    (SystemState: the static aeroelastic equilibrium at the flutter speed), tip_deflection_G (3,)
    there (m, of the coupling's member) and mode_shape (dict s, flap, twist: the complex flutter
    mode along the member, see modes.complex_member_motion)."""

    speed: float
    frequency_rad_s: float
    mode: int
    eigenvalue: complex = 0j
    state: object = None
    tip_deflection_G: np.ndarray = None
    mode_shape: dict = None


@dataclass
class UnstableMode:
    """An eigenvalue with Re > 0 at the first speed of a sweep: eigenvalue (Im >= 0), mode
    (index of the tracked mode it is, or -1: not a tracked structural mode), label (the tracked
    mode's label, or 'aerodynamic' / 'structural' by its share) and structural_share (about 1
    for a structural, about 0 for an aerodynamic eigenvalue: see eigen_with_shares)."""

    eigenvalue: complex
    mode: int
    label: str
    structural_share: float


@dataclass
class SweepResult:
    """speeds (k,); eigenvalues (k, m) tracked modes (Im >= 0); labels (m,) of the tracked modes
    (the in-vacuo structural mode each continues: dominant motion, frequency);
    structural_shares (k, m) of the tracked eigenvalues (see eigen_with_shares);
    min_static_stiffness (k,) smallest real part of the eigenvalues of the steady aeroelastic
    tangent stiffness (divergence where it crosses zero); flutter, divergence:
    StabilityPoint or None (flutter: the first loss of stability of a tracked mode inside the
    range; None also when the system is already unstable at the first speed);
    unstable_at_start: list of UnstableMode, the eigenvalues with Re > 0 at the first speed
    (empty when the sweep starts stable: then flutter None means no flutter in the range);
    divergent_at_start: the steady tangent stiffness is already indefinite at the first speed;
    timings (s) of static solves, Jacobians and eigen-solves; stopped: message when the static
    equilibrium was lost before the last speed (the sweep ends there); reused_reference: the
    evaluations that reused an unloaded reference state instead of a static solve
    (unloaded_reference)."""

    speeds: np.ndarray
    eigenvalues: np.ndarray
    labels: list
    min_static_stiffness: np.ndarray
    flutter: StabilityPoint = None
    divergence: StabilityPoint = None
    timings: dict = field(default_factory=dict)
    stopped: str = None
    structural_shares: np.ndarray = None
    unstable_at_start: list = field(default_factory=list)
    divergent_at_start: bool = False
    reused_reference: int = 0


#: least structural share of an eigenvalue that may continue a structural mode. Measured (see
#: eigen_with_shares): the wake eigenvalues that resemble the Goland wing's torsion (MAC 0.99 on
#: the structural coordinates at 100 m/s, VLM) have shares within +-0.03; hybrid modes, e.g. the
#: heavily damped first flap of the Patil wing (in-vacuo 2.25 rad/s) split between the
#: structure and the lag or wake states, go down to 0.23. Among the candidates, the assignment
#: weighs the MAC with the share (_score), so that a hybrid is taken only when it correlates
#: better than every structural eigenvalue.
STRUCTURAL_SHARE = 0.1


def unloaded_reference(coupling, state, system):
    """True when the static aeroelastic state at one speed is the static state at every speed,
    with a structural linearisation that does not depend on the speed: the model's reference
    configuration (q = q_t = 0 exactly: no gravity or other load deforms it) with no steady
    strip loads there (system.y0 exactly zero: zero incidence, flat wing), the linear operator's
    aerodynamics (no nonlinear steady model, no added-mass element) and no gust. Then the
    steady loads stay zero at any speed (the strip inputs at rest scale with it), the
    equilibrium stays the reference configuration, and only the aerodynamic terms of the coupled
    system change (the strip Jacobians and the operator, both cached per flow direction)."""
    return bool(not np.any(state.q) and not np.any(state.q_t) and not np.any(system.y0)
                and coupling.steady_model is None and coupling.added_mass_object is None
                and coupling.flow.gust is None)


class _Evaluator:
    """Static solve + linearisation + eigen-solve at one speed, with timings. When the first
    static state is an unloaded reference (unloaded_reference), later speeds reuse it and its
    structural linearisation instead of solving again (`reused` counts them)."""

    def __init__(self, coupling, static_settings, structural_modes=None):
        self.coupling = coupling
        self.static_settings = static_settings
        self.timings = {"static": 0.0, "jacobian": 0.0, "eigen": 0.0}
        self.reference = None     # (state, LinearStructure, load map) of an unloaded reference state
        self.reused = 0
        self.structural_modes = structural_modes
        self.modal_basis = None   # (free, Phi) of the first speed's structure (modal_projection)

    def __call__(self, speed, vectors=True, eigen=True):
        """(system, lam, Z, share) at speed; Z and share (structural shares) None unless vectors,
        lam too unless eigen (the system alone, e.g. for its steady stiffness margin)."""
        cp = self.coupling
        flow = replace(cp.flow, speed=float(speed))
        t0 = time.perf_counter()
        if self.reference is None:
            state = static_aeroelastic(cp, replace(self.static_settings), flow=flow).state
            structure, load_map = None, None
        else:
            (state, structure, load_map), self.reused = self.reference, self.reused + 1
        t1 = time.perf_counter()
        system = linearise_coupled(cp, state, structure=structure, flow=flow, load_map=load_map)
        if self.reference is None and unloaded_reference(cp, state, system):
            self.reference = (state, system.structure, (system.G, system.T_c))
        if self.structural_modes is not None:
            if self.modal_basis is None:
                self.modal_basis = structural_mode_basis(system.structure, self.structural_modes)
            system = modal_projection(system, self.modal_basis)
        t2 = time.perf_counter()
        if not eigen:
            lam, Z, share = None, None, None
        elif vectors:
            lam, Z, share = eigen_with_shares(system)
        else:
            (lam, Z), share = system.eigen(vectors=False), None
        t3 = time.perf_counter()
        self.timings["static"] += t1 - t0
        self.timings["jacobian"] += t2 - t1
        self.timings["eigen"] += t3 - t2
        return system, lam, Z, share

    def nearest(self, speed, target, max_frequency=None):
        """(system, lam, z, share) at speed of the structural eigenvalue nearest target (see
        nearest_structural)."""
        system = self(speed, eigen=False)[0]
        t0 = time.perf_counter()
        try:
            return (system,) + nearest_structural(system, target, max_frequency)
        finally:
            self.timings["eigen"] += time.perf_counter() - t0


class ModalStructure(LinearStructure):
    """A LinearStructure in the coordinates eta of a modal basis Phi (n_free, m) of another
    (`base`): q_free = Phi eta; M, K, D are Phi^T (M, K, D) Phi and expand maps eta to the full
    ODE2 vector."""

    def __init__(self, base, Phi):
        super().__init__(M=Phi.T @ base.M @ Phi, K=Phi.T @ base.K @ Phi, D=Phi.T @ base.D @ Phi,
                         free=base.free, n_ode2=base.n_ode2)
        self.base, self.Phi = base, Phi

    def expand(self, x_modal):
        return self.base.expand(self.Phi @ np.asarray(x_modal))


def structural_mode_basis(structure, n_modes):
    """(free, Phi): the n_modes lowest flexible in-vacuo modes (n_free, n_modes) of a
    LinearStructure (w^2 > 1e-6, as the sweep's tracked modes), mass-normalised."""
    from .modes import eigen_ode2
    w2, X = eigen_ode2(structure.M, structure.K)
    X = np.real(X[:, w2 > 1e-6][:, :n_modes])
    if X.shape[1] < n_modes:
        raise SolverError(f"structural_modes: the structure has only {X.shape[1]} flexible modes, "
                          f"{n_modes} asked for")
    mass = np.einsum("ij,ij->j", X, structure.M @ X)
    return structure.free, X / np.sqrt(mass)[None, :]


def modal_projection(system, basis):
    """CoupledLinearSystem of `system` (states [q, q_t, x_a]) projected on a modal basis of the
    structure (structural_mode_basis: (free, Phi)): q = Phi eta, q_t = Phi eta_t, the structural
    equations tested with Phi^T (Galerkin), the aerodynamic states kept; states [eta, eta_t, x_a]
    and structure a ModalStructure. An opt-in approximation of the beam (a truncated modal
    basis, as SHARPy's linear flutter analysis uses): its error against the full model is
    measured, not bounded (benchmarks/peers/speed.py)."""
    free, Phi = basis
    if not np.array_equal(free, system.structure.free):
        raise SolverError("structural_modes: the free coordinates changed along the sweep")
    n, m = system.n_q, Phi.shape[1]
    na = system.A.shape[0] - 2 * n
    A, E = system.A, system.E
    s = slice(n, 2 * n)
    A_m = np.zeros((2 * m + na, 2 * m + na))
    E_m = np.zeros_like(A_m)
    A_m[:m, m:2 * m] = np.eye(m)
    E_m[:m, :m] = np.eye(m)
    A_m[m:2 * m, :m] = Phi.T @ A[s, :n] @ Phi
    A_m[m:2 * m, m:2 * m] = Phi.T @ A[s, s] @ Phi
    E_m[m:2 * m, m:2 * m] = Phi.T @ E[s, s] @ Phi
    if na:
        A_m[m:2 * m, 2 * m:] = Phi.T @ A[s, 2 * n:]
        A_m[2 * m:, :m] = A[2 * n:, :n] @ Phi
        A_m[2 * m:, m:2 * m] = A[2 * n:, s] @ Phi
        A_m[2 * m:, 2 * m:] = A[2 * n:, 2 * n:]
        E_m[2 * m:, 2 * m:] = E[2 * n:, 2 * n:]
    lin = ModalStructure(system.structure, Phi)
    return replace(system, A=A_m, E=E_m, structure=lin, T_q=system.T_q @ Phi, T_v=system.T_v @ Phi,
                   rigid_position_columns=None,
                   G=Phi.T @ system.G,
                   K_steady=None if system.K_steady is None else Phi.T @ system.K_steady @ Phi,
                   D_steady=None if system.D_steady is None else Phi.T @ system.D_steady @ Phi,
                   T_c=None if system.T_c is None else system.T_c @ Phi)


def eigen_with_shares(system, shift=0.1234):
    """Finite eigenvalues lam (k,), right eigenvectors Z (nz, k) and structural shares (k,) of a
    CoupledLinearSystem (the shift-invert of CoupledLinearSystem.eigen, with left vectors).

    Share of eigenvalue j: Re of the sum over the structural states [q, q_t] of its
    participation factors p_ij = conj(y_ij) z_ij / (y_j^H z_j) (y, z: left and right
    eigenvectors of S = (A - s E)^-1 E). The p_ij do not depend on the scaling of the
    eigenvectors or of the individual states (the aerodynamic states have no energy metric of
    their own) and sum to 1 over all states: the share is 1 for a mode of the structure alone
    and 0 for one of the aerodynamic states alone. Measured (Goland and Patil wings, strip with
    fitted lags, Jones, Peters inflow, VLM): lightly damped structural modes 0.95-1.07; the wake
    eigenvalues whose structural part looks like the Goland torsion (MAC 0.99) within +-0.03;
    heavily damped modes are hybrids (Patil first flap 0.23-0.66, Goland first bending 0.84 at
    200 m/s). The signed sum, not the sum of |p_ij|: near-degenerate aerodynamic
    eigenvalues (identical inflow states on every strip) give the structural modes large
    participation factors of opposite signs on those states, which cancel (sum |p_ij| up to 300
    for a Peters-inflow bending mode whose signed share is 0.98)."""
    S = np.linalg.solve(system.A - shift * system.E, system.E)
    mu, Y, Z = sl.eig(S, left=True, right=True, overwrite_a=True, check_finite=False)
    keep = np.abs(mu) > 1e-10 * np.abs(mu).max()
    lam = shift + 1.0 / mu[keep]
    Y, Z = Y[:, keep], Z[:, keep]
    p = np.conj(Y) * Z
    total = p.sum(axis=0)
    total = np.where(np.abs(total) > 0, total, 1.0)
    share = np.real(p[:2 * system.n_q].sum(axis=0) / total)
    return lam, Z, share


def nearest_structural(system, target, max_frequency=None, shift=0.1234):
    """(lam, z, share): the eigenvalue nearest target among the candidates of a structural
    branch (_candidates: Im > 0, structural share >= STRUCTURAL_SHARE, |lam| <= max_frequency),
    its right eigenvector z (nz,) and share, as eigen_with_shares would pick them, for about
    half its cost: the eigenvalues alone, then the shares of the oscillatory ones from the
    nearest outwards, each from its right and left vectors by inverse iteration, until one is
    structural. Raises SolverError when none is."""
    lam, _ = system.eigen(shift=shift, vectors=False)
    osc = lam.imag > 1e-6 * np.maximum(np.abs(lam), 1.0)
    if max_frequency is not None:
        osc &= np.abs(lam) <= max_frequency
    for j in np.nonzero(osc)[0][np.argsort(np.abs(lam[osc] - target))]:
        z, share = _vector_and_share(system, lam[j], shift)
        if share >= STRUCTURAL_SHARE:
            return lam[j], z, share
    raise SolverError(f"no structural eigenvalue left near {target:.4g} during the flutter bisection")


def _vector_and_share(system, lam, shift, steps=3):
    """Right eigenvector z (unit norm, largest entry real, as LAPACK's) of the eigenvalue lam of
    the pencil (A, E) and its structural share (eigen_with_shares: the participation factors
    with the left vector of S = (A - s E)^-1 E, y = (A - s E)^H w for the pencil's left vector
    w), by inverse iteration on one LU of A - lam E."""
    P = system.A - lam * system.E
    lu = sl.lu_factor(P, check_finite=False)
    start = 1.0 + 0.1 * np.cos(np.arange(P.shape[0]))
    z, w = start.astype(complex), start.astype(complex)
    for _ in range(steps):
        z = sl.lu_solve(lu, z, check_finite=False)
        z /= np.linalg.norm(z)
        w = sl.lu_solve(lu, w, trans=2, check_finite=False)
        w /= np.linalg.norm(w)
    big = np.argmax(np.abs(z))
    z = z * (np.conj(z[big]) / np.abs(z[big]))
    y = (system.A - shift * system.E).conj().T @ w
    p = np.conj(y) * z
    total = p.sum()
    share = float(np.real(p[:2 * system.n_q].sum() / total)) if total != 0 else 0.0
    return z, share


def steady_stiffness_margin(system):
    """Divergence margin of the steady aeroelastic tangent stiffness K_ss = K - G D_ss T_q
    (aerodynamic states at their steady limit): the smallest real eigenvalue of K^-1 K_ss (K the
    structural tangent), which is 1 without air and passes through zero where det K_ss does, i.e.
    at static divergence. Only real eigenvalues count: a complex pair's real part can cross zero
    without det K_ss changing (measured with bend-twist coupled sections: the eigenvalues of
    the diagonally scaled K_ss, the measure used before, crossed zero at the uncoupled
    divergence speed, 37.2 m/s, for a wing that diverges at 47 m/s). When K is singular
    (free-free), the smallest real part of the eigenvalues of K_ss with rows and columns scaled
    by the stiffness diagonal."""
    n = system.n_q
    K = -system.A[n:2 * n, :n]
    na = system.A.shape[0] - 2 * n
    if na:  # steady limit of the aerodynamic states
        A_a = system.A[2 * n:, 2 * n:]
        B_q = system.A[2 * n:, :n]
        C_g = system.A[n:2 * n, 2 * n:]
        K = K + C_g @ np.linalg.solve(A_a, B_q)
    try:
        lu = sl.lu_factor(system.structure.K, check_finite=False)
        if not np.all(np.isfinite(lu[0])) or np.min(np.abs(np.diag(lu[0]))) <= 1e-14 * np.max(np.abs(np.diag(lu[0]))):
            raise sl.LinAlgError("singular structural stiffness")
        nu = np.linalg.eigvals(sl.lu_solve(lu, K))
        real = nu.real[np.abs(nu.imag) <= 1e-8 * np.maximum(1.0, np.abs(nu))]
        return float(np.min(real)) if real.size else 1.0
    except (sl.LinAlgError, ValueError):
        d = np.sqrt(np.abs(np.diag(system.structure.K)))
        d = np.where(d > 0, d, 1.0)
        lam = np.linalg.eigvals(K / np.outer(d, d))
        return float(np.min(lam.real))


def _score(X, Y, share):
    """Assignment score of the columns of X (tracked mode shapes) against the candidates' shapes
    Y with structural shares share: MAC on the structural coordinates times the share (clipped
    to [0, 1]), so that among similar shapes the eigenvalue of the structure wins over one of
    the aerodynamic states."""
    return mac_matrix(X, Y) * np.clip(share, 0.0, 1.0)[None, :]


def _structural_start(model, system, lam, Z, share, osc, n_modes):
    """Indices (into lam) of the coupled modes that continue the n_modes lowest in-vacuo
    structural modes (assignment on _score among the candidates osc: pass only eigenvalues with
    a structural share, so that aerodynamic (wake, lag) eigenvalues are never mistaken for
    structural modes); -1 where no candidate is left."""
    from .modes import eigen_ode2, classify
    lin = system.structure
    w2, X = eigen_ode2(lin.M, lin.K)
    keep = w2 > 1e-6   # flexible modes (omega > 1e-3 rad/s)
    X, w = X[:, keep][:, :n_modes], np.sqrt(w2[keep][:n_modes])
    rows, cols = linear_sum_assignment(-_score(X, Z[:system.n_q, osc], share[osc]))
    pick = np.full(X.shape[1], -1)
    pick[rows] = osc[cols]
    labels = [f"{classify(model, lin.expand(X[:, j]))[1]} {w[j]:.3g} rad/s" for j in range(X.shape[1])]
    return pick, labels


def _candidates(lam, share, max_frequency):
    """Indices of the oscillatory eigenvalues (Im > 0) with a structural share of at least
    STRUCTURAL_SHARE (and |lam| <= max_frequency)."""
    osc = (lam.imag > 1e-6 * np.maximum(np.abs(lam), 1.0)) & (share >= STRUCTURAL_SHARE)
    if max_frequency is not None:
        osc &= np.abs(lam) <= max_frequency
    return np.nonzero(osc)[0]


def _unstable(lam):
    """Mask of the eigenvalues (Im >= 0) with Re > 0 beyond round-off."""
    return (lam.imag >= 0) & (lam.real > 1e-7 * np.maximum(np.abs(lam), 1.0))


def sweep(coupling, speeds, n_modes=6, max_frequency=None, static_settings=None, refine=True, tolerance=1e-4,
          progress=None, structural_modes=None):
    """Eigenvalues of coupling's aeroelastic system over speeds (m/s, ascending), tracking the
    coupled modes continuing the n_modes lowest structural modes (only eigenvalues with a
    structural share >= STRUCTURAL_SHARE are candidates, assigned by MAC x share, at the first
    speed and from speed to speed). Returns a SweepResult with flutter and divergence located
    (and refined by bisection to tolerance relative speed when refine). When the first speed is
    already unstable, the unstable eigenvalues are in result.unstable_at_start and flutter is
    None (the flutter speed lies below the range). progress: optional callable
    progress(done, total, note), called after each speed. structural_modes: opt-in
    approximation, the coupled systems projected on that many lowest in-vacuo modes of the first
    speed's structure (modal_projection; None, the default: the full beam model)."""
    speeds = np.asarray(speeds, dtype=float)
    total = len(speeds)
    static_settings = static_settings or StaticSettings(n_steps=4)
    if structural_modes is not None and (int(structural_modes) != structural_modes or structural_modes < n_modes):
        raise InputError("structural_modes", f"must be an integer >= n_modes ({n_modes}), got {structural_modes!r}")
    ev = _Evaluator(coupling, static_settings, structural_modes)
    tracked, shares, margins = [], [], []
    prev_vectors = None
    unstable_at_start = []
    stopped = None
    for k, V in enumerate(speeds):
        try:
            system, lam, Z, share = ev(V)
        except SolverError as error:  # keep what was computed; report where equilibrium was lost
            if k < 2:
                raise
            stopped = str(error)
            speeds = speeds[:k]
            if progress is not None:
                progress(total, total, f"stopped at V = {V:g} m/s: no static equilibrium")
            break
        n_q = system.n_q
        cand = _candidates(lam, share, max_frequency)
        if prev_vectors is None:
            pick, labels = _structural_start(coupling.model, system, lam, Z, share, cand, n_modes)
            prev_vectors = np.zeros((n_q, len(pick)), dtype=complex)
            seen = np.zeros(len(pick), dtype=bool)
        else:  # modes never found at the first speed stay unassigned
            alive = np.nonzero(seen)[0]
            rows, cols = linear_sum_assignment(-_score(prev_vectors[:, alive], Z[:n_q, cand], share[cand]))
            pick = np.full(prev_vectors.shape[1], -1)
            pick[alive[rows]] = cand[cols]
        found = pick >= 0
        seen |= found
        safe = np.maximum(pick, 0)
        tracked.append(np.where(found, lam[safe], np.nan + 0j))
        shares.append(np.where(found, share[safe], np.nan))
        prev_vectors = np.where(found[None, :], Z[:n_q, safe], prev_vectors)
        if k == 0:
            unstable_at_start = _unstable_modes(lam, share, pick, labels, max_frequency)
        margins.append(steady_stiffness_margin(system))
        if progress is not None:
            progress(k + 1, total, f"V = {V:g} m/s")
    eig = np.array(tracked)
    margins = np.array(margins)
    result = SweepResult(speeds=speeds, eigenvalues=eig, labels=labels, min_static_stiffness=margins,
                         stopped=stopped, structural_shares=np.array(shares), unstable_at_start=unstable_at_start,
                         divergent_at_start=bool(margins[0] <= 0))
    if not unstable_at_start:
        result.flutter = _locate_flutter(ev, speeds, eig, refine, tolerance, max_frequency)
        if result.flutter is not None:
            _describe_flutter(ev, result.flutter, max_frequency)
    result.divergence = _locate_divergence(ev, speeds, margins, refine, tolerance)
    result.timings = dict(ev.timings)
    result.reused_reference = ev.reused
    return result


def _unstable_modes(lam, share, pick, labels, max_frequency=None):
    """UnstableMode list of the eigenvalues with Re > 0 (Im >= 0), most unstable first: the
    tracked modes and any other eigenvalue in their band, |lam| <= max_frequency or, without
    it, <= 2 x the largest tracked |lam| (far above it lie only the numerically infinite
    eigenvalues of massless coordinates, ~1e10 with an arbitrary sign)."""
    tracked = pick[pick >= 0]
    if max_frequency is not None:
        band = max_frequency
    else:
        band = 2.0 * np.abs(lam[tracked]).max() if tracked.size else np.inf
    modes = []
    for j in np.nonzero(_unstable(lam) & (np.abs(lam) <= band))[0]:
        hit = np.nonzero(pick == j)[0]
        if hit.size:
            mode, label = int(hit[0]), labels[hit[0]]
        else:
            mode, label = -1, "structural" if share[j] >= 0.5 else "aerodynamic"
        modes.append(UnstableMode(eigenvalue=complex(lam[j]), mode=mode, label=label,
                                  structural_share=float(share[j])))
    return sorted(modes, key=lambda m: -m.eigenvalue.real)


def _describe_flutter(ev, point, max_frequency=None):
    """Static state, tip deflection and complex mode shape at the flutter speed (one more
    static solve and linearisation, at the point itself)."""
    cp = ev.coupling
    try:
        system, lam, Z, share = ev(point.speed)
    except SolverError:
        return
    cand = _candidates(lam, share, max_frequency)
    if cand.size == 0:
        return
    j = int(cand[np.argmin(np.abs(lam[cand] - point.eigenvalue))])
    point.state = cp.model.state()
    point.tip_deflection_G = np.array(cp.model.tip_displacement(cp.member))
    point.mode_shape = complex_member_motion(cp.model, cp.member, system, Z[:, j])


def _damping_crossing(eig, speeds):
    """First (k, mode) where a tracked mode's real part goes from < 0 to >= 0."""
    re = eig.real
    for k in range(len(speeds) - 1):
        for j in range(eig.shape[1]):
            a, b = re[k, j], re[k + 1, j]
            scale = 1e-7 * max(abs(eig[k, j]), 1.0)
            if np.isfinite(a) and np.isfinite(b) and a < -scale and b >= -scale:
                return k, j
    return None


def _bracket_guess(lo, hi, f_lo, f_hi, tolerance):
    """Next speed inside the bracket [lo, hi] of a sign change of f: the secant (regula falsi)
    guess, bisection when it falls outside, and kept at least half the tolerance (relative
    speed) from either end, so that a guess that lands next to the root closes the bracket to
    the tolerance with one more evaluation (instead of creeping in from one side)."""
    mid = lo - f_lo * (hi - lo) / (f_hi - f_lo) if f_hi != f_lo else 0.5 * (lo + hi)
    if not (lo < mid < hi):
        return 0.5 * (lo + hi)
    margin = min(0.5 * tolerance * hi, 0.25 * (hi - lo))
    return float(np.clip(mid, lo + margin, hi - margin))


def _locate_flutter(ev, speeds, eig, refine, tolerance, max_frequency=None):
    hit = _damping_crossing(eig, speeds)
    if hit is None:
        return None
    k, j = hit
    lo, hi = speeds[k], speeds[k + 1]
    lam_lo, lam_hi = eig[k, j], eig[k + 1, j]

    if refine:
        target = lam_hi
        for _ in range(40):
            if (hi - lo) <= tolerance * hi:
                break
            mid = _bracket_guess(lo, hi, lam_lo.real, lam_hi.real, tolerance)
            try:
                # the structural eigenvalue nearest the target (never a wake / lag eigenvalue)
                lam_mid = ev.nearest(mid, target, max_frequency)[1]
            except SolverError:
                break
            if lam_mid.real < 0:
                lo, lam_lo = mid, lam_mid
            else:
                hi, lam_hi = mid, lam_mid
            target = lam_mid
    w = lam_lo.real / (lam_lo.real - lam_hi.real) if lam_hi.real != lam_lo.real else 0.0
    V = lo + w * (hi - lo)
    lam_f = lam_lo + w * (lam_hi - lam_lo)
    return StabilityPoint(speed=float(V), frequency_rad_s=float(lam_f.imag), mode=int(j), eigenvalue=complex(lam_f))


def _locate_divergence(ev, speeds, margins, refine, tolerance):
    idx = np.nonzero((margins[:-1] > 0) & (margins[1:] <= 0))[0]
    if idx.size == 0:
        return None
    k = idx[0]
    lo, hi, m_lo, m_hi = speeds[k], speeds[k + 1], margins[k], margins[k + 1]
    if refine:
        for _ in range(40):
            if (hi - lo) <= tolerance * hi:
                break
            mid = _bracket_guess(lo, hi, m_lo, m_hi, tolerance)
            try:
                system, _, _, _ = ev(mid, eigen=False)
                m_mid = steady_stiffness_margin(system)
            except Exception:  # no static equilibrium: past divergence
                m_mid = -abs(m_hi)
            if m_mid > 0:
                lo, m_lo = mid, m_mid
            else:
                hi, m_hi = mid, m_mid
    V = lo - m_lo * (hi - lo) / (m_hi - m_lo)
    return StabilityPoint(speed=float(V), frequency_rad_s=0.0, mode=-1)


def flutter_versus_deformation(build_coupling, root_angles_deg, speeds, n_modes=5, static_settings=None,
                               deflection=None, progress=None):
    """Flutter about deformed static states (Patil, Hodges & Cesnik 2001): for each root angle
    of attack, build_coupling(angle_deg) -> AeroCoupling (a fresh model pitched at the root, with
    gravity if wanted) is swept over speeds; the static deflection at the flutter speed is
    recorded (deflection(model) -> float, default the tip displacement along z_G, m).
    progress: optional callable progress(done, total, note), called after each speed of each
    angle (total = angles x speeds).
    Returns a list of dicts: root_angle_deg, flutter_speed, flutter_frequency_rad_s,
    tip_deflection, stopped, unstable_at_first_speed (list of [re, im] of the eigenvalues with
    Re > 0 at the first speed, or None: then flutter_speed None means no flutter in the range)."""
    points = []
    n_speeds = len(speeds)
    total = len(root_angles_deg) * n_speeds
    for i, angle in enumerate(root_angles_deg):
        cp = build_coupling(angle)
        member = cp.member
        measure = deflection or (lambda model: float(model.tip_displacement(member)[2]))
        inner = None if progress is None else _offset_progress(progress, i * n_speeds, total,
                                                               f"root angle {angle:g} deg")
        result = sweep(cp, speeds, n_modes=n_modes, static_settings=static_settings, progress=inner)
        point = dict(root_angle_deg=float(angle), flutter_speed=None, flutter_frequency_rad_s=None,
                     tip_deflection=None, stopped=result.stopped,
                     unstable_at_first_speed=unstable_json(result))
        if result.flutter is not None and result.flutter.state is not None:
            cp.model.set_state(result.flutter.state)
            point.update(flutter_speed=result.flutter.speed, flutter_frequency_rad_s=result.flutter.frequency_rad_s,
                         tip_deflection=measure(cp.model))
        points.append(point)
    return points


def _offset_progress(progress, offset, total, label):
    """progress(done, total, note) of one sweep inside a loop of sweeps: shifted by offset."""
    def inner(done, _total, note):
        progress(offset + done, total, f"{label}, {note}")
    return inner


def unstable_json(result):
    """[[re, im], ...] of a SweepResult's unstable_at_start, or None when it started stable."""
    if not result.unstable_at_start:
        return None
    return [[m.eigenvalue.real, m.eigenvalue.imag] for m in result.unstable_at_start]


def unstable_message(result, what):
    """Warning text for a sweep that starts unstable (what: which sweep, e.g. 'vlm'), or None."""
    if not result.unstable_at_start:
        return None
    V0 = float(result.speeds[0])
    modes = "; ".join(f"{m.label}: {m.eigenvalue.real:+.4g} {m.eigenvalue.imag:+.4g}i (structural share "
                      f"{m.structural_share:.2f})" for m in result.unstable_at_start)
    return (f"{what}: already unstable at the first speed {V0:g} m/s ({modes}); the instability "
            f"lies below the sweep range: start the speed_range lower")
