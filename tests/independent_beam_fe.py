"""An independent linear beam FE (no mbs_wing, no aero imports): a straight clamped wing along
+y_G, chord along x_G (aft), Euler-Bernoulli flatwise (w = u_z, theta_x = dw/dy) and chordwise
(u_x, theta_z = -du_x/dy) bending with cubic Hermite elements, St-Venant torsion (theta_y,
linear) and a stiff axial bar (u_y, linear); consistent mass with the centre of mass x_cg aft of
the reference axis (w_cg = w - x_cg theta_y). Writes an exchange file (format
mbs-wing-exchange-1, as a bespoke code would: 1-based indices, MATLAB layout) with M, K, the
free DOFs, frequencies and nodal mode shapes.

    python tests/independent_beam_fe.py patil OUT.mat [--elements 40] [--gj-factor 1.04]
"""
import argparse

import numpy as np
import scipy.linalg as sl

WINGS = {
    # L m, GJ, EI_flat, EI_chord N m^2, m kg/m, I_x about the cg kg m, x_cg m aft of the reference axis
    "patil": dict(L=16.0, GJ=1.0e4, EI_flat=2.0e4, EI_chord=4.0e6, m=0.75, I_x=0.1, x_cg=0.0),
    "goland": dict(L=6.096, GJ=0.987e6, EI_flat=9.77e6, EI_chord=9.77e9, m=35.71, I_x=8.64, x_cg=0.18288),
}


def hermite(xi, h):
    """Cubic Hermite shape functions and second derivatives (w.r.t. y) at xi in [0, 1]."""
    N = np.array([1 - 3 * xi ** 2 + 2 * xi ** 3, h * (xi - 2 * xi ** 2 + xi ** 3), 3 * xi ** 2 - 2 * xi ** 3,
                  h * (-xi ** 2 + xi ** 3)])
    B = np.array([-6 + 12 * xi, h * (-4 + 6 * xi), 6 - 12 * xi, h * (-2 + 6 * xi)]) / h ** 2
    return N, B


def assemble(L, GJ, EI_flat, EI_chord, m, I_x, x_cg, n_elements, gj_factor=1.0):
    """Full (6 n_nodes)^2 M, K in the nodal basis [u_x, u_y, u_z, th_x, th_y, th_z] per node."""
    GJ = GJ * gj_factor
    EA = 1e3 * max(GJ, EI_flat, EI_chord)
    n_nodes = n_elements + 1
    h = L / n_elements
    nd = 6 * n_nodes
    M, K = np.zeros((nd, nd)), np.zeros((nd, nd))
    gp, gw = np.polynomial.legendre.leggauss(5)
    xs, ws = 0.5 * (gp + 1), 0.5 * gw
    for e in range(n_elements):
        a, b = 6 * e, 6 * (e + 1)
        # field -> (global dofs, sign per dof) of the element
        w_dofs, w_sign = [a + 2, a + 3, b + 2, b + 3], np.array([1.0, 1.0, 1.0, 1.0])
        v_dofs, v_sign = [a + 0, a + 5, b + 0, b + 5], np.array([1.0, -1.0, 1.0, -1.0])   # theta_z = -du_x/dy
        t_dofs, y_dofs = [a + 4, b + 4], [a + 1, b + 1]
        for xi, wt in zip(xs, ws):
            N, B = hermite(xi, h)
            Nl, Bl = np.array([1 - xi, xi]), np.array([-1.0, 1.0]) / h
            jw = wt * h
            Nw = np.zeros(nd); Nw[w_dofs] = N * w_sign
            Bw = np.zeros(nd); Bw[w_dofs] = B * w_sign
            Nv = np.zeros(nd); Nv[v_dofs] = N * v_sign
            Bv = np.zeros(nd); Bv[v_dofs] = B * v_sign
            Nt = np.zeros(nd); Nt[t_dofs] = Nl
            Bt = np.zeros(nd); Bt[t_dofs] = Bl
            Ny = np.zeros(nd); Ny[y_dofs] = Nl
            By = np.zeros(nd); By[y_dofs] = Bl
            Ncg = Nw - x_cg * Nt          # flatwise displacement of the centre of mass
            K += jw * (EI_flat * np.outer(Bw, Bw) + EI_chord * np.outer(Bv, Bv) + GJ * np.outer(Bt, Bt)
                       + EA * np.outer(By, By))
            M += jw * (m * (np.outer(Ncg, Ncg) + np.outer(Nv, Nv) + np.outer(Ny, Ny)) + I_x * np.outer(Nt, Nt))
    return M, K, np.linspace(0.0, L, n_nodes)


