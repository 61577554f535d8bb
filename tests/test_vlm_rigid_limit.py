"""Rigid limit of the full-span Helios flying wing with the vortex lattice: its linear flight modes
with the section stiffness x 1e4 against the classical rigid-aircraft stability-derivative model
of tests/independent_rigid_aircraft.py (Etkin & Reid's small-perturbation equations), whose
derivatives come from the aero package's steady lattice (the same panels, tip inset and wake
length as the case's steady VLM) plus the section terms the case adds to the flat lattice,
written here from the case file's numbers (no mbs_wing code)."""
import tomllib

import numpy as np
import pytest

from aero.lattice import build_lattice_from_sections
from aero.vlm_steady import SteadyVLM
from independent_rigid_aircraft import (R_GB, RigidAircraft, VLMRigidAircraft, lateral_matrix, lateral_modes,
                                        longitudinal_matrix, longitudinal_modes, stability_axes_inertia)
from test_full_span_rigid_limit import CASE, STIFFNESS_FACTOR, StripRigidAircraft, _axis, trim


class VLMCorrectedAircraft(StripRigidAircraft):
    """The rigid aircraft of StripRigidAircraft (geometry, mass, pods) with the circulatory lift of
    the strips replaced by the steady vortex lattice of the whole wing: [aero.vlm] n_chordwise
    uniform panels, one spanwise panel per element, tip_inset (default 0.25) at both tips, a
    straight wake along the mean relative wind (the mean onset at the collocation points) of
    1000 mean chords (the steady lattice of free flight: SteadyVLM's default; wake_length_chords
    is the unsteady wake's). Kutta-Joukowski
    forces with the component along the mean relative wind replaced by the Trefftz-plane induced
    drag per strip ([aero.vlm] induced_drag = 'trefftz', the default). The section terms of
    [flight] vlm_airfoil_corrections: camber moment cm0 and flap lift a0 tau delta and moment
    cm_delta delta at the quarter chord from the in-plane flow at the reference axis; profile
    drag cd0 along it (the strip widths of the lattice)."""

    def __init__(self, raw, u0, alpha0, flap):
        super().__init__(raw, u0, alpha0, flap)
        nodes, C = _axis(raw)
        vlm = raw["aero"]["vlm"]
        n = len(nodes)
        self.lattice = build_lattice_from_sections(nodes, -C[:, :, 1], C[:, :, 2], np.full(n, self.c),
                                                   np.full(n, raw["aero"]["reference_axis_chord"]),
                                                   vlm["n_chordwise"], tip_inset=vlm.get("tip_inset", 0.25))

    def loads_G(self, v_cm_G, omega_G, v_air_G):
        lat = self.lattice
        onset = v_air_G[None, :] - v_cm_G[None, :] - np.cross(omega_G[None, :], lat.colloc_G - self.r_cm)
        res = SteadyVLM(lat, onset.mean(axis=0)).solve(onset, self.rho)
        strips = res.strip_loads()
        F_vlm = strips.force_G.copy()
        e_V = res.v_ref_G / np.linalg.norm(res.v_ref_G)
        F_vlm += (res.induced_drag_trefftz_strips - F_vlm @ e_V)[:, None] * e_V
        M_total = (np.cross(lat.strip_ref_G - self.r_cm, F_vlm) + strips.moment_G).sum(axis=0)
        # section terms from the in-plane flow at the reference axis (no pitch-rate normalwash)
        arm = self.r - self.r_cm
        v = v_air_G[None, :] - v_cm_G[None, :] - np.cross(omega_G[None, :], arm)
        vc = np.einsum("si,si->s", v, self.e_chord)
        vn = np.einsum("si,si->s", v, self.e_normal)
        vp = vc[:, None] * self.e_chord + vn[:, None] * self.e_normal
        speed = np.linalg.norm(vp, axis=1)
        q = 0.5 * self.rho * speed ** 2
        e_L = np.cross(vp, self.e_span) / speed[:, None]
        F = (q * self.c * self.a0 * self.tau * self.flap * self.width)[:, None] * e_L \
            + (0.5 * self.rho * speed * self.c * self.cd0 * lat.strip_width)[:, None] * vp
        M_section = (q * self.c ** 2 * (self.cm0 + self.cm_delta * self.flap) * self.width)[:, None] * self.e_span
        F_total = F_vlm.sum(axis=0) + F.sum(axis=0)
        M_total = M_total + (np.cross(arm, F) + M_section).sum(axis=0)
        for point, area in self.drag_points:
            a = point - self.r_cm
            w = v_air_G - v_cm_G - np.cross(omega_G, a)
            D = 0.5 * self.rho * np.linalg.norm(w) * area * w
            F_total, M_total = F_total + D, M_total + np.cross(a, D)
        return F_total, M_total


pytestmark = pytest.mark.slow       # the VLM trim and linearisation: about 40-70 s


