"""Checks of an exchange file before anything in it is believed (docs/exchange-checks.md).

`check_file` (malformed: InputError naming the variable, exit 2 from the command line): every
array's shape against the counts the file declares (node_arc_length / node_position: n_nodes,
free_dof: n_free, ...; n_dof = 6 n_nodes, state blocks summing to the state count), indices in
range, finite values (NaN only where format.py documents it), M symmetric and positive
semi-definite, the variables that belong together (M with K, E with A and its block sizes,
eigenvalues with mode_shape, ...) and what each analysis type needs to be compared.

`check_against_case` (malformed for this case, exit 2): the file's analysis type is the case
analysis' type; without node_arc_length its shapes are on our mesh; with it, every member spans
the arc length of ours.

`consistency` (a file at odds with itself: a failed comparison, exit 1): K, M against the
file's own eigenpairs (relative eigen-residual), the descriptor system E, A against its own
eigenvalues and flutter point, E, A against the structural and aerodynamic blocks they are
built from.
"""
import numpy as np
import scipy.linalg as sl

from ..errors import InputError
from .format import VARIABLES

#: variables that may hold NaN (format.py: 'NaN: none found / where not found')
NAN_ALLOWED = ("phugoid_eigenvalue", "short_period_eigenvalue", "sweep_eigenvalues", "flutter_speed",
               "flutter_frequency_rad_s", "divergence_speed")
SYMMETRY_TOLERANCE = 1e-8        # max |M - M^T| / max |M|
DEFINITENESS_TOLERANCE = 1e-9    # least eigenvalue of M >= -1e-9 x its largest
EIGEN_RESIDUAL_TOLERANCE = 1e-4  # ||K phi - w^2 M phi|| / max(||K phi||, w^2 ||M phi||)
NULL_VECTOR_FLOOR = 1e-10        # least denominator of the eigen-residual, x ||K||_2 ||phi||
PENCIL_TOLERANCE = 1e-3          # |lambda_file - lambda(A, E)| / max(|lambda_file|, 1e-3 max |lambda_file|)
FLUTTER_POINT_TOLERANCE = 1e-5   # |lambda(A, E) - i omega_f| / omega_f
#: eigenvalues of E, A above this (rad/s, 16 kHz) are not checked: the stiff axial and shear modes
#: of the pencil (1e9 N/m against small masses) are ill-conditioned (two solvers 0.24 % apart at
#: 3.1e5 rad/s on the BWB) and a (near) singular E has numerically infinite eigenvalues (1e11 rad/s
#: in the Goland VLM export); the flight, aerodynamic and low structural modes lie far below
MAX_CHECKED_EIGENVALUE = 1e5
REBUILD_TOLERANCE = 1e-9         # max |A - A(M, D, K, aero blocks)| / max |A|, likewise E
MESH_SPAN_TOLERANCE = 1e-3       # relative difference of a member's arc length, theirs against ours

#: variables that are given together (the first needs the others)
TOGETHER = (
    ("M", ("K",)), ("K", ("M",)), ("D", ("M", "K")),
    ("E", ("A",)), ("A", ("E",)),
    ("mode_shape", ("eigenvalues|frequencies_rad_s",)),
    ("eigenvalues", ("mode_shape",)), ("frequencies_rad_s", ("mode_shape",)),
    ("sweep_eigenvalues", ("sweep_speeds",)), ("sweep_speeds", ("sweep_eigenvalues",)),
    ("time_node_displacement", ("time",)), ("time", ("time_node_displacement",)),
    ("node_member", ("node_arc_length",)),
)

#: analysis type -> alternatives of variable sets a file of that type must hold (one is enough)
REQUIRED = {
    "modes": (("eigenvalues|frequencies_rad_s", "mode_shape"), ("M", "K")),
    "static": (("ref_displacement",),),
    "flutter": (("flutter_speed",), ("sweep_speeds", "sweep_eigenvalues"), ("E", "A"),
                ("eigenvalues|frequencies_rad_s", "mode_shape")),
    "flight_modes": (("E", "A"), ("eigenvalues|frequencies_rad_s", "mode_shape"), ("M", "K")),
    "dynamic": (("time", "time_node_displacement"),),
    "prescribed_root_motion": (("time", "time_node_displacement"),),
    "gust_response": (("time", "time_node_displacement"),),
}


def _field(where, name):
    return f"{where}: {name}" if name else where


