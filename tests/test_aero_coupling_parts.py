"""The parts of the aerodynamic coupling on their own: the strip geometry over a list of members
and its kinematics against closed forms, the operator cache's key, and the flap schedule as an
input of a load evaluation (no attribute changed inside it)."""
from dataclasses import replace

import numpy as np
import pytest
import exudyn as exu

from mbs_wing.physics.aero_coupling import AeroCoupling, FlowCondition
from mbs_wing.physics.aero_geometry import StripGeometry, strip_inputs
from mbs_wing.physics.aero_models import make_operator
from mbs_wing.physics.aero_operator import OperatorCache
from mbs_wing.physics.geometry import StraightSegment
from mbs_wing.physics.model import MemberSpec, ModelSpec, build_model
from mbs_wing.physics.sections import Section

from test_aeroelastic import PATIL, RHO_20KM, patil_wing
from test_deformed_vlm import bend, coupling as vlm_coupling
from test_flight import flying_wing

CUR = exu.ConfigurationType.Current


def two_wings():
    """Two straight members from the origin, 'right' along +y_G (4 elements, 8 m) and 'left'
    along -y_G (3 elements, 6 m), each clamped at its root."""
    sec = Section.from_constants(**PATIL, name="wing")
    spec = ModelSpec(members=[MemberSpec("right", (0, 0, 0), [StraightSegment(8.0, (0, 1, 0), 4, "wing")]),
                              MemberSpec("left", (0, 0, 0), [StraightSegment(6.0, (0, -1, 0), 3, "wing")])],
                     sections={"wing": sec}, clamped=[("right", 0.0), ("left", 0.0)])
    return build_model(spec)


def test_strip_geometry_of_two_members_concatenates_their_strips():
    """The strips of ['right', 'left'] are the right member's four elements, then the left's three:
    midpoints at y = +1, 3, 5, 7 m and -1, -3, -5 m (closed form, exact to 1e-12 m), widths 2 m, and
    each member's frames those of its own single-member geometry (identical)."""
    model = two_wings()
    both = StripGeometry(model, ["right", "left"])
    assert both.n_strips == 7
    assert both.member_strips == {"right": slice(0, 4), "left": slice(4, 7)}
    r = both.frames().r_G
    np.testing.assert_allclose(r[:, 1], [1.0, 3.0, 5.0, 7.0, -1.0, -3.0, -5.0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(r[:, [0, 2]], 0.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(both.widths, 2.0, rtol=1e-12)
    for name, strips in both.member_strips.items():
        alone = StripGeometry(model, name).frames()
        assert np.array_equal(both.frames().C_GS[strips], alone.C_GS)
    with pytest.raises(Exception, match="unknown member"):
        StripGeometry(model, ["right", "tail"])


def test_strip_inputs_at_incidence_with_a_vertical_gust_are_the_closed_form():
    """A wing at rest in a stream at incidence alpha with a uniform vertical gust w_g: every strip's
    normalwash is V sin(alpha) + w_g cos(0) (the section normal is z_G) and its pitch-rate input is
    zero (closed form; measured to round-off, tolerance 1e-12 relative)."""
    model = patil_wing(4)
    geometry = StripGeometry(model, "wing")
    alpha, V, w_g = np.radians(3.0), 25.0, 0.7
    flow = FlowCondition(V, RHO_20KM, direction_G=(np.cos(alpha), 0.0, np.sin(alpha)),
                         gust=lambda t, r: np.tile([0.0, 0.0, w_g], (len(r), 1)))
    u = strip_inputs(geometry.frames(), flow, t=0.0)
    np.testing.assert_allclose(u[:4], V * np.sin(alpha) + w_g, rtol=1e-12)
    np.testing.assert_allclose(u[4:], 0.0, rtol=0, atol=1e-12)


def test_operator_cache_key_is_geometry_speed_density_direction():
    """One FlowOperator per (geometry, speed, density, direction): the same condition made anew
    gets the same one, another speed another; its steady gain is the state space's own
    D - C A^-1 B (computed here); a lattice rebuilt on a bent wing gets new matrices."""
    model = patil_wing(4)
    operator = make_operator(model, "wing", "strip", 1.0, 0.5, unsteady="fit")
    cache = OperatorCache(operator, 4)
    flow = FlowCondition(20.0, RHO_20KM)
    at = cache.at(flow)
    assert cache.at(replace(flow)) is at and cache.at(replace(flow, speed=21.0)) is not at
    ss = operator(flow)
    gain = ss.D - ss.C @ np.linalg.solve(ss.A, ss.B)
    np.testing.assert_allclose(at.D_ss, gain, rtol=1e-10, atol=1e-10 * np.abs(gain).max())

    cp = vlm_coupling(n_elements=4)
    before = cp.flow_operator
    assert cp.operator_cache.at(replace(cp.flow)) is before
    bend(cp, 1.0 / 20.0)
    assert cp.follow_geometry()
    assert cp.flow_operator is not before and cp.operator_cache.at(replace(cp.flow)) is cp.flow_operator
    assert not np.allclose(cp.D_ss, before.D_ss)


def test_flap_schedule_is_an_input_of_each_evaluation():
    """With a flap schedule, a dynamic load evaluation at time t uses flap_deflection + schedule(t)
    on the schedule's strips and changes no attribute: its loads equal those of the same
    deflection set as the present one without a schedule (an independent route; measured identical,
    tolerance 1e-14 relative); a static solve uses the present deflection, and Exudyn's time is its
    load factor."""
    ff = flying_wing()
    cp = ff.coupling
    cp.set_flow(replace(cp.flow, direction_G=(np.cos(0.05), 0.0, np.sin(0.05))))
    mask = np.arange(cp.n_strips) >= cp.n_strips // 2
    base = np.full(cp.n_strips, 0.01)
    cp.flap_deflection = base.copy()
    cp.set_flap_schedule(lambda t: 0.2 * t, mask)
    F, M = cp.loads_G(0.5)
    assert np.array_equal(cp.flap_deflection, base)
    np.testing.assert_array_equal(cp.flap_deflection_at(0.5), base + np.where(mask, 0.1, 0.0))
    with cp.model.static_loading():
        assert np.array_equal(cp.flap_deflection_at(0.5), base)
        assert cp.load_factor(0.5) == 0.5 and cp.load_factor(1.5) == 1.0
    assert cp.load_factor(0.5) == 1.0
    cp.set_flap_schedule(None)
    cp.flap_deflection = base + np.where(mask, 0.1, 0.0)
    cp.invalidate_caches()
    F_ref, M_ref = cp.loads_G(0.5)
    np.testing.assert_allclose(F, F_ref, rtol=1e-14, atol=1e-14 * np.abs(F_ref).max())
    np.testing.assert_allclose(M, M_ref, rtol=1e-14, atol=1e-14 * np.abs(M_ref).max())
    cp.flap_deflection = base.copy()
    cp.invalidate_caches()
    assert not np.allclose(cp.loads_G(0.5)[0], F_ref, rtol=1e-6)   # the flap moves the loads
