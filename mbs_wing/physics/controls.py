"""Control surfaces as a list: each a trailing-edge surface on a span range of a lifting member,
deflected by its own control deflection (rad) through a gearing, antisymmetric ones (ailerons)
with the opposite deflection on the mirror-image strips across the aircraft's symmetry plane.

Sign convention (docs/conventions.md): a positive surface deflection moves the trailing edge
toward -z_S (down on a wing whose flatwise normal is up) and adds lift. An antisymmetric control's
positive deflection is the right (+y_G) surface trailing edge down and the left one up: a
rolling moment to the left (negative about the forward body axis).

The per-strip deflection the aerodynamics takes (AeroCoupling.flap_deflection) is the sum over
the controls of gain (N,) x deflection; a strip carries at most one control."""
from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..errors import InputError

#: kinds of control surface (a label for tables and plots; the physics is the same)
CONTROL_KINDS = ("flap", "elevator", "aileron", "rudder", "elevon", "flaperon", "ruddervator")


@dataclass
class ControlSurface:
    """One control surface: name (the trim variable / input naming it), kind (CONTROL_KINDS),
    member (lifting member), s_range (s_start, s_end) m: the strips whose centres lie in it,
    hinge_chord (chord fraction of the hinge aft of the leading edge, VLM), gearing (surface
    deflection per unit control deflection), antisymmetric (the mirror-image strips deflect
    opposite; mirrored: they deflect alike, a symmetric pair), effectiveness / cm_per_rad (strip-theory flap lift and moment per rad; None: the
    [aero.strip] values), deflection (rad, initial or fixed value in trim), bounds (rad), follows
    (None, or the name of the control whose deflection this one takes times its gearing: its
    strips' gains join that control's, fold_followers)."""

    name: str
    member: str
    s_range: tuple
    kind: str = "flap"
    hinge_chord: float = 0.75
    gearing: float = 1.0
    antisymmetric: bool = False
    effectiveness: Optional[float] = None
    cm_per_rad: Optional[float] = None
    deflection: float = 0.0
    bounds: tuple = (-0.5, 0.5)
    mirrored: bool = False
    follows: Optional[str] = None


def strip_gains(control: ControlSurface, s_mid, r_mid_G, y_plane, where):
    """(N,) surface deflection per unit control deflection of each strip of the control's member
    (strip centres at arc lengths s_mid (N,) and positions r_mid_G (N, 3)): gearing on the strips
    inside s_range; antisymmetric: also on their mirror images across the plane y_G = y_plane,
    signed +1 on the right (y_G > y_plane) and -1 on the left; mirrored: also on their mirror
    images, +1 on both sides. InputError naming `where` when an antisymmetric or mirrored
    control's strips have no mirror-image strips (a half-span member)."""
    s_mid = np.asarray(s_mid, float)
    lo, hi = control.s_range
    inside = (s_mid >= lo) & (s_mid <= hi)
    if not (control.antisymmetric or control.mirrored):
        return np.where(inside, float(control.gearing), 0.0)
    r = np.asarray(r_mid_G, float)
    mirrored = r * np.array([1.0, -1.0, 1.0]) + np.array([0.0, 2.0 * y_plane, 0.0])
    distance = np.linalg.norm(mirrored[:, None, :] - r[None, :, :], axis=2)
    partner = np.argmin(distance, axis=1)
    widths = np.linalg.norm(np.diff(r, axis=0), axis=1) if len(r) > 1 else np.ones(1)
    matched = distance[np.arange(len(r)), partner] <= 1e-6 * max(float(np.max(widths)), 1e-300) + 1e-9
    if np.any(inside & ~matched):
        flag = "antisymmetric" if control.antisymmetric else "mirrored"
        raise InputError(f"{where}.{flag}", f"the strips of {control.member!r} in s_range have no "
                         f"mirror-image strips across the symmetry plane y_G = {y_plane:g} m: an {flag} "
                         "control needs a full-span member meshed symmetrically")
    both = inside | (inside[partner] & matched)
    side = np.sign(r[:, 1] - y_plane) if control.antisymmetric else np.ones(len(r))
    return np.where(both, float(control.gearing) * side, 0.0)


def strip_deflection(gains, values):
    """(N,) surface deflection (rad) of every strip: sum over the controls of gains[name] (N,) x
    values[name] (rad); gains: name -> (N,) array."""
    total = None
    for name, gain in gains.items():
        term = np.asarray(gain, float) * float(values.get(name, 0.0))
        total = term if total is None else total + term
    return total


def strip_runs(gain):
    """Contiguous runs [(first, last + 1), ...] of strips with the same non-zero gain (a lattice
    control surface each: one deflection per run)."""
    gain = np.asarray(gain, float)
    runs, start = [], None
    for i in range(gain.size + 1):
        value = gain[i] if i < gain.size else 0.0
        if start is not None and value != gain[start]:
            runs.append((start, i))
            start = None
        if start is None and value != 0.0:
            start = i
    return runs


def check_overlap(gains, where):
    """No strip carries two controls (gains: name -> (N,)); InputError naming the later control."""
    taken = {}
    for name, gain in gains.items():
        for i in np.nonzero(np.asarray(gain) != 0.0)[0]:
            if int(i) in taken:
                raise InputError(f"{where}.{name}.s_range", f"overlaps control {taken[int(i)]!r} on strip {int(i)}: a "
                                 "strip carries at most one control surface")
            taken[int(i)] = name


def fold_followers(gains, controls):
    """name -> (N,) gains over one set of strips with each following control's gains added to its
    leader's (ControlSurface.follows) and the follower left out: a follower has no deflection of
    its own."""
    folded = {name: np.array(gain, float) for name, gain in gains.items()}
    for c in controls:
        if c.follows is not None:
            folded[c.follows] = folded[c.follows] + folded.pop(c.name)
    return folded
