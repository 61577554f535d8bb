"""`mbs-wing compare`: a bespoke code's exchange file against the project's own solution.

Eigenpairs are matched by MAC on the nodal shapes (all six nodal components; a mesh that
differs is interpolated linearly along the arc length of each member onto the finer one) and by
frequency: the assignment maximises MAC - |ln(f_theirs / f_ours)|. Of a coupled system of ours
(flutter, flight_modes) only the structural eigenvalues take part: structural share
(stability.eigen_with_shares) >= STRUCTURAL_SHARE, so wake / lag eigenvalues are never paired.
Per pair: rel_frequency = |lambda_theirs| / |lambda_ours| - 1, rel_damping = zeta_theirs -
zeta_ours with zeta = -Re(lambda) / |lambda| (a damping ratio is already relative, to critical
damping: its difference is the relative damping measure that stays finite for undamped modes;
it is not divided by zeta_ours), mac. A pair is flagged when |rel_frequency| or |rel_damping|
exceeds the tolerance or its MAC is below min_mac (default derived from the tolerance,
1 - 2 tolerance, at least 0.5: 0.99 for the default 0.005); a pair of rigid-body modes (both
below RIGID_FREQUENCY) agrees. Static: the displacement
difference along the span (per node of the finer mesh, arc length along each member, the
other mesh interpolated), its maximum (m) and the same relative to our largest displacement.
Sweeps: at the speeds both files have (within 1e-9 relative), the branches matched by label
(else by position), max |lambda_theirs - lambda_ours| / |lambda_ours| (sweep.max_rel_difference).
Flutter / divergence: relative speed (and flutter frequency) differences; NaN is "none in the
range" (both none agree). Time histories: compare_time. Before any of this the file is checked
(validate.py, docs/exchange-checks.md): malformed -> InputError; at odds with itself -> its
consistency checks are flagged like a difference. Only the kinds both sides have are compared
(report compared / absent)."""
import numpy as np
import scipy.linalg as sl
from scipy.optimize import linear_sum_assignment

from ..errors import InputError
from ..physics.mode_tracking import mac_matrix

MIN_MAC = 0.99   # the derived threshold at the default tolerance 0.005
#: rad/s: a pair with both frequencies below this is a pair of rigid-body modes (as modes.compute_modes
#: labels them): they agree (zero), their round-off frequencies and their shapes within the degenerate
#: rigid-body subspace are not compared
RIGID_FREQUENCY = 1e-2


def min_mac_for(tolerance):
    """Least MAC of a matched pair when none is given: 1 - 2 tolerance, at least 0.5."""
    return max(0.5, 1.0 - 2.0 * float(tolerance))


def solve_matrices(data):
    """Eigenvalues (Im >= 0, ascending |lambda|) and full nodal shapes from a file's E, A or
    M, K (and free_dof; D if given is ignored for M, K). None when neither is there."""
    n_dof = 6 * len(data["node_arc_length"]) if "node_arc_length" in data else None
    if "M" in data and "K" in data:
        M, K = data["M"], data["K"]
        w2, X = sl.eig(K, M)
        keep = np.isfinite(w2) & (np.abs(w2) < 1e14)
        w2, X = np.real(w2[keep]), np.real(X[:, keep])
        order = np.argsort(w2)
        w2, X = w2[order], X[:, order]
        lam = np.where(w2 >= 0, 1j * np.sqrt(np.abs(w2)), np.sqrt(np.abs(w2)))
        n_free = M.shape[0]
    elif "E" in data and "A" in data:
        lam, Z = sl.eig(data["A"], data["E"])
        keep = np.isfinite(lam) & (np.abs(lam) < 1e12) & (lam.imag >= -1e-9)
        lam, Z = lam[keep], Z[:, keep]
        order = np.argsort(np.abs(lam))
        lam, Z = lam[order], Z[:, order]
        n_free = int(data["state_block_sizes"][0]) if "state_block_sizes" in data else len(data.get("free_dof", []))
        X = Z[:n_free]
    else:
        return None
    free = data.get("free_dof", np.arange(n_free))
    if len(free) != n_free:
        raise InputError("--against", f"free_dof has {len(free)} entries, the matrices {n_free} rows")
    full = np.zeros((n_dof or (int(np.max(free)) + 1), X.shape[1]), dtype=X.dtype)
    full[free] = X
    return lam, full


