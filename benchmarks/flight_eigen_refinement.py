"""Benchmark: the flight modes' refined eigen-solve (CoupledLinearSystem.eigen(refine=True)) against
the plain one on the Helios flying wing (cases/flying_wing.toml, strip theory, trimmed), half model
and full span. Prints JSON: sizes, times (plain, refined: both with eigenvectors, as flight_modes
asks), their ratio, and how far a different shift (0.5 against the default) moves the phugoid and
short period of each solve (the plain solve's round-off; the refined one's is below 1e-8)."""
import json
import os
import time
from dataclasses import replace

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

from mbs_wing.pipeline import load_case

CASES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cases")


def main():
    case = load_case(os.path.join(CASES, "flying_wing.toml"))
    out = {}
    for tag, c in (("half", case), ("full_span", case.for_analysis({"full_span": True}))):
        flight = c.flight_spec()
        ff = c.free_flight(flight.conditions[0])
        trim = ff.trim(replace(flight.trim, initial=dict(flight.trim.initial)))
        system = ff.linearise(trim.state)
        _, phugoid, short = ff.flight_modes(system, max_frequency=50.0)
        targets = np.array([phugoid.eigenvalue, short.eigenvalue])
        row = {"states": int(system.A.shape[0])}
        for refine in (False, True):
            t = time.perf_counter()
            lam, _ = system.eigen(refine=refine)
            row[f"{'refined' if refine else 'plain'}_s"] = time.perf_counter() - t
            lam_shifted, _ = system.eigen(shift=0.5, refine=refine)
            moved = [float(np.min(np.abs(lam_shifted - lam[np.argmin(np.abs(lam - x))])) / abs(x)) for x in targets]
            row[f"{'refined' if refine else 'plain'}_shift_sensitivity"] = moved
        row["ratio"] = row["refined_s"] / row["plain_s"]
        out[tag] = row
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