def _has(data, alternative):
    return any(n in data for n in alternative.split("|"))


def _names(alternative):
    return " or ".join(alternative.split("|"))


def _shape(var, value):
    if var.kind == "texts":
        return (len(value),)
    return np.shape(value)


def _shape_text(var, dims):
    return str(tuple(dims.get(d, d) if isinstance(d, str) else d for d in var.shape))


def _dimensions(data, where):
    """Bind the symbolic dimensions of format.py (in its order: the model's counts first) and check
    every later array against them; returns the dict of dimensions."""
    dims, source = {}, {}

    def bind(dim, value, name):
        if dim not in dims:
            dims[dim], source[dim] = int(value), name
            derived = {"n_nodes": (("n_dof", 6 * value),), "n_strips": (("n_u", 2 * value), ("n_y", 2 * value))}
            for other, v in derived.get(dim, ()):
                if other not in dims:
                    dims[other], source[other] = int(v), f"{source[dim]} ({dim} = {value})"
            if dim == "n_dof" and "n_nodes" not in dims:
                if value % 6:
                    raise InputError(_field(where, name), f"has {value} rows: the nodal basis has 6 DOFs per node")
                dims["n_nodes"], source["n_nodes"] = value // 6, f"{name} (n_dof = {value})"
            return True
        return dims[dim] == value

    for var in VARIABLES:
        if var.name not in data or var.kind == "text" or not var.shape:
            continue
        shape = _shape(var, data[var.name])
        for d, s in zip(var.shape, shape):
            if isinstance(d, int):
                continue
            if not bind(d, s, var.name):
                raise InputError(_field(where, var.name), f"has shape {tuple(shape)}, expected {_shape_text(var, dims)} "
                                 f"({d} = {dims[d]} from {source[d]})")
    sizes = data.get("state_block_sizes")
    if sizes is not None:
        sizes = np.asarray(sizes)
        if np.any(sizes < 0):
            raise InputError(_field(where, "state_block_sizes"), "must not be negative")
        if "n_z" in dims and int(sizes.sum()) != dims["n_z"]:
            raise InputError(_field(where, "state_block_sizes"), f"sum to {int(sizes.sum())}, but E, A are "
                             f"{dims['n_z']} x {dims['n_z']}")
        if len(sizes) < 2 or sizes[0] != sizes[1]:
            raise InputError(_field(where, "state_block_sizes"), f"must start with the sizes of x and x_t (equal), "
                             f"got {sizes.tolist()}")
        if "n_free" in dims and sizes[0] != dims["n_free"]:
            raise InputError(_field(where, "state_block_sizes"), f"x has {int(sizes[0])} states, expected n_free = "
                             f"{dims['n_free']} (from {source['n_free']})")
    return dims


def _indices(data, dims, where):
    """1-based indices (0-based after reading) inside the counts they index."""
    ranges = (("node_member", "n_members"), ("element_nodes", "n_nodes"), ("point_mass_node", "n_nodes"),
              ("fixed_dof", "n_dof"), ("free_dof", "n_dof"), ("dependent_dof", "n_dof"), ("strip_element", "n_elements"),
              ("panel_strip", "n_strips"), ("time_root_node", "n_nodes"), ("time_tip_node", "n_nodes"))
    for name, dim in ranges:
        if name not in data or np.size(data[name]) == 0:
            continue
        top = int(np.max(data[name]))
        if dim in dims and top >= dims[dim]:
            raise InputError(_field(where, name), f"holds index {top + 1}, but there are only {dims[dim]} "
                             f"({dim}, from the file's other variables; indices are 1-based)")
    free = data.get("free_dof")
    if free is not None:
        free = np.asarray(free)
        if np.any(np.diff(free) <= 0):
            raise InputError(_field(where, "free_dof"), "must be ascending without repeats")
        fixed = data.get("fixed_dof")
        if fixed is not None and np.intersect1d(free, fixed).size:
            raise InputError(_field(where, "fixed_dof"), f"DOF {int(np.intersect1d(free, fixed)[0]) + 1} is also in "
                             "free_dof")
    for name in ("state_block_sizes", "aero_mass_in_M"):
        if name in data and np.any(np.asarray(data[name]) < 0):
            raise InputError(_field(where, name), "must not be negative")