def eigen_set(data):
    """(eigenvalues (k,) complex, shapes (n_dof, k)) of an exchange dict, solving its matrices
    when it has no eigen-solution; None when it has neither."""
    if "mode_shape" in data and ("eigenvalues" in data or "frequencies_rad_s" in data):
        lam = data["eigenvalues"] if "eigenvalues" in data else 1j * np.asarray(data["frequencies_rad_s"])
        return np.asarray(lam, dtype=complex), np.asarray(data["mode_shape"])
    return solve_matrices(data)


def _grid(data, n_dof):
    n_nodes = n_dof // 6
    s = np.asarray(data.get("node_arc_length", np.arange(n_nodes, dtype=float)), dtype=float)
    member = np.asarray(data.get("node_member", np.zeros(n_nodes, dtype=int)))
    return s, member


def _on_grid(shapes, s, member, s_to, member_to):
    """Nodal shapes (n_dof, k) on nodes (s, member) interpolated onto nodes (s_to, member_to)."""
    k = shapes.shape[1]
    X = shapes.reshape(-1, 6, k)
    out = np.zeros((len(s_to), 6, k), dtype=shapes.dtype)
    for m in np.unique(member_to):
        src, dst = member == m, member_to == m
        if not np.any(src):
            raise InputError("--against", f"member {m + 1} of our model has no nodes in the file")
        order = np.argsort(s[src])
        ss = s[src][order]
        for c in range(6):
            for j in range(k):
                col = X[src][order][:, c, j]
                if np.iscomplexobj(col):
                    out[dst, c, j] = np.interp(s_to[dst], ss, col.real) + 1j * np.interp(s_to[dst], ss, col.imag)
                else:
                    out[dst, c, j] = np.interp(s_to[dst], ss, col)
    return out.reshape(-1, k)


def common_shapes(ours, X_ours, theirs, X_theirs, grid=False):
    """Both shape sets on one node set: the finer mesh's (the other interpolated); with grid,
    also that node set's (arc lengths, members)."""
    so, mo = _grid(ours, X_ours.shape[0])
    st, mt = _grid(theirs, X_theirs.shape[0])
    if len(so) == len(st) and np.allclose(so, st, atol=1e-9 * max(so.max(), 1.0)) and np.array_equal(mo, mt):
        out = X_ours, X_theirs, (so, mo)
    elif len(st) >= len(so):
        out = _on_grid(X_ours, so, mo, st, mt), X_theirs, (st, mt)
    else:
        out = X_ours, _on_grid(X_theirs, st, mt, so, mo), (so, mo)
    return out if grid else out[:2]


def _damping(lam):
    a = np.abs(lam)
    return np.where(a > 0, -lam.real / np.where(a > 0, a, 1.0), 0.0)