def assemble_timoshenko(L, stiffness, m, inertia, n_elements):
    """Linear 3D Timoshenko beam along x with a full (6, 6) section stiffness (strains [axial,
    shear y, shear z, twist, curvature y, curvature z] = [u_x', u_y' - th_z, u_z' + th_y, th_x',
    th_y', th_z']) and a full (6, 6) section damping left to the caller (same pattern as the
    stiffness): linear elements, stiffness by one-point (reduced) integration, which is free of
    shear locking and converges at h^2; consistent mass (m kg/m at the axis, inertia (3, 3) kg m
    rotary inertia per length). Returns the full (6 n_nodes)^2 M, K in the nodal basis
    [u_x, u_y, u_z, th_x, th_y, th_z] (small rotation vector) and the strain operator B (6, 12)
    of one element, so that any section matrix C gives the element matrix h B^T C B."""
    n_nodes = n_elements + 1
    h = L / n_elements
    # strain at the element centre from the 12 element DOFs [node a (6), node b (6)]
    B = np.zeros((6, 12))
    for i in range(6):
        B[[0, 1, 2, 3, 4, 5][i], i] = -1.0 / h
        B[i, 6 + i] = 1.0 / h
    B[1, 5] = B[1, 11] = -0.5          # - th_z at the centre
    B[2, 4] = B[2, 10] = 0.5           # + th_y at the centre
    k_e = h * B.T @ np.asarray(stiffness, dtype=float) @ B
    J = np.zeros((6, 6))
    J[:3, :3] = m * np.eye(3)
    J[3:, 3:] = np.asarray(inertia, dtype=float)
    m_e = np.zeros((12, 12))
    for (a, b), w in (((0, 0), 1 / 3), ((0, 1), 1 / 6), ((1, 0), 1 / 6), ((1, 1), 1 / 3)):
        m_e[6 * a:6 * a + 6, 6 * b:6 * b + 6] = h * w * J
    nd = 6 * n_nodes
    M, K = np.zeros((nd, nd)), np.zeros((nd, nd))
    for e in range(n_elements):
        sl_ = slice(6 * e, 6 * e + 12)
        M[sl_, sl_] += m_e
        K[sl_, sl_] += k_e
    return M, K, B


def timoshenko_frequencies(L, stiffness, m, inertia, n_elements, n_modes=6):
    """Lowest n_modes circular frequencies (rad/s) of the clamped-free beam of assemble_timoshenko."""
    M, K, _ = assemble_timoshenko(L, stiffness, m, inertia, n_elements)
    free = slice(6, None)
    try:
        w2 = sl.eigh(K[free, free], M[free, free], eigvals_only=True, subset_by_index=[0, n_modes - 1])
    except sl.LinAlgError:   # massless rotations (zero rotary inertia): singular M
        w2 = sl.eigvals(K[free, free], M[free, free])
        w2 = np.sort(w2[np.isfinite(w2)].real)[:n_modes]
    return np.sqrt(w2)


def solve(wing, n_elements=40, gj_factor=1.0, n_modes=10):
    M, K, y = assemble(**WINGS[wing], n_elements=n_elements, gj_factor=gj_factor)
    free = np.arange(6, M.shape[0])                      # node 1 clamped
    Mf, Kf = M[np.ix_(free, free)], K[np.ix_(free, free)]
    w2, X = sl.eigh(Kf, Mf, subset_by_index=[0, n_modes - 1])
    shapes = np.zeros((M.shape[0], n_modes))
    shapes[free] = X
    return dict(M=Mf, K=Kf, free=free, y=y, omega=np.sqrt(w2), shapes=shapes)


def exchange(wing, n_elements=40, gj_factor=1.0, n_modes=10):
    """The exchange-file variables (1-based indices, as written to the file)."""
    r = solve(wing, n_elements, gj_factor, n_modes)
    n = r["y"].size
    return {"format_version": "mbs-wing-exchange-1", "producer": "independent_beam_fe.py", "case_name": wing,
            "analysis": "modes",
            "node_position": np.column_stack([np.zeros(n), r["y"], np.zeros(n)]),
            "node_arc_length": r["y"], "node_member": np.ones(n),
            "element_nodes": np.column_stack([np.arange(1, n), np.arange(2, n + 1)]).astype(float),
            "free_dof": r["free"] + 1.0, "M": r["M"], "K": r["K"],
            "frequencies_rad_s": r["omega"], "eigenvalues": 1j * r["omega"], "mode_shape": r["shapes"]}