def _finite(data, where):
    for var in VARIABLES:
        if var.name not in data or var.kind in ("text", "texts") or var.name in NAN_ALLOWED:
            continue
        a = np.asarray(data[var.name])
        if a.size and not np.all(np.isfinite(a)):
            bad = ~np.isfinite(a)
            first = tuple(int(i) + 1 for i in np.argwhere(bad)[0]) if a.ndim else ()
            raise InputError(_field(where, var.name), f"{int(bad.sum())} of {a.size} entries are NaN or Inf"
                             + (f" (first at {first}, 1-based)" if first else ""))


def _mass_matrix(data, where):
    """M symmetric (SYMMETRY_TOLERANCE) and positive semi-definite (DEFINITENESS_TOLERANCE)."""
    if "M" not in data:
        return
    M = np.asarray(data["M"])
    scale = np.abs(M).max() if M.size else 0.0
    if not scale > 0:
        raise InputError(_field(where, "M"), "is zero")
    asym = np.abs(M - M.T).max() / scale
    if asym > SYMMETRY_TOLERANCE:
        i, j = np.unravel_index(np.argmax(np.abs(M - M.T)), M.shape)
        raise InputError(_field(where, "M"), f"must be symmetric: max |M - M^T| / max |M| = {asym:.3g} (tolerance "
                         f"{SYMMETRY_TOLERANCE:g}) at ({i + 1}, {j + 1})")
    w = sl.eigvalsh(0.5 * (M + M.T))
    if w[0] < -DEFINITENESS_TOLERANCE * max(w[-1], 0.0) or not w[-1] > 0:
        raise InputError(_field(where, "M"), f"must be positive semi-definite: least eigenvalue {w[0]:.4g}, largest "
                         f"{w[-1]:.4g} (tolerance {DEFINITENESS_TOLERANCE:g} of the largest)")


def _together(data, where):
    for name, needs in TOGETHER:
        if name in data:
            for alternative in needs:
                if not _has(data, alternative):
                    raise InputError(_field(where, _names(alternative)), f"missing: required with {name}")
    if "M" in data and "mode_shape" in data and "free_dof" not in data and \
            np.shape(data["mode_shape"])[0] != np.shape(data["M"])[0]:
        raise InputError(_field(where, "free_dof"), f"missing: required to place the {np.shape(data['M'])[0]} rows of "
                         f"M, K among the {np.shape(data['mode_shape'])[0]} nodal DOFs of mode_shape")
    if "E" in data and "state_block_sizes" not in data and "free_dof" not in data:
        raise InputError(_field(where, "state_block_sizes"), "missing: required with E, A (or free_dof) to find the "
                         "displacement states")


def _required(data, where):
    kind = data.get("analysis_type")
    if not kind:
        return
    if kind not in REQUIRED:
        raise InputError(_field(where, "analysis_type"), f"must be one of {', '.join(REQUIRED)}, got {kind!r}")
    options = REQUIRED[kind]
    if any(all(_has(data, a) for a in option) for option in options):
        return
    first = options[0]
    missing = [_names(a) for a in first if not _has(data, a)]
    others = "; or ".join(", ".join(_names(a) for a in option) for option in options[1:])
    raise InputError(_field(where, missing[0]), f"missing: a {kind} file needs {', '.join(_names(a) for a in first)}"
                     + (f" (or {others})" if others else ""))


def check_file(data, where="--against"):
    """InputError (naming the variable) when an exchange dict (files.read) is malformed."""
    dims = _dimensions(data, where)
    _indices(data, dims, where)
    _finite(data, where)
    _together(data, where)
    _required(data, where)
    _mass_matrix(data, where)
    return dims


# ---------------------------------------------------------------------------------- against the case
def _spans(data):
    s = np.asarray(data["node_arc_length"], float)
    member = np.asarray(data.get("node_member", np.zeros(len(s), dtype=int)))
    return {int(m): float(s[member == m].max() - s[member == m].min()) for m in np.unique(member)}