def compare_eigen(ours, theirs, tolerance, min_mac=MIN_MAC, n_pairs=None):
    """Matched eigenpairs and the MAC matrix; None when either side has no eigen-solution. Our
    eigenvalues with a structural share (coupled systems) below STRUCTURAL_SHARE are left out
    ('ours' keeps the index in our file)."""
    from ..physics.stability import STRUCTURAL_SHARE
    a, b = eigen_set(ours), eigen_set(theirs)
    if a is None or b is None:
        return None
    lo, Xo = a
    lt, Xt = b
    index = np.arange(len(lo))
    share = ours.get("eigen_structural_share")
    if share is not None and "mode_shape" in ours and len(share) == len(lo):
        index = index[np.asarray(share) >= STRUCTURAL_SHARE]
    k = min(len(index), n_pairs or len(index))
    index = index[:k]
    lo, Xo = lo[index], Xo[:, index]
    Xo, Xt = common_shapes(ours, Xo, theirs, Xt)
    mac = mac_matrix(Xo, Xt)
    fo, ft = np.abs(lo), np.abs(lt)
    ratio = np.abs(np.log(np.maximum(ft[None, :], 1e-300) / np.maximum(fo[:, None], 1e-300)))
    rows, cols = linear_sum_assignment(-(mac - ratio))
    labels_o = [list(ours["mode_labels"])[i] for i in index] if ours.get("mode_labels") else [""] * k
    labels_t = list(theirs.get("mode_labels", [])) or [""] * len(lt)
    pairs = []
    for i, j in sorted(zip(rows, cols)):
        rigid = fo[i] < RIGID_FREQUENCY and ft[j] < RIGID_FREQUENCY
        rel_f = 0.0 if rigid else (float(ft[j] / fo[i] - 1.0) if fo[i] > 0 else float("nan"))
        rel_d = 0.0 if rigid else float(_damping(lt[j:j + 1])[0] - _damping(lo[i:i + 1])[0])
        flagged = not rigid and not (abs(rel_f) <= tolerance and abs(rel_d) <= tolerance and mac[i, j] >= min_mac)
        pairs.append({"ours": int(index[i] + 1), "theirs": int(j + 1), "frequency_ours_rad_s": float(fo[i]),
                      "frequency_theirs_rad_s": float(ft[j]), "label": labels_o[i] if i < len(labels_o) else "",
                      "rel_frequency": rel_f, "rel_damping": rel_d, "mac": float(mac[i, j]), "flagged": bool(flagged)})
    return {"pairs": pairs, "mac_matrix": mac.tolist(), "n_ours": int(k), "n_theirs": int(len(lt)),
            "structural_only": bool(len(index) < len(a[0])),
            "ours_labels": [f"{index[i] + 1} {labels_o[i] if i < len(labels_o) else ''} {fo[i]:.3g}" for i in range(k)],
            "theirs_labels": [f"{j + 1} {labels_t[j] if j < len(labels_t) else ''} {ft[j]:.3g}" for j in range(len(lt))]}


