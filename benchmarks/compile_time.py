"""Numba compile time of the full two-phase pipeline: cold (empty cache) and warm.

    python benchmarks/compile_time.py

Runs the first force evaluation of a tiny 2D and 3D case in fresh processes,
once with an empty NUMBA_CACHE_DIR and once more with it filled, and merges
the seconds into benchmarks/results.json.
"""
import json
import os
import subprocess
import sys
import tempfile

SNIPPET = r"""
import time
t0 = time.perf_counter()
from mpi4py import MPI
from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation
for dim, hd, L in ((2, 2.0, 16), (3, 1.5625, 32)):
    case = build_case({"scene": "rayleigh_plateau", "dim": dim,
                       "resolution": {"L_over_h": L, "h_over_dr": hd}, "flow": {"epsilon": 0.5}})
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    sim.forces()
print(time.perf_counter() - t0)
"""


def first_call_seconds(cache):
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", SNIPPET], env=env, capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    with tempfile.TemporaryDirectory() as cache:
        cold = first_call_seconds(cache)
        warm = first_call_seconds(cache)
    print(f"first force evaluation, 2D + 3D: cold cache {cold:.1f} s, warm cache {warm:.1f} s")
    path = os.path.join(os.path.dirname(__file__), "results.json")
    db = json.load(open(path)) if os.path.exists(path) else {}
    db["compile_seconds"] = {"cold": cold, "warm": warm}
    with open(path, "w") as fh:
        json.dump(db, fh, indent=2)


if __name__ == "__main__":
    main()