def check_against_case(ours, theirs, where="--against"):
    """InputError when the file cannot be compared with our model: another analysis type, shapes
    on another mesh without its arc lengths, or members of another length."""
    kind, our_kind = theirs.get("analysis_type"), ours.get("analysis_type")
    if kind and our_kind and kind != our_kind:
        raise InputError(_field(where, "analysis_type"), f"is {kind!r}, but the case's analysis "
                         f"{ours.get('analysis')!r} is a {our_kind!r} analysis")
    n_ours = len(ours["node_arc_length"])
    if "node_arc_length" not in theirs:
        free = theirs.get("free_dof")
        if free is not None and np.size(free) and int(np.max(free)) >= 6 * n_ours:
            raise InputError(_field(where, "free_dof"), f"holds DOF {int(np.max(free)) + 1}, our model has "
                             f"{6 * n_ours} ({n_ours} nodes): give node_arc_length to compare on another mesh")
        for name, rows in (("mode_shape", 6 * n_ours), ("rigid_body_modes", 6 * n_ours), ("ref_displacement", n_ours)):
            if name in theirs and np.shape(theirs[name])[0] != rows:
                raise InputError(_field(where, name), f"has {np.shape(theirs[name])[0]} rows, our model {rows} "
                                 f"({n_ours} nodes): give node_arc_length (and node_member) to compare on another mesh")
        return
    if "node_member" in theirs and "member_names" in theirs and "member_names" in ours:
        if list(theirs["member_names"]) != list(ours["member_names"]):
            raise InputError(_field(where, "member_names"), f"are {', '.join(theirs['member_names'])}; our model's "
                             f"{', '.join(ours['member_names'])}")
    spans_o, spans_t = _spans(ours), _spans(theirs)
    names = list(ours.get("member_names", []))
    for m, span in spans_o.items():
        label = names[m] if m < len(names) else str(m + 1)
        if m not in spans_t:
            raise InputError(_field(where, "node_member"), f"no node on member {label} of our model")
        if abs(spans_t[m] - span) > MESH_SPAN_TOLERANCE * max(span, 1e-12):
            raise InputError(_field(where, "node_arc_length"), f"member {label} spans {spans_t[m]:.6g} m, ours "
                             f"{span:.6g} m (tolerance {MESH_SPAN_TOLERANCE:g} relative): another model")


# ---------------------------------------------------------------------------------- consistency
def _equilibrated(A, E, sweeps=20):
    """Row and column scaling of the pencil (A, E) to unit largest entries of |A| + |E| (the nodal
    matrices mix 1e9 N/m axial stiffness with light rotations: unscaled QZ loses accuracy)."""
    rows, cols = np.ones(len(A)), np.ones(len(A))
    for _ in range(sweeps):
        B = np.abs(rows[:, None] * A * cols) + np.abs(rows[:, None] * E * cols)
        rows /= np.sqrt(np.where(B.max(axis=1) > 0, B.max(axis=1), 1.0))
        B = np.abs(rows[:, None] * A * cols) + np.abs(rows[:, None] * E * cols)
        cols /= np.sqrt(np.where(B.max(axis=0) > 0, B.max(axis=0), 1.0))
    return rows[:, None] * A * cols, rows[:, None] * E * cols


def pencil_eigenvalues(A, E):
    """Finite eigenvalues of A z = lambda E z (QZ on the equilibrated pencil)."""
    lam = sl.eigvals(*_equilibrated(np.asarray(A, float), np.asarray(E, float)))
    return lam[np.isfinite(lam)]


def _eigen_residual(data):
    """Relative eigen-residual of the file's eigenpairs in its K, M (undamped modes)."""
    K, M = np.asarray(data["K"]), np.asarray(data["M"])
    free = np.asarray(data.get("free_dof", np.arange(K.shape[0])))
    X = np.asarray(data["mode_shape"])[free]
    lam = np.asarray(data["eigenvalues"] if "eigenvalues" in data else 1j * np.asarray(data["frequencies_rad_s"]),
                     dtype=complex)
    w2 = -(lam ** 2).real                      # lambda = i omega: omega^2; a real lambda (negative w2) kept
    KX, MX = K @ X, M @ X
    num = np.linalg.norm(KX - MX * w2, axis=0)
    # a rigid-body mode: K phi and omega^2 M phi are round-off; measured against 1e-10 ||K|| ||phi||
    # (measured: 3e-16 ||K|| ||phi||; for the flexible modes of our exports the floor stays below
    # 0.13 ||K phi||)
    floor = NULL_VECTOR_FLOOR * np.linalg.norm(K, 2) * np.linalg.norm(X, axis=0)
    den = np.maximum.reduce([np.linalg.norm(KX, axis=0), np.abs(w2) * np.linalg.norm(MX, axis=0), floor])
    res = num / np.where(den > 0, den, 1.0)
    j = int(np.argmax(res))
    return {"check": "eigenpairs in K, M", "measure": "||K phi - omega^2 M phi|| / max(||K phi||, omega^2 ||M phi||)",
            "value": float(res[j]), "worst_mode": j + 1, "n_checked": int(res.size),
            "tolerance": EIGEN_RESIDUAL_TOLERANCE, "flagged": bool(res[j] > EIGEN_RESIDUAL_TOLERANCE)}


