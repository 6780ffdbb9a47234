"""Numba compile time of the full two-phase pipeline: cold (empty cache) and warm.

    python benchmarks/compile_time.py

Runs the first force evaluation of a small 2D and 3D case in fresh processes,
once with an empty NUMBA_CACHE_DIR and once more with it filled; the compile
(or cache-load) time is the first evaluation minus a second, identical one.
Merges the seconds, and the whole process times, into benchmarks/runs/<date>-<commit>.json.
"""
import json
import os
import subprocess
import sys
import tempfile

import _out

SNIPPET = r"""
import time
t0 = time.perf_counter()
from mpi4py import MPI
from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation
compile_s = 0.0
for dim, hd, L in ((2, 2.0, 24), (3, 1.5625, 32)):
    case = build_case({"scene": "rayleigh_plateau", "dim": dim,
                       "resolution": {"L_over_h": L, "h_over_dr": hd}, "flow": {"epsilon": 0.5}})
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    t1 = time.perf_counter()
    sim.forces()
    t2 = time.perf_counter()
    sim.force_rebuild = True          # the same work again, now compiled
    sim.forces()
    compile_s += (t2 - t1) - (time.perf_counter() - t2)
print(time.perf_counter() - t0, compile_s)
"""


def first_call_seconds(cache):
    env = {**os.environ, "NUMBA_CACHE_DIR": cache}
    out = subprocess.run([sys.executable, "-c", SNIPPET], env=env, capture_output=True, text=True, check=True)
    total, compile_s = map(float, out.stdout.strip().splitlines()[-1].split())
    return total, compile_s


def main():
    with tempfile.TemporaryDirectory() as cache:
        cold, cold_c = first_call_seconds(cache)
        warm, warm_c = first_call_seconds(cache)
    print(f"compile (first force evaluation minus a second one), 2D + 3D: cold cache "
          f"{cold_c:.1f} s, warm cache {warm_c:.1f} s; whole process incl. imports and set-up: "
          f"{cold:.1f} s / {warm:.1f} s")
    path = _out.default_path()
    db = json.load(open(path)) if os.path.exists(path) else {}
    db["compile_seconds"] = {"cold": cold_c, "warm": warm_c,
                             "process_cold": cold, "process_warm": warm}
    with open(path, "w") as fh:
        json.dump(db, fh, indent=2)


if __name__ == "__main__":
    main()
