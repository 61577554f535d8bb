"""The bundled SHARPy HALE aircraft structure (cases/hale_aircraft.toml): free-free natural
modes against an independent frame FE built here straight from SHARPy's own model data
(benchmarks/peers/data/hale_aircraft.json, exported from the HDF5 inputs SHARPy reads): its nodes,
3-noded elements (each split in two linear ones), element frames from frame_of_reference_delta,
stiffness and mass matrices per element and its lumped mass; members join by shared nodes."""
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from mbs_wing.physics.model import build_model
from mbs_wing.physics.modes import compute_modes
from mbs_wing.pipeline import load_case

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).parent))
import independent_beam_fe as fe  # noqa: E402

DATA = json.loads((ROOT / "benchmarks" / "peers" / "data" / "hale_aircraft.json").read_text())
# SHARPy 2.4's own Modal solution of the model at n_elem_multiplier = 4 (peer output, written by
# benchmarks/peers/hale_structure_modes.py --multiplier 4): 10 rigid-body coordinates, then elastic
SHARPY_X4 = json.loads((ROOT / "benchmarks" / "peers" / "results" / "hale_structure_modes_x4.json").read_text())


def sharpy_frame(lumped_inertia=None):
    """(positions, elements, point masses) of SHARPy's HALE in the frame FE's input form;
    lumped_inertia (3, 3): replaces the lumped masses' inertia (SHARPy's: zero)."""
    positions = np.array(DATA["nodes_A_m"])
    e = DATA["elements"]
    elements = []
    for conn, delta, K, M in zip(e["connectivity"], e["frame_of_reference_delta_A"], e["stiffness_B"],
                                 e["mass_per_length_B"]):
        first, second, mid = conn
        x = positions[second] - positions[first]
        x /= np.linalg.norm(x)
        y = np.asarray(delta[0], float) - np.dot(delta[0], x) * x
        y /= np.linalg.norm(y)
        C = np.column_stack([x, y, np.cross(x, y)])
        M = np.asarray(M)
        for a, b in ((first, mid), (mid, second)):
            elements.append((a, b, C, np.asarray(K), M[3:, 3:], M[0, 0]))
    masses = [(p["node"], p["mass_kg"], np.asarray(p["position_B_m"]),
               np.asarray(p["inertia_B_kgm2"] if lumped_inertia is None else lumped_inertia))
              for p in DATA["lumped_masses"]]
    return positions, elements, masses


def test_hale_aircraft_structure_matches_sharpys_model_data():
    """Total mass 78.25 kg (SHARPy data's `totals`), six rigid-body modes (measured |omega| <
    1.5e-3 rad/s; tolerance 5e-3) and the ten lowest elastic frequencies against the independent
    FE of SHARPy's data at the same nodes: measured 1.7e-5 relative, all of it the body's 1e-3
    kg m^2 inertia that SHARPy's lumped mass does not have (tolerance 5e-5); with that inertia in
    the independent FE too, measured 9e-7 (tolerance 3e-6)."""
    case = load_case(ROOT / "cases" / "hale_aircraft.toml")
    model = build_model(case.model_spec(elements=6, member="right_wing"))        # SHARPy's 33 nodes
    assert model.n_ode2 == 6 * (33 + 7)           # each of the 7 joined members has its own root node
    assert model.total_mass() == pytest.approx(DATA["totals"]["mass_kg"], rel=1e-12)
    ours = compute_modes(model, 16).frequencies_rad_s
    positions, elements, masses = sharpy_frame()
    theirs = fe.frame_frequencies(positions, elements, masses, n_modes=16)
    assert np.all(np.abs(ours[:6]) < 5e-3)
    np.testing.assert_allclose(ours[6:], theirs[6:], rtol=5e-5)
    body_inertia = np.asarray(case.data["root"]["inertia_G"])
    same_body = fe.frame_frequencies(*sharpy_frame(lumped_inertia=body_inertia), n_modes=16)
    np.testing.assert_allclose(ours[6:], same_body[6:], rtol=3e-6)


def test_hale_aircraft_converged_frequencies_match_sharpys_modal_solution():
    """The elastic frequencies extrapolated (h^2) from 24 and 48 elements per 12 m of wing against
    SHARPy's own Modal solver on its model at four times its test's mesh: measured 3.4e-4
    relative at most (mode 16; SHARPy's quadratic elements at that mesh are not converged to
    better than about that either); tolerance 1e-3."""
    case = load_case(ROOT / "cases" / "hale_aircraft.toml")
    w = {n: compute_modes(build_model(case.model_spec(elements=n, member="right_wing")), 16).frequencies_rad_s[6:]
         for n in (24, 48)}
    extrapolated = w[48] + (w[48] - w[24]) / 3.0
    np.testing.assert_allclose(extrapolated, np.array(SHARPY_X4["frequencies_rad_s"][10:20]), rtol=1e-3)