def write(data, path):
    if str(path).endswith(".mat"):
        import scipy.io
        scipy.io.savemat(str(path), data, oned_as="column")
    else:
        np.savez(path, **data)


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("wing", choices=sorted(WINGS))
    p.add_argument("out")
    p.add_argument("--elements", type=int, default=40)
    p.add_argument("--gj-factor", type=float, default=1.0)
    a = p.parse_args()
    write(exchange(a.wing, a.elements, a.gj_factor), a.out)


def _skew(d):
    return np.array([[0.0, -d[2], d[1]], [d[2], 0.0, -d[0]], [-d[1], d[0], 0.0]])


def assemble_frame(positions, elements, point_masses=(), links=()):
    """Linear 3D frame of the Timoshenko elements of assemble_timoshenko turned into G, for
    joined members. Nodal basis [u (3) in G, small rotation vector (3) in G] per node, so members
    sharing a node are joined rigidly. positions (n, 3) m; elements: (node_a, node_b, C_GS (3, 3)
    section frame with x_S along a -> b, stiffness (6, 6) and rotary inertia (3, 3) per length
    in the section frame, mass per length kg/m); point_masses: (node, mass kg, offset (3,) in G
    from the node, inertia (3, 3) in G about the mass); links: (master, slave): the slave node
    moves rigidly with the master (rigid offset). Returns M, K (6 n)^2 and T (6 n, n_kept) with
    the nodal DOFs = T @ the kept DOFs (slave nodes eliminated)."""
    positions = np.asarray(positions, dtype=float)
    nd = 6 * len(positions)
    M, K = np.zeros((nd, nd)), np.zeros((nd, nd))
    for a, b, C, stiffness, inertia, m in elements:
        C = np.asarray(C, dtype=float)
        h = float(np.linalg.norm(positions[b] - positions[a]))
        Me, Ke, _ = assemble_timoshenko(h, stiffness, m, inertia, 1)
        R = np.kron(np.eye(4), C.T)                    # local DOFs from global ones
        idx = np.r_[6 * a:6 * a + 6, 6 * b:6 * b + 6]
        M[np.ix_(idx, idx)] += R.T @ Me @ R
        K[np.ix_(idx, idx)] += R.T @ Ke @ R
    for node, mass, d, J in point_masses:
        L = np.hstack([np.eye(3), -_skew(np.asarray(d, float))])
        Mp = mass * L.T @ L
        Mp[3:, 3:] += np.asarray(J, dtype=float)
        M[6 * node:6 * node + 6, 6 * node:6 * node + 6] += Mp
    T = np.eye(nd)
    slaves = []
    for master, slave in links:
        d = positions[slave] - positions[master]
        A = np.eye(6)
        A[:3, 3:] = -_skew(d)
        T[6 * slave:6 * slave + 6] = A @ T[6 * master:6 * master + 6]
        slaves.extend(range(6 * slave, 6 * slave + 6))
    kept = np.setdiff1d(np.arange(nd), slaves)
    return M, K, T[:, kept]


def frame_frequencies(positions, elements, point_masses=(), links=(), clamped=(), n_modes=10):
    """Lowest n_modes circular frequencies (rad/s, rigid-body modes as 0) of assemble_frame with
    the nodes in `clamped` fixed; empty `clamped`: free-free."""
    M, K, T = assemble_frame(positions, elements, point_masses, links)
    fixed = np.concatenate([np.arange(6 * c, 6 * c + 6) for c in clamped]) if len(clamped) else np.zeros(0, int)
    T = T[:, np.abs(T[fixed]).sum(axis=0) == 0]        # the clamped DOFs (and what follows them) dropped
    w2 = sl.eigh(T.T @ K @ T, T.T @ M @ T, eigvals_only=True, subset_by_index=[0, n_modes - 1])
    return np.sqrt(np.clip(w2, 0.0, None))


def straight_nodes(start, direction, length, n_elements, up=(0.0, 0.0, 1.0)):
    """Node positions (n + 1, 3) of a straight member and its section frame C_GS (x along the
    member, z as close to `up` as the axis allows)."""
    t = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    z = np.asarray(up, dtype=float) - np.dot(up, t) * t
    z /= np.linalg.norm(z)
    return (np.asarray(start, float) + np.outer(np.linspace(0.0, length, n_elements + 1), t),
            np.column_stack([t, np.cross(z, t), z]))
