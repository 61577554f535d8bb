"""Coupling-facing API of the aero package (no Exudyn here).

Section conventions: see :mod:`aero.lattice`. Both aerodynamic models offer

* nonlinear steady strip loads about the strip reference points
  (:class:`aero.vlm_steady.StripLoads`: force_G (S,3) N, moment_G (S,3) N m), and
* a linear state space (:class:`aero.vlm_unsteady.StateSpace`) with input
  u = [w_ref (S), w_slope (S)] and output y = [F_n (S), M_ref (S)] (block order, as used by
  mbs_wing.aero_coupling), dx/dt = A x + B u, y = C x + D u + E du/dt.

Operator providers ``vlm_operator`` / ``strip_operator`` return callables ``flow -> StateSpace``
where ``flow`` has attributes ``speed`` (m/s), ``density`` (kg/m^3) and optionally
``velocity_G`` (3,) or ``direction_G`` (air velocity relative to the structure).

Modelling limits (state them in case files):
* The unsteady VLM is linear about the lattice it is built on (its loads are linear in the
  normalwash; a provider built on deformed sections is that of the deformed wing): the
  perturbation loads omit the terms rho Gamma_0 (dv x dl) of a steady circulation Gamma_0 with
  the surface and induced velocity perturbations dv (as in thin-airfoil theory and the strip
  model); the dependence of the steady loads on the lattice's shape is the caller's (rebuild on
  the perturbed sections: mbs_wing's steady_geometry_derivative). Its steady limit equals the
  steady solver only for a flat lattice (non-planar geometry adds the quadratic induced-velocity
  terms). ``steady_gain`` comes from aero.vlm_steady_gain (no wake states assembled).
* The wake is flat and frozen (straight from the trailing edge along the free stream).
* The lumped-vortex lattice needs wake panels of the bound panel length at the trailing edge
  (default); the lift transfer function converges like 1/M (about 2.5 % at k = 1 for M = 16).
* The steady-state VLM converges first order in the panel size (Richardson extrapolation in
  cases/aero_figures.py); lifting-surface values lie below Prandtl lifting line at moderate AR
  (elliptic AR 8: 4.5 % below 2 pi/(1 + 2/AR)).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from .atmosphere import eas_from_mach, eas_to_tas, isa, tas_from_mach, tas_to_eas  # noqa: F401
from .errors import AeroInputError  # noqa: F401
from .lattice import (ControlSurface, Lattice, build_lattice_from_planform,  # noqa: F401
                      build_lattice_from_sections)
from .model_reduction import reduce_mirror_symmetric, reduce_operator
from .strip import StripGeometry, StripTheory, jones_C, strips_from_sections  # noqa: F401
from .vlm_steady import SteadyResult, SteadyVLM, StripLoads, solve_steady  # noqa: F401
from .vlm_steady_gain import steady_normalwash_gain
from .vlm_unsteady import StateSpace, UnsteadyVLM, WakeSettings  # noqa: F401


@dataclass
class SectionFrames:
    """Span stations of one lifting surface (see aero.lattice): r_ref_G (n,3) m,
    e_chord_G (n,3), e_normal_G (n,3), chord (n,) m, ref_fraction (n,) or scalar."""
    r_ref_G: np.ndarray
    e_chord_G: np.ndarray
    e_normal_G: np.ndarray
    chord: np.ndarray
    ref_fraction: np.ndarray

    @classmethod
    def from_rotations(cls, r_ref_G, C_GS, chord, ref_fraction, chord_axis="-y", normal_axis="+z"):
        """Stations from section rotation matrices C_GS (n,3,3) whose columns are the section
        axes in G. ``chord_axis`` / ``normal_axis``: signed section axis ('+x', '-y', ...) along
        the chord (LE->TE) and the normal (defaults as in mbs_wing: chord -y_S, normal +z_S)."""
        C = np.asarray(C_GS, float)

        def axis(spec, name):
            if len(spec) != 2 or spec[0] not in "+-" or spec[1] not in "xyz":
                raise AeroInputError(f"{name}: expected e.g. '-y' or '+z', got {spec!r}")
            return (1.0 if spec[0] == "+" else -1.0) * C[:, :, "xyz".index(spec[1])]

        return cls(np.asarray(r_ref_G, float), axis(chord_axis, "chord_axis"),
                   axis(normal_axis, "normal_axis"), np.asarray(chord, float),
                   np.asarray(ref_fraction, float))


def _flow_velocity(flow, default_direction_G):
    V = float(flow.speed)
    if hasattr(flow, "velocity_G"):
        v = np.asarray(flow.velocity_G, float)
    elif hasattr(flow, "direction_G"):
        d = np.asarray(flow.direction_G, float)
        v = V * d / np.linalg.norm(d)
    else:
        v = V * np.asarray(default_direction_G, float)
    return v


def vlm_operator(sections: SectionFrames, n_chordwise=4, spanwise_subdivisions=1,
                 chord_spacing="uniform", mirror_plane=None, wake: Optional[WakeSettings] = None,
                 tip_inset=0.25, reduction_tolerance=0.0, reduction_method="residualise"):
    """Provider flow -> StateSpace (VLM, inputs 'kinematics', outputs 'section') for the
    strips of ``sections`` (a SectionFrames, or a list of them: several surfaces in one lattice,
    their strips in that order). The onset direction defaults to the mean chord direction.

    reduction_tolerance > 0: the wake states are replaced by a balanced reduction
    (aero.model_reduction) whose relative error bound 2 sum sigma_discarded / sigma_1 is at most
    this (a lattice mirror-symmetric about y = 0, images aside, is reduced in its symmetric and
    antisymmetric parts, each to this bound of its own sigma_1: its symmetric part is then the
    half lattice's with images, reduced alike; reduce_mirror_symmetric); the basis is balanced for every collocation normalwash (kinematics and gusts share
    it); 0 keeps the full wake. reduction_method: 'residualise' (exact steady gain) or
    'truncate'.

    Attributes: ``lattice``; ``unsteady_model(flow)`` the full UnsteadyVLM;
    ``normalwash_state_space(flow)`` the state space with the collocation normalwash as input
    (the gust input), sharing the states of provider(flow); ``steady_gain(flow)``;
    ``reduction_basis(flow)`` the reduction's balanced basis; ``reduction``
    a dict describing the last reduction (None without one)."""
    if not (np.isfinite(reduction_tolerance) and reduction_tolerance >= 0):
        raise AeroInputError(f"reduction_tolerance: must be >= 0, got {reduction_tolerance!r}")
    if isinstance(sections, (list, tuple)):
        # several lifting surfaces in one lattice (their strips in this order)
        lat = build_lattice_from_sections([s.r_ref_G for s in sections], [s.e_chord_G for s in sections],
                                          [s.e_normal_G for s in sections], [s.chord for s in sections],
                                          [s.ref_fraction for s in sections], n_chordwise,
                                          spanwise_subdivisions=spanwise_subdivisions,
                                          chord_spacing=chord_spacing, mirror_plane=mirror_plane,
                                          tip_inset=tip_inset, name=[f"surface{k}" for k in range(len(sections))])
    else:
        lat = build_lattice_from_sections(sections.r_ref_G, sections.e_chord_G, sections.e_normal_G,
                                          sections.chord, sections.ref_fraction, n_chordwise,
                                          spanwise_subdivisions=spanwise_subdivisions,
                                          chord_spacing=chord_spacing, mirror_plane=mirror_plane,
                                          tip_inset=tip_inset)
    e_c = lat.strip_e_chord_G.mean(axis=0)
    e_c /= np.linalg.norm(e_c)
    W_kin = lat.kinematics_to_normalwash()
    units = {}     # flow direction -> {"full", "reduced", "info"} at unit speed and density

    def unsteady_model(flow):
        return UnsteadyVLM(lat, _flow_velocity(flow, e_c), float(flow.density), wake=wake)

    def _unit(flow):
        """The direction's model at V = 1 m/s, rho = 1 kg/m^3, its speed and density. The unsteady
        VLM scales exactly (to round-off) with the flow: A and B with V, C and D with rho V, E with
        rho (the lattice, the wake geometry and the influence coefficients depend on the direction
        only), and so does its balanced reduction, whose states keep their meaning across speeds:
        a sweep builds and balances once per direction."""
        v = _flow_velocity(flow, e_c)
        e_v = v / np.linalg.norm(v)
        direction = tuple(np.round(e_v, 12))
        if direction not in units:
            model = UnsteadyVLM(lat, e_v, 1.0, wake=wake)
            full = model.state_space("normalwash", "section")
            if len(units) >= 4:
                units.pop(next(iter(units)))
            units[direction] = {"full": full, "reduced": None, "info": None, "model": model}
        return units[direction], float(np.linalg.norm(v)), float(flow.density)

    def normalwash_state_space(flow):
        unit, V, rho = _unit(flow)
        full = unit["full"]
        if reduction_tolerance > 0 and full.n_states and unit["reduced"] is None:
            # built when the states are first needed (a trim asks only for steady gains)
            model = unit["model"]
            mirror = model.mirror_permutations()
            if mirror is None:
                rom = reduce_operator(full.A, full.B, full.C, reduction_tolerance, method=reduction_method,
                                      structure=model.state_matrix_structure())
            else:
                # a mirror-symmetric lattice: its symmetric and antisymmetric parts reduced apart
                rom = reduce_mirror_symmetric(full.A, full.B, full.C, mirror[0], reduction_tolerance,
                                              method=reduction_method, structure=model.state_matrix_structure())
            A, B, C, D = rom.matrices(full.B, full.D)
            unit["reduced"] = StateSpace(A, B, C, D, full.E, "normalwash", "section")
            unit["basis"] = rom.basis
            unit["info"] = {"full_states": full.n_states, "states": rom.order, "method": rom.method,
                            "tolerance": float(reduction_tolerance),
                            "relative_error_bound": rom.relative_error_bound,
                            "mirror_symmetric": mirror is not None}
        ss = unit["reduced"] or full
        provider.reduction = unit["info"]
        return ss.at_flow(V, rho)

    def provider(flow):
        return normalwash_state_space(flow).with_input_map(W_kin, "kinematics")

    def reduction_basis(flow):
        """The BalancedBasis of the wake reduction along flow's direction (its first `states`
        columns the kept states), None without a reduction."""
        normalwash_state_space(flow)
        return _unit(flow)[0].get("basis")

    gains = {}    # flow direction -> steady kinematics gain at unit speed and density

    def steady_gain(flow):
        """Steady gain D - C A^-1 B of provider(flow) (the full wake's: residualisation keeps it),
        without building the wake states (aero.vlm_steady_gain: a trim or a static solution on a
        rebuilt lattice needs only this)."""
        v = _flow_velocity(flow, e_c)
        e_v = v / np.linalg.norm(v)
        direction = tuple(np.round(e_v, 12))
        if direction not in gains:
            if len(gains) >= 4:
                gains.pop(next(iter(gains)))
            gains[direction] = steady_normalwash_gain(lat, e_v, wake) @ W_kin
        return float(flow.density) * float(np.linalg.norm(v)) * gains[direction]

    def gust_points():
        """(colloc_G (P,3), normals_G (P,3)) where normalwash_state_space's inputs act."""
        return lat.colloc_G, lat.normals_G({})

    provider.lattice = lat
    provider.unsteady_model = unsteady_model
    provider.normalwash_state_space = normalwash_state_space
    provider.reduction_basis = reduction_basis
    provider.gust_points = gust_points
    provider.steady_gain = steady_gain
    provider.reduction = None
    return provider


def strip_operator(sections: SectionFrames, **section_data):
    """Provider flow -> StateSpace (strip theory; keyword section data as in StripTheory)."""
    st = StripTheory(sections.r_ref_G, sections.e_chord_G, sections.e_normal_G, sections.chord,
                     sections.ref_fraction, **section_data)

    def provider(flow):
        return st.state_space(float(flow.speed), float(flow.density))

    provider.model = st
    return provider


def steady_strip_loads_vlm(sections: SectionFrames, v_onset, rho, n_chordwise=8,
                           spanwise_subdivisions=1, mirror_plane=None, wake_direction=None,
                           wake_length=None, deflections=None, control_surfaces=()):
    """Nonlinear steady VLM strip loads on the (deformed) sections; rebuilds the lattice.
    v_onset: (3,), (P,3) at collocation points or callable r_G (Q,3) -> (Q,3)."""
    lat = build_lattice_from_sections(sections.r_ref_G, sections.e_chord_G, sections.e_normal_G,
                                      sections.chord, sections.ref_fraction, n_chordwise,
                                      spanwise_subdivisions=spanwise_subdivisions,
                                      mirror_plane=mirror_plane, control_surfaces=control_surfaces)
    res = solve_steady(lat, v_onset, rho, wake_direction=wake_direction,
                       wake_length=wake_length, deflections=deflections)
    return res.strip_loads()


def section_kinematics(sections_strip_geometry, v_rel_G, omega_G):
    """u = [w_ref (S), w_slope (S)] from the air velocity relative to each strip reference
    point v_rel_G (S,3) (air minus surface velocity) and the section angular velocity
    omega_G (S,3): w_ref = v_rel . n, w_slope = omega . e_span.

    ``sections_strip_geometry``: a Lattice or StripGeometry (strip axes)."""
    g = sections_strip_geometry
    if isinstance(g, Lattice):
        n, es = g.strip_e_normal_G, g.strip_e_span_G
    else:
        n, es = g.e_normal_G, g.e_span_G
    return np.concatenate([np.einsum("si,si->s", v_rel_G, n), np.einsum("si,si->s", omega_G, es)])