@pytest.fixture(scope="module")
def independent():
    raw = tomllib.loads(CASE.read_text())
    u0, g = raw["flight"]["conditions"][0]["speed"], raw["flight"]["gravity"]
    alpha0, flap, thrust = trim(raw, u0, g, VLMCorrectedAircraft)
    ac = VLMCorrectedAircraft(raw, u0, alpha0, flap)
    lon, lat, _, _ = VLMRigidAircraft.derivatives(ac, rel_step=1e-5, length=np.ptp(ac.r[:, 1]))
    Ix, Iy, Iz, Izx = stability_axes_inertia(R_GB.T @ ac.J_G @ R_GB, alpha0)
    # level flight: the stability axes' pitch above the horizon theta0 = 0
    rigid = RigidAircraft(mass=ac.mass, Ix=Ix, Iy=Iy, Iz=Iz, Izx=Izx, u0=u0, theta0=0.0, g=g)
    modes = longitudinal_modes(longitudinal_matrix(rigid, lon))
    modes.update(lateral_modes(lateral_matrix(rigid, lat)))
    return {"alpha": alpha0, "flap": flap, "thrust": thrust,
            "modes": {k: [x.eigenvalue for x in m] if isinstance(m, list) else m.eigenvalue for k, m in modes.items()}}


def _modes(ff, system):
    eig, _, _ = ff.flight_modes(system, reference_length=ff.coupling.reference_length, max_frequency=50.0)
    return {"modes": {k: None if m is None else m.eigenvalue for k, m in ff.lateral_modes.items()},
            "phugoid_real_pair": ff.phugoid_real_pair, "short_period_real_pair": ff.short_period_real_pair,
            "eigenvalues": np.array([l for l, _ in eig])}


@pytest.fixture(scope="module")
def stiffened():
    """The project's full-span aircraft with the VLM at stiffness x STIFFNESS_FACTOR: trim, and the
    flight modes of its linearisation (wake states: 'unsteady') and of the quasi-steady part of it
    (the nonlinear steady lattice's derivatives alone: 'quasi_steady')."""
    from dataclasses import replace
    from mbs_wing.pipeline import load_case
    full = load_case(CASE).for_analysis({"full_span": True})
    flight = full.flight_spec()
    ff = full.free_flight(flight.conditions[0], STIFFNESS_FACTOR, "vlm")
    trimmed = ff.trim(replace(flight.trim, initial=dict(flight.trim.initial)))
    system = ff.linearise(trimmed.state)
    return {"trim": {"alpha": trimmed.alpha, "thrust": trimmed.thrust, "flap": trimmed.controls["flap"]},
            "unsteady": _modes(ff, system), "quasi_steady": _modes(ff, system.quasi_steady())}


def _roots(independent):
    """The independent model's eigenvalues by label (lists for the real pairs)."""
    return {k: v if isinstance(v, list) else [v] for k, v in independent["modes"].items()}


def _error(independent, stiffened, mode, model="quasi_steady"):
    """Largest relative distance of the independent model's root(s) of `mode` to the nearest
    eigenvalue of the project's linear system (this aircraft's phugoid and short period are real
    pairs, and its slow lateral roots sit beside a near-neutral heading root: matched by value)."""
    eig = stiffened[model]["eigenvalues"]
    return max(np.min(np.abs(eig - lam)) / abs(lam) for lam in _roots(independent)[mode])


def test_independent_and_stiffened_vlm_trims_agree(independent, stiffened):
    # measured alpha 9e-5, flap 4.1e-4, thrust 2e-5; tolerance 2e-3
    for key in ("alpha", "flap", "thrust"):
        assert stiffened["trim"][key] == pytest.approx(independent[key], rel=2e-3)


# The project's quasi-steady linearisation (CoupledLinearSystem.quasi_steady: the nonlinear steady
# lattice's derivatives, no wake states) against the independent stability-derivative model
# (acceptance: within 1 %). Measured at stiffness x 1e4: phugoid (two real roots, 0.104 and
# -0.273 1/s: the aircraft is nearly neutral in pitch, M_w = 1.5 N s/m) 2.4e-4, short period (two
# real roots, -4.30 and -10.17 1/s) 5.3e-5, roll subsidence 1.0e-5, spiral 2.1e-5, Dutch roll
# 3.8e-5 (the flight modes' rigid-body columns from exact rigid motions of the trimmed state in
# equilibrium, linear.rigid_body_tangent: with products of the stiff tangent the spiral and the
# Dutch roll were 4.8e-3 and 1.5e-3). Tolerances a few times those.
TOLERANCE = {"phugoid": 1e-3, "short_period": 3e-4, "roll": 5e-5, "spiral": 1e-4, "dutch_roll": 1.5e-4}


@pytest.mark.parametrize("mode", list(TOLERANCE))
def test_vlm_rigid_limit_flight_modes_within_1_percent(independent, stiffened, mode):
    assert _error(independent, stiffened, mode) < TOLERANCE[mode]


def test_vlm_unsteady_slow_lateral_modes_near_the_quasi_steady_model(independent, stiffened):
    # the linearisation with the wake states (the case's 20-chord wake): the slow lateral roots
    # (|lambda| c / 2V < 0.02) stay near the quasi-steady model; measured Dutch roll 0.53 %, spiral
    # 0.60 %. The roll subsidence (-8.9 1/s: |lambda| c / 2V = 0.9) and the short period (-4.3,
    # -10.2 1/s) are not quasi-steady on this aircraft (the wake's lag turns the roll into
    # -2.07 +- 0.85i 1/s), nor is the phugoid pair, which follows the small M_w closely (25 %).
    assert _error(independent, stiffened, "dutch_roll", "unsteady") < 0.015
    assert _error(independent, stiffened, "spiral", "unsteady") < 0.02