def compare_static(ours, theirs, tolerance):
    """Static shape difference (reference state displacements), None without one in theirs."""
    if "ref_displacement" not in theirs or "ref_displacement" not in ours:
        return None
    uo = np.asarray(ours["ref_displacement"]).reshape(-1)
    ut = np.asarray(theirs["ref_displacement"]).reshape(-1)
    if not np.any(uo) and not np.any(ut):   # both undeformed: no static result to compare
        return None
    wide = lambda u: np.hstack([u.reshape(-1, 3), np.zeros((u.size // 3, 3))]).reshape(-1, 1)
    Xo, Xt, (s, member) = common_shapes(ours, wide(uo), theirs, wide(ut), grid=True)
    d = np.linalg.norm((Xt - Xo).reshape(-1, 6)[:, :3], axis=1)
    scale = np.linalg.norm(Xo.reshape(-1, 6)[:, :3], axis=1).max()
    if scale > 0:
        rel = float(d.max() / scale)
    else:
        rel = 0.0 if d.max() <= 1e-12 else float("inf")
    names = list(ours.get("member_names", []))
    along = {"arc_length": s.tolist(), "member": [names[m] if m < len(names) else str(m + 1) for m in member],
             "difference": d.tolist(), "displacement_ours": np.linalg.norm(Xo.reshape(-1, 6)[:, :3], axis=1).tolist()}
    return {"max_difference": float(d.max()), "rel_max_difference": rel,
            "max_displacement_ours": float(scale), "flagged": bool(rel > tolerance), "difference_along_span": along}


def compare_sweep(ours, theirs, tolerance):
    """Sweep eigenvalues at the speeds both have; None when not comparable."""
    need = ("sweep_speeds", "sweep_eigenvalues")
    if not all(n in ours and n in theirs for n in need):
        return None
    vo, vt = np.asarray(ours["sweep_speeds"], float), np.asarray(theirs["sweep_speeds"], float)
    Lo, Lt = np.asarray(ours["sweep_eigenvalues"]).reshape(len(vo), -1), np.asarray(theirs["sweep_eigenvalues"]).reshape(len(vt), -1)
    common = [(i, j) for i, v in enumerate(vo) for j in np.nonzero(np.abs(vt - v) <= 1e-9 * max(abs(v), 1.0))[0][:1]]
    if not common:
        return None
    lo_lab, lt_lab = list(ours.get("sweep_labels", [])), list(theirs.get("sweep_labels", []))
    if lo_lab and lt_lab and all(l in lt_lab for l in lo_lab) and len(set(lt_lab)) == len(lt_lab):
        match = [(b, lt_lab.index(l)) for b, l in enumerate(lo_lab)]
    else:
        match = [(b, b) for b in range(min(Lo.shape[1], Lt.shape[1]))]
    branches, worst = [], []
    for bo, bt in match:
        a, b = Lo[[i for i, _ in common], bo], Lt[[j for _, j in common], bt]
        ok = np.isfinite(a) & np.isfinite(b) & (np.abs(a) > 0)
        rel = float(np.max(np.abs(b[ok] - a[ok]) / np.abs(a[ok]))) if np.any(ok) else None
        branches.append({"ours": bo + 1, "theirs": bt + 1, "label": lo_lab[bo] if bo < len(lo_lab) else "",
                         "max_rel_difference": rel})
        if rel is not None:
            worst.append(rel)
    m = max(worst) if worst else None
    return {"common_speeds": [float(vo[i]) for i, _ in common], "max_rel_difference": m, "branches": branches,
            "flagged": bool(m is not None and m > tolerance)}


def _rel(ours, theirs, name):
    """{ours, theirs, rel, flagged (with the tolerance)} of a speed or frequency both files hold
    (NaN: none found in the range; both none agree, one none is a difference); None when either
    file lacks it."""
    o, t = ours.get(name), theirs.get(name)
    if o is None or t is None:
        return None
    o, t = float(o), float(t)
    if not np.isfinite(o) or not np.isfinite(t):
        both = not np.isfinite(o) and not np.isfinite(t)
        return {"ours": o if np.isfinite(o) else None, "theirs": t if np.isfinite(t) else None,
                "rel": 0.0 if both else None}
    return {"ours": o, "theirs": t, "rel": t / o - 1.0}


def _outside(rel, tolerance):
    return rel is None or abs(rel) > tolerance


def compare_stability(ours, theirs, tolerance):
    flutter, divergence = _rel(ours, theirs, "flutter_speed"), _rel(ours, theirs, "divergence_speed")
    if flutter is None and divergence is None:
        return None, None
    out_f = None
    if flutter is not None:
        out_f = {"speed_ours": flutter["ours"], "speed_theirs": flutter["theirs"], "rel_speed": flutter["rel"]}
        freq = _rel(ours, theirs, "flutter_frequency_rad_s")
        out_f["rel_frequency"] = None if freq is None else freq["rel"]
        out_f["flagged"] = bool(_outside(flutter["rel"], tolerance)
                                or (freq is not None and _outside(freq["rel"], tolerance)))
    out_d = None
    if divergence is not None:
        out_d = {"speed_ours": divergence["ours"], "speed_theirs": divergence["theirs"], "rel_speed": divergence["rel"],
                 "flagged": bool(_outside(divergence["rel"], tolerance))}
    return out_f, out_d


def _tip_node(data, n_nodes):
    if "time_tip_node" in data:
        return int(data["time_tip_node"])
    s, member = _grid(data, 6 * n_nodes)
    first = np.nonzero(member == 0)[0]
    return int(first[np.argmax(s[first])]) if first.size else n_nodes - 1


def compare_time(ours, theirs, tolerance):
    """Time histories: their nodal displacements (any mesh with node_arc_length: interpolated
    along the arc length onto our nodes; without it, the same nodes as ours, then linearly in time onto our times inside their time range) against ours.
    time.nrmse (3,) per G component of the tip history: RMS over time of (u_theirs - u_ours)
    divided by the RMS over time of our tip displacement magnitude |u_ours| (one scale for the
    three components, so that a component that stays near zero does not divide by zero);
    nrmse_norm the same for the difference vector (a history scaled by 1 + e gives e);
    max_difference (m) max over time and nodes of |u_theirs - u_ours|. Flagged when nrmse_norm
    or any component exceeds the tolerance. None without time histories on both sides."""
    need = ("time", "time_node_displacement")
    if not all(n in ours and n in theirs for n in need):
        return None
    to, Uo = np.asarray(ours["time"], float), np.asarray(ours["time_node_displacement"], float)
    tt, Ut = np.asarray(theirs["time"], float), np.asarray(theirs["time_node_displacement"], float)
    if Ut.ndim != 3 or Ut.shape[0] != tt.size or Ut.shape[2] != 3:
        raise InputError("--against", f"time_node_displacement must have shape (n_times, n_nodes, 3) with "
                         f"n_times = {tt.size}, got {Ut.shape}")
    order = np.argsort(tt)
    tt, Ut = tt[order], Ut[order]
    inside = (to >= tt[0] - 1e-12) & (to <= tt[-1] + 1e-12)
    if inside.sum() < 2:
        raise InputError("--against", f"their time range [{tt[0]:g}, {tt[-1]:g}] s does not overlap ours "
                         f"[{to[0]:g}, {to[-1]:g}] s")
    to, Uo = to[inside], Uo[inside]
    n_o, n_t = Uo.shape[1], Ut.shape[1]
    wide = lambda U: np.concatenate([U, np.zeros_like(U)], axis=2).transpose(1, 2, 0).reshape(-1, U.shape[0])
    so, mo = _grid(ours, 6 * n_o)
    st, mt = _grid(theirs, 6 * n_t)
    if "node_arc_length" not in theirs and n_t != n_o:
        raise InputError("--against", f"time_node_displacement has {n_t} nodes, ours {n_o}: give node_arc_length "
                         "(and node_member) so that it can be interpolated")
    if "node_arc_length" not in theirs or (n_o == n_t and np.allclose(so, st, atol=1e-9 * max(so.max(), 1.0))
                                           and np.array_equal(mo, mt)):
        Ut_s = Ut
    else:   # their mesh onto our nodes (along the arc length of each member)
        Ut_s = _on_grid(wide(Ut), st, mt, so, mo).reshape(n_o, 6, -1)[:, :3].transpose(2, 0, 1)
    Ut_o = np.empty_like(Uo)
    for i in range(n_o):
        for c in range(3):
            Ut_o[:, i, c] = np.interp(to, tt, Ut_s[:, i, c])
    tip = _tip_node(ours, n_o)
    uo, ut = Uo[:, tip], Ut_o[:, tip]
    scale = float(np.sqrt(np.mean(np.sum(uo ** 2, axis=1))))
    diff = ut - uo
    rms = np.sqrt(np.mean(diff ** 2, axis=0))
    rms_norm = float(np.sqrt(np.mean(np.sum(diff ** 2, axis=1))))
    if scale > 0:
        nrmse, nrmse_norm = (rms / scale).tolist(), rms_norm / scale
    else:
        nrmse = [0.0 if r <= 1e-12 else float("inf") for r in rms]
        nrmse_norm = 0.0 if rms_norm <= 1e-12 else float("inf")
    d_all = np.linalg.norm(Ut_o - Uo, axis=2)
    flagged = bool(nrmse_norm > tolerance or max(nrmse) > tolerance)
    return {"nrmse": nrmse, "nrmse_norm": float(nrmse_norm), "rms_tip_ours": scale,
            "max_difference": float(d_all.max()), "max_tip_difference": float(np.linalg.norm(diff, axis=1).max()),
            "tip_node": tip + 1, "n_times": int(to.size), "time_range": [float(to[0]), float(to[-1])],
            "flagged": flagged, "history": {"t": to.tolist(), "tip_ours": uo.tolist(), "tip_theirs": ut.tolist()}}


KINDS = ("eigen", "static", "sweep", "flutter", "divergence", "time")
ABSENT = {"eigen": "no eigen-solution (or M, K or E, A to solve) on both sides",
          "static": "no deformed reference state (ref_displacement) on either side",
          "sweep": "no stability sweep at common speeds on both sides",
          "flutter": "no flutter_speed on both sides", "divergence": "no divergence_speed on both sides",
          "time": "no time histories (time, time_node_displacement) on both sides"}


def compare_data(ours, theirs, tolerance=0.005, min_mac=None, n_pairs=None):
    """Report dict: eigen, static, sweep, flutter, divergence, time (each None when not
    comparable), compared (the kinds compared), absent (kind -> why not), consistency (the
    file's results against its own matrices, validate.consistency), tolerance, min_mac (None:
    min_mac_for(tolerance)), within_tolerance (no pair, kind or consistency check flagged)."""
    from .validate import consistency
    min_mac = min_mac_for(tolerance) if min_mac is None else float(min_mac)
    report = {"tolerance": tolerance, "min_mac": min_mac, "case": ours.get("case_name"),
              "analysis": ours.get("analysis"), "theirs_producer": theirs.get("producer")}
    report["eigen"] = compare_eigen(ours, theirs, tolerance, min_mac, n_pairs)
    report["static"] = compare_static(ours, theirs, tolerance)
    report["sweep"] = compare_sweep(ours, theirs, tolerance)
    report["flutter"], report["divergence"] = compare_stability(ours, theirs, tolerance)
    report["time"] = compare_time(ours, theirs, tolerance)
    report["compared"] = [k for k in KINDS if report[k] is not None]
    report["absent"] = {k: ABSENT[k] for k in KINDS if report[k] is None}
    if not report["compared"]:
        raise InputError("--against", "the file holds nothing to compare (no eigen-solution, M and K, E and A, "
                         "deformed reference state, stability points or time histories)")
    report["consistency"] = consistency(theirs)
    flags = [p["flagged"] for p in (report["eigen"] or {}).get("pairs", [])]
    flags += [report[p]["flagged"] for p in KINDS[1:] if report[p]]
    flags += [c["flagged"] for c in report["consistency"]]
    report["within_tolerance"] = not any(flags)
    return report


def format_compare(report):
    """Printed table of a compare report."""
    lines = [f"compare {report['case']}:{report['analysis']} against {report.get('theirs_producer') or 'the file'} "
             f"(tolerance {report['tolerance']:g}, MAC >= {report['min_mac']:g})"]
    for c in report.get("consistency", []):
        lines.append(f"file consistency, {c['check']}: {c['value']:.3e} (tolerance {c['tolerance']:g})"
                     f"{'  FLAGGED: the file disagrees with itself' if c['flagged'] else ''}")
    if report["eigen"]:
        lines.append(f"{'ours':>5} {'theirs':>6} {'label':>8} {'f_ours':>10} {'f_theirs':>10} {'rel_f':>9} "
                     f"{'rel_damp':>9} {'MAC':>7}")
        for p in report["eigen"]["pairs"]:
            lines.append(f"{p['ours']:>5} {p['theirs']:>6} {p['label']:>8} {p['frequency_ours_rad_s']:>10.4f} "
                         f"{p['frequency_theirs_rad_s']:>10.4f} {p['rel_frequency']:>+9.2e} {p['rel_damping']:>+9.2e} "
                         f"{p['mac']:>7.4f}{'  FLAGGED' if p['flagged'] else ''}")
    if report["static"]:
        s = report["static"]
        lines.append(f"static: max displacement difference {s['max_difference']:.4g} m "
                     f"({s['rel_max_difference']:.3g} of {s['max_displacement_ours']:.4g} m){'  FLAGGED' if s['flagged'] else ''}")
    if report.get("sweep"):
        w = report["sweep"]
        worst = "n/a" if w["max_rel_difference"] is None else f"{w['max_rel_difference']:.3e}"
        lines.append(f"sweep: {len(w['common_speeds'])} common speeds, max relative eigenvalue difference "
                     f"{worst}{'  FLAGGED' if w['flagged'] else ''}")
    for what in ("flutter", "divergence"):
        part = report[what]
        if part:
            rel = "n/a" if part["rel_speed"] is None else f"{part['rel_speed']:+.3e}"
            speed = lambda v: "none in the range" if v is None else f"{v:.6g} m/s"
            lines.append(f"{what}: ours {speed(part['speed_ours'])}, theirs {speed(part['speed_theirs'])}, rel {rel}"
                         f"{'  FLAGGED' if part['flagged'] else ''}")
    if report.get("time"):
        w = report["time"]
        lines.append(f"time: tip nrmse [x, y, z] = [{', '.join(f'{v:.3e}' for v in w['nrmse'])}], |u| "
                     f"{w['nrmse_norm']:.3e}; max displacement difference {w['max_difference']:.4g} m "
                     f"({w['n_times']} times){'  FLAGGED' if w['flagged'] else ''}")
    if report.get("absent"):
        lines.append(f"compared: {', '.join(report['compared'])}; not compared: {', '.join(report['absent'])}")
    lines.append("within tolerance" if report["within_tolerance"] else "OUTSIDE tolerance")
    return "\n".join(lines)


def run_compare(case, path, out_dir, tolerance=0.005, analysis=None, elements=None, min_mac=None, n_pairs=None):
    """Read `path`, build ours (the analysis named in the file, or `analysis`; a flight_modes
    file's condition and aero model), compare, write <out>/<case>_compare.json, the MAC figure
    and the static difference figure. Returns (report, json path)."""
    import json
    from pathlib import Path
    from .export import build_exchange
    from .files import read
    from .validate import check_against_case
    from ..analyses.base import FigureData
    from ..pipeline import prepare_out_dir
    from ..report.figures import render
    out_dir = prepare_out_dir(out_dir)     # an unwritable --out fails before anything is computed
    theirs = read(path)
    name = analysis or theirs.get("analysis")
    if not name:
        modes = [n for n, s in case.analyses.items() if s["type"] == "modes"]
        if not modes:
            raise InputError("--analysis", "the file names no analysis and the case has no modes analysis")
        name = modes[0]
    ours = build_exchange(case, name, elements=elements, model_kind=theirs.get("aero_model") or None,
                          condition=theirs.get("flight_condition") or None)
    check_against_case(ours, theirs, f"--against: {Path(path).name}")
    report = compare_data(ours, theirs, tolerance, min_mac, n_pairs)
    report["against"] = str(path)
    report["figures"] = []
    if report["eigen"]:
        e = report["eigen"]
        mac = np.array(e["mac_matrix"])
        # the figure shows their eigenpairs that are matched or resemble one of ours (MAC >= 0.5):
        # a coupled system's wake and lag eigenvectors would only crowd it (the JSON has them all)
        matched = {p["theirs"] - 1 for p in e["pairs"]}
        rows = [int(label.split()[0]) for label in e["ours_labels"]]      # our file index of each row
        cols = [j for j in range(mac.shape[1]) if j in matched or (mac.shape[0] and mac[:, j].max() >= 0.5)]
        fig = FigureData(f"{case.name}_compare_mac.png", "mac_matrix", dict(
            mac=mac[:, cols], ours_labels=e["ours_labels"], theirs_labels=[e["theirs_labels"][j] for j in cols],
            pairs=[(rows.index(p["ours"]), cols.index(p["theirs"] - 1)) for p in e["pairs"]],
            title=f"{case.name}: MAC, ours vs theirs"))
        render(fig, out_dir)
        report["figures"].append(fig.filename)
    if report["static"]:
        along = report["static"]["difference_along_span"]
        fig = FigureData(f"{case.name}_compare_static.png", "static_difference", dict(
            arc_length=np.array(along["arc_length"]), member=along["member"], difference=np.array(along["difference"]),
            displacement=np.array(along["displacement_ours"]), title=f"{case.name}: static shape, theirs - ours"))
        render(fig, out_dir)
        report["figures"].append(fig.filename)
    if report["time"]:
        h = report["time"]["history"]
        fig = FigureData(f"{case.name}_compare_time.png", "time_difference", dict(
            t=np.array(h["t"]), ours=np.array(h["tip_ours"]), theirs=np.array(h["tip_theirs"]),
            scale=report["time"]["rms_tip_ours"], title=f"{case.name}: tip displacement, ours vs theirs"))
        render(fig, out_dir)
        report["figures"].append(fig.filename)
    target = out_dir / f"{case.name}_compare.json"
    target.write_text(json.dumps(report, indent=1, default=lambda x: None))
    return report, target
