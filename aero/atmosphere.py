"""International Standard Atmosphere (ICAO 1993 / US 1976) to 47 km geopotential altitude
and the airspeed conversions of the thesis (Natella 2015, eq. 7.16).

All quantities SI: altitude m, temperature K, pressure Pa, density kg/m^3, speeds m/s.
"""
from __future__ import annotations

import numpy as np

from .errors import AeroInputError

G0 = 9.80665            # m/s^2
R_AIR = 287.05287       # J/(kg K)
GAMMA = 1.4
T0 = 288.15             # K, sea level
P0 = 101325.0           # Pa, sea level
RHO0 = P0 / (R_AIR * T0)  # 1.2250 kg/m^3
A0_THESIS = 340.0       # m/s, speed of sound used in thesis eq. 7.16

# layer base altitudes (m) and lapse rates (K/m)
_H_BASE = np.array([0.0, 11000.0, 20000.0, 32000.0, 47000.0])
_LAPSE = np.array([-0.0065, 0.0, 0.001, 0.0028])


def _layer_bases():
    T = [T0]
    p = [P0]
    for i, L in enumerate(_LAPSE):
        dh = _H_BASE[i + 1] - _H_BASE[i]
        Tb, pb = T[-1], p[-1]
        if L == 0.0:
            p.append(pb * np.exp(-G0 * dh / (R_AIR * Tb)))
        else:
            p.append(pb * (1.0 + L * dh / Tb) ** (-G0 / (L * R_AIR)))
        T.append(Tb + L * dh)
    return np.array(T), np.array(p)


_T_BASE, _P_BASE = _layer_bases()


R_EARTH = 6356766.0     # m, US 1976 effective Earth radius for geopotential altitude


def isa(altitude_m, geometric=True):
    """ISA state at altitude ``altitude_m`` (m, scalar or array, -1 km .. 47 km).

    ``geometric=True`` (default): the input is geometric altitude (as in the usual ISA tables,
    e.g. rho(20 km) = 0.08891 kg/m^3), converted to geopotential h = R z / (R + z);
    ``geometric=False``: the input already is geopotential altitude.
    Returns (T [K], p [Pa], rho [kg/m^3], a [m/s]) with the shape of the input.
    """
    h = np.asarray(altitude_m, dtype=float)
    if geometric:
        h = R_EARTH * h / (R_EARTH + h)
    if not np.all(np.isfinite(h)) or np.any(h < -1000.0) or np.any(h > 47000.0):
        raise AeroInputError("altitude_m: must be finite and within [-1000, 47000] m")
    i = np.clip(np.searchsorted(_H_BASE, h, side="right") - 1, 0, len(_LAPSE) - 1)
    L = _LAPSE[i]
    Tb = _T_BASE[i]
    pb = _P_BASE[i]
    dh = h - _H_BASE[i]
    T = Tb + L * dh
    with np.errstate(divide="ignore", invalid="ignore"):
        p_grad = pb * (1.0 + L * dh / Tb) ** (-G0 / np.where(L == 0.0, 1.0, L * R_AIR))
    p_iso = pb * np.exp(-G0 * dh / (R_AIR * Tb))
    p = np.where(L == 0.0, p_iso, p_grad)
    rho = p / (R_AIR * T)
    a = np.sqrt(GAMMA * R_AIR * T)
    if np.ndim(altitude_m) == 0:
        return float(T), float(p), float(rho), float(a)
    return T, p, rho, a


def eas_to_tas(eas, altitude_m):
    """True airspeed (m/s) from equivalent airspeed ``eas`` (m/s): TAS = EAS sqrt(rho0/rho)."""
    _, _, rho, _ = isa(altitude_m)
    return np.asarray(eas, dtype=float) * np.sqrt(RHO0 / rho)


def tas_to_eas(tas, altitude_m):
    """Equivalent airspeed (m/s) from true airspeed ``tas`` (m/s)."""
    _, _, rho, _ = isa(altitude_m)
    return np.asarray(tas, dtype=float) * np.sqrt(rho / RHO0)


def tas_from_mach(mach, altitude_m):
    """True airspeed (m/s) = M a(h) with the ISA speed of sound a(h)."""
    _, _, _, a = isa(altitude_m)
    return np.asarray(mach, dtype=float) * a


def eas_from_mach(mach, altitude_m, a0=A0_THESIS):
    """Equivalent airspeed (m/s) of thesis eq. 7.16: EAS = a0 M sqrt(p(h)/p0), a0 = 340 m/s.

    (With the ISA sea-level a0 = 340.294 m/s this equals tas_to_eas(tas_from_mach(M, h), h).)
    """
    _, p, _, _ = isa(altitude_m)
    return a0 * np.asarray(mach, dtype=float) * np.sqrt(p / P0)


def prandtl_glauert_factor(mach):
    """Prandtl-Glauert compressibility factor 1 / sqrt(1 - M^2) (-) of the subsonic Mach number
    ``mach``: linearised subsonic lift and moment coefficients are the incompressible ones times
    this factor (thin airfoil, attached flow). Raises AeroInputError outside 0 <= M < 1."""
    M = float(mach)
    if not (np.isfinite(M) and 0.0 <= M < 1.0):
        raise AeroInputError(f"mach: Prandtl-Glauert needs 0 <= M < 1, got {mach!r}")
    return 1.0 / np.sqrt(1.0 - M * M)
