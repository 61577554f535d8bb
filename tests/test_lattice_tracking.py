"""Time runs on a lattice that follows the deformed wing (mbs_wing.physics.lattice_tracking): with
nothing to rebuild the run is today's; a run started at the equilibrium of the undeformed lattice
goes to the static solution of the deformed lattice (computed independently by the static solver,
which iterates the lattice to its own shape); a rebuild carries the wake states so that the loads
just before and after differ only by the lattice's move; the result records the operators."""
import numpy as np
import pytest

from aero.gust import OneMinusCosineGust
from mbs_wing.physics.aeroelastic import static_aeroelastic
from mbs_wing.physics.dynamic import DynamicSettings, simulate
from mbs_wing.physics.response import gust_response, wing_outputs

from test_deformed_vlm import coupling

ALPHA_DEG = 4.0     # the 16 m wing's tip then deflects 4.8 m (30 % of the span)


def settle(cp, t_end, step=0.01):
    """Time run from the coupling's current (static) state at rest; the tip deflection history."""
    out = wing_outputs(cp)["tip_deflection"]
    settings = DynamicSettings(t_end=t_end, step_size=step, spectral_radius=1.0, initial_accelerations=False,
                               relative_tolerance=1e-8, absolute_tolerance=1e-8, max_iterations=50)
    h = simulate(cp.model, settings, outputs={"tip": out}, initial_rates=(None, cp.aero_state_rates(0.0)))
    return h.t, h.data["tip"]


def on_undeformed_lattice(time_domain_tolerance, **options):
    """The coupling in static equilibrium with its lattice on the undeformed wing (the 'deformed'
    rule's loads, a tolerance nothing exceeds in the static solution), the time-domain states
    enabled with `time_domain_tolerance`."""
    cp = coupling(alpha_deg=ALPHA_DEG, tolerance=1e9, **options)
    static_aeroelastic(cp)
    cp.operator.time_domain_tolerance = time_domain_tolerance
    cp.enable_unsteady()
    return cp


def gust_run(time_domain_tolerance, t_end, check_steady_gain=False):
    """Nonlinear 1-cos gust run (1 m/s, 10 m) from the 4 deg static state (the lattice on its
    shape): the coupling and the tip deflection history."""
    cp = coupling(alpha_deg=ALPHA_DEG)
    static_aeroelastic(cp)
    cp.operator.time_domain_tolerance = time_domain_tolerance
    cp.enable_unsteady()
    cp.lattice_tracker.check_steady_gain = check_steady_gain
    cp.set_gust(OneMinusCosineGust(1.0, 10.0, x_start=-1.0))
    return cp, settle(cp, t_end)[1]


def test_nothing_to_rebuild_is_todays_run():
    """With a tolerance nothing reaches, the tracked gust run equals the run without the tracker
    (its time-step hook removed) to the last bit: the check changes nothing."""
    cp, tracked = gust_run(1e9, 0.3)
    assert cp.lattice_tracker.summary()["rebuilds"] == 0
    cp = coupling(alpha_deg=ALPHA_DEG)
    static_aeroelastic(cp)
    cp.enable_unsteady()
    cp.model.time_step_hooks.clear()
    cp.set_gust(OneMinusCosineGust(1.0, 10.0, x_start=-1.0))
    today = settle(cp, 0.3)[1]
    assert tracked.size == 31 and np.ptp(tracked) > 1e-3
    assert np.array_equal(tracked, today)


def test_run_from_undeformed_lattice_equilibrium_settles_on_the_deformed_lattice_solution():
    """Released at the equilibrium of the undeformed lattice, the run that follows the wing (time
    tolerance 1e-3 chords) settles on the static solution of the deformed lattice (static_aeroelastic,
    which iterates the lattice to its own shape, at the same tolerance); the run that keeps its
    lattice stays where it started. The two static solutions differ by 8.04 mm at the tip (4.83 m).
    Measured, the followed run's tip is 4.3e-5 m (0.5 % of that) from the deformed-lattice
    solution after 6 s (a slowly decaying oscillation: 1.2e-4 m at 4 s, 7e-6 m at 12 s) with 6
    rebuilds; tolerance 2 % of the difference. The kept run moves 8.5e-6 m in 2 s (the static
    solution's Newton tolerance); tolerance 3e-5 m."""
    deformed = coupling(alpha_deg=ALPHA_DEG, tolerance=1e-3)
    static_aeroelastic(deformed)
    tip_deformed = wing_outputs(deformed)["tip_deflection"](deformed.model)
    ends = {}
    for tolerance, t_end in ((1e9, 2.0), (1e-3, 6.0)):
        cp = on_undeformed_lattice(tolerance)
        tip_start = wing_outputs(cp)["tip_deflection"](cp.model)
        t, tip = settle(cp, t_end, step=0.02)
        ends[tolerance] = (tip_start, tip[-1], cp.lattice_tracker.summary())
    start, kept, record = ends[1e9]
    assert record["rebuilds"] == 0
    assert abs(kept - start) < 3e-5
    difference = abs(start - tip_deformed)
    assert difference > 5e-3
    _, followed, record = ends[1e-3]
    assert record["rebuilds"] >= 1 and record["operators"][0]["aero_geometry"] == "reference"
    assert record["operators"][-1]["aero_geometry"] == "deformed"
    assert abs(followed - tip_deformed) < 0.02 * difference


