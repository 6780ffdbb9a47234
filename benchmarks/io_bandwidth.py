"""Write bandwidth of one collective snapshot of a scene's initial state.

    python benchmarks/io_bandwidth.py [--case cases/rp3d_L64.yaml]
    mpirun -n 2 python benchmarks/io_bandwidth.py

Builds this rank's particles of the case's initial state (1e6 for the 3D
L/h = 64 box) and writes the snapshot fields of docs/method.md's output contract (rho, p, colour set to
their initial values, no force evaluation) three times to a temporary
directory; prints the median MB/s.
"""
import argparse
import os
import statistics
import tempfile
import time

import numpy as np
from mpi4py import MPI

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.io.snapshot import write_snapshot
from parsph.scenes import build_particles


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default=os.path.join(os.path.dirname(__file__), "..", "cases", "rp3d_L64.yaml"))
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    case = load_case(args.case)
    slabs = Slabs(comm, case)
    p = build_particles(case, slabs.x_lo, slabs.x_hi)
    rho0 = np.where(p["phase"] == 1, case.derived.rho_l, case.derived.rho_g)
    fields = {"x": p["x"], "v": p["v"], "rho": rho0, "p": np.zeros(len(rho0)), "phase": p["phase"],
              "id": p["id"], "color": p["phase"].astype(float)}
    d = comm.bcast(tempfile.mkdtemp(prefix="parsph_bw_") if comm.rank == 0 else None)
    rates = []
    for k in range(3):
        path = os.path.join(d, f"snap_{k}.h5")
        comm.Barrier()
        t0 = time.perf_counter()
        write_snapshot(path, comm, fields, {"time": 0.0, "t_plus": 0.0, "step": 0, "dim": case.dim,
                                            "case": case.to_yaml()})
        dt = time.perf_counter() - t0
        if comm.rank == 0:
            rates.append(os.path.getsize(path) / 1e6 / dt)
            os.remove(path)
    n = comm.allreduce(len(rho0))
    if comm.rank == 0:
        print(f"{comm.size} rank(s), {n} particles: {statistics.median(rates):.0f} MB/s "
              f"(median of 3; {os.path.basename(args.case)})")


if __name__ == "__main__":
    main()
