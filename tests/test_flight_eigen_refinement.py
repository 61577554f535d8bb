"""The refined eigen-solve of the flight modes (CoupledLinearSystem.eigen(refine=True): iterative
refinement of the shift-invert solve with an error-free stiffness product)."""
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from mbs_wing.physics.aeroelastic import split_product
from mbs_wing.pipeline import load_case

CASES = Path(__file__).resolve().parents[1] / "cases"


def test_split_product_equals_exact_rational_arithmetic():
    """Entries of X @ Y against exact rational sums of the same float64 numbers (independent):
    entries spanning 17 decades with cancellation. Measured: 1.4e-19 of sum |x||y| (double
    precision's own product: 1e-16); tolerance 1e-17."""
    rng = np.random.default_rng(4)
    X = rng.standard_normal((30, 40)) * np.exp(rng.uniform(-20, 20, (30, 40)))
    Y = rng.standard_normal((40, 7)) * np.exp(rng.uniform(-5, 5, (40, 7)))
    P = split_product(X, Y)
    worst = 0.0
    for i in range(0, 30, 7):
        for j in range(7):
            exact = sum(Fraction(float(X[i, k])) * Fraction(float(Y[k, j])) for k in range(40))
            hi = float(P[i, j])
            lo = float(P[i, j] - np.longdouble(hi))        # the extended-precision digits beyond hi
            scale = float(np.abs(X[i]) @ np.abs(Y[:, j]))
            worst = max(worst, abs(float(Fraction(hi) + Fraction(lo) - exact)) / scale)
    assert worst < 1e-17


@pytest.fixture(scope="module")
def helios_system():
    case = load_case(CASES / "flying_wing.toml")
    flight = case.flight_spec()
    ff = case.free_flight(flight.conditions[0])
    trim = ff.trim(flight.trim)
    system = ff.linearise(trim.state)
    ff.supports_active(False)
    R = ff.rigid_body_modes(system)
    ff.supports_active(True)
    _, phugoid, short = ff.flight_modes(system, max_frequency=50.0)
    return system, R, np.array([phugoid.eigenvalue, short.eigenvalue])


def test_refined_flight_modes_do_not_depend_on_the_shift(helios_system):
    """Shift-invert with two shifts (0.1234, 0.5) solves two different linear systems: the plain
    solves' phugoid and short period of the Helios half model (strip) differ by 4.6e-7 / 1.8e-6
    between them (round-off of the ill-conditioned A - s E; the full span's short period 2.2e-5),
    the refined ones by 6e-11 / 1.6e-10 (benchmarks/flight_eigen_refinement.py). Tolerance 1e-8."""
    system, _, modes = helios_system
    a, _ = system.eigen(shift=0.1234, refine=True, vectors=False)
    b, _ = system.eigen(shift=0.5, refine=True, vectors=False)
    for lam in modes:
        x = a[np.argmin(np.abs(a - lam))]
        y = b[np.argmin(np.abs(b - lam))]
        assert abs(x / y - 1) < 1e-8