def test_rebuilds_carry_the_wake_and_keep_the_loads():
    """In a 1-cos gust (1 m/s, 10 m, from the 4 deg static state) with the lattice followed at
    0.01 chords: every rebuild is recorded with its time; the strip normal forces just after a
    rebuild differ from those just before by at most 2e-3 of their largest value (measured
    5.8e-4) and by at most 3 times (measured 2.1) what the lattice's move alone does to the steady
    loads of the present inputs (the two lattices' steady gains): the wake's circulations carry
    across unchanged and the jump is the lattice's move, not the carry-over. The rebuilt
    reduced model (the new lattice projected on the first operator's balanced basis) keeps the
    new lattice's exact steady gain to 1e-6 (measured 1.6e-9). The peak tip response changes by
    less than 1 % from the run that keeps the static state's lattice."""
    kept_cp, kept = gust_run(1e9, 1.5)
    cp, followed = gust_run(0.01, 1.5, check_steady_gain=True)
    record = cp.lattice_tracker.summary()
    assert record["rebuilds"] >= 3 and len(record["rebuild_times"]) == record["rebuilds"]
    assert np.all(np.diff(record["rebuild_times"]) > 0)
    assert record["max_load_jump"] < 2e-3
    assert all(o["load_jump"] <= 3.0 * o["steady_load_change"] + 1e-6 for o in record["operators"][1:])
    assert max(o["steady_gain_error"] for o in record["operators"][1:]) < 1e-6
    assert record["operators"][0]["aero_geometry"] == "deformed"
    assert cp.aero_geometry["rebuilds"] == kept_cp.aero_geometry["rebuilds"] + record["rebuilds"]
    peak = lambda y: np.abs(y - y[0]).max()
    assert abs(peak(followed) / peak(kept) - 1.0) < 0.01


@pytest.mark.parametrize("reduction_tolerance", [1e-4, 0.0])
def test_rebuilt_operator_equals_the_new_lattices_model_in_the_first_basis(reduction_tolerance):
    """The rebuilt operator's matrices (the new lattice's part assembled alone, the first
    operator's wake transport) against the new lattice's whole UnsteadyVLM on the same wake edges,
    projected onto the first operator's balanced basis (reduce_operator with that basis and order),
    for the wing bent on an arc to 30 % tip deflection with two panels per element: equal to
    round-off (measured 1.3e-14 of the largest entry, reduced and full; tolerance 1e-12), the
    steady gains too (1e-15). (They could differ only by the trailing-edge delay, half the first
    lattice's trailing-edge panel, which the rebuilt one keeps: a bent and twisted lattice's differs
    by its spanwise interpolation, on the Patil case mesh bent by a further 0.3 chords 4e-7, which
    moves its reduced matrices by 2e-7 and its steady gain not at all.)"""
    from aero.model_reduction import reduce_operator
    from aero.vlm_unsteady import StateSpace, UnsteadyVLM
    from test_deformed_vlm import bend
    cp = coupling(alpha_deg=ALPHA_DEG, spanwise_subdivisions=2, reduction_tolerance=reduction_tolerance)
    cp.enable_unsteady()
    tracker = cp.lattice_tracker
    tracker._first_model()
    bend(cp, 0.04)
    lattice = cp.operator.lattice_on(cp.operator.geometry.sections())
    e_v = cp.flow.velocity_G / cp.flow.speed
    fast = tracker.unit_model(lattice, e_v)
    full = UnsteadyVLM(lattice, e_v, 1.0, wake=tracker.pinned_wake(lattice)).state_space("normalwash", "section")
    basis = tracker._first["basis"]
    if basis is None:
        general = full
    else:
        rom = reduce_operator(full.A, full.B, full.C, order=tracker.reduction["states"],
                              method=tracker.reduction["method"], basis=basis)
        general = StateSpace(*rom.matrices(full.B, full.D), full.E)
    for name in "ABCDE":
        a, b = getattr(fast, name), getattr(general, name)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max(), name
    gain = general.steady_gain()
    assert np.abs(fast.steady_gain() - gain).max() <= 1e-12 * np.abs(gain).max()