def _pencil(data, pencil):
    """The file's eigenvalues against those of its own (A, E)."""
    lam = np.asarray(data["eigenvalues"], dtype=complex)
    lam = lam[np.abs(lam) <= MAX_CHECKED_EIGENVALUE]
    if not lam.size or not pencil.size:
        return None
    scale = np.maximum(np.abs(lam), 1e-3 * np.abs(lam).max())
    d = np.array([np.min(np.abs(pencil - v)) for v in lam]) / np.where(scale > 0, scale, 1.0)
    j = int(np.argmax(d))
    return {"check": "eigenvalues of E, A", "measure": "min |lambda(A, E) - lambda_file| / max(|lambda_file|, "
            "1e-3 max |lambda_file|), |lambda_file| <= 1e5 rad/s", "value": float(d[j]), "worst_mode": j + 1, "n_checked": int(lam.size),
            "tolerance": PENCIL_TOLERANCE, "flagged": bool(d[j] > PENCIL_TOLERANCE)}


def _flutter_point(data, pencil):
    """At ref_speed = flutter_speed, (A, E) has a neutral eigenvalue at the flutter frequency."""
    w = float(data["flutter_frequency_rad_s"])
    target = 1j * w
    d = np.abs(pencil - target) / max(w, 1e-12)
    j = int(np.argmin(d))
    return {"check": "flutter point of E, A", "measure": "min |lambda(A, E) - i omega_flutter| / omega_flutter",
            "value": float(d[j]), "tolerance": FLUTTER_POINT_TOLERANCE, "flagged": bool(d[j] > FLUTTER_POINT_TOLERANCE)}


AERO_BLOCKS = ("D", "strip_G", "strip_T_q", "strip_T_v", "aero_A", "aero_B", "aero_C", "aero_D", "aero_E",
               "aero_K_steady", "aero_D_steady", "aero_D_steady_part", "aero_mass_in_M")


def _rebuilt(data):
    from .export import rebuild_coupled
    E, A = rebuild_coupled(data)
    if E.shape != np.shape(data["E"]):
        return {"check": "E, A from M, D, K and the aero blocks", "measure": "shape", "value": float("inf"),
                "tolerance": REBUILD_TOLERANCE, "flagged": True}
    a = np.abs(A - data["A"]).max() / max(np.abs(data["A"]).max(), 1e-300)
    e = np.abs(E - data["E"]).max() / max(np.abs(data["E"]).max(), 1e-300)
    value = float(max(a, e))
    return {"check": "E, A from M, D, K and the aero blocks", "measure": "max |A - A_rebuilt| / max |A| (and E)",
            "value": value, "tolerance": REBUILD_TOLERANCE, "flagged": bool(value > REBUILD_TOLERANCE)}


def consistency(data):
    """Checks of a file's results against its own matrices: list of {check, measure, value,
    tolerance, flagged} (empty when the file has nothing to check)."""
    checks = []
    has_eigen = "mode_shape" in data and ("eigenvalues" in data or "frequencies_rad_s" in data)
    coupled = "E" in data and "A" in data
    if coupled:
        pencil = pencil_eigenvalues(data["A"], data["E"])
        if "eigenvalues" in data:
            c = _pencil(data, pencil)
            if c:
                checks.append(c)
        speed, flutter = data.get("ref_speed"), data.get("flutter_speed")
        if flutter is not None and speed is not None and np.isfinite(float(flutter)) and \
                abs(float(speed) - float(flutter)) <= 1e-9 * abs(float(flutter)) and \
                np.isfinite(float(data.get("flutter_frequency_rad_s", np.nan))):
            checks.append(_flutter_point(data, pencil))
        if all(n in data for n in ("M", "K") + AERO_BLOCKS):
            checks.append(_rebuilt(data))
    elif has_eigen and "M" in data and "K" in data:
        checks.append(_eigen_residual(data))
    return checks
