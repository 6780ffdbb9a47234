"""A full two-size force evaluation against those of the relaxation of new
particles, alternating, one process:

* ``relax``: ``Simulation.forces(relax=True)``, stages 2-3 and the CSF skipped,
  the last full evaluation's surface tension kept;
* ``subset``: the same with ``moving=`` the particles a relaxation of ``K`` new
  particles moves (they and every particle with one in its list), which
  computes their forces and the densities beside them only.

    NUMBA_NUM_THREADS=1 python benchmarks/relax_evaluation.py [CASE] [rounds] [K]

CASE defaults to cases/rp2d_L64_interface.yaml (its start); the K "new"
particles (default 24, six 2D splits' children) are the fine ones beside the
size boundary with the smallest ids. Prints the medians in ms and the ratios
to the full evaluation.
"""
import os
import statistics
import sys
import time

import numpy as np
from mpi4py import MPI

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "cases", "rp2d_L64_interface.yaml")
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 21
    k = int(sys.argv[3]) if len(sys.argv) > 3 else 24
    case = load_case(path)
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    sim.forces()
    p, n = sim.parts, sim.parts.n_owned
    edge = sim._beside_a_size_boundary() & (p.level[:n] == 0)
    new = np.sort(p.id[:n][edge])[:k]
    moving = sim._beside(new)

    def evaluation(kind):
        t = time.perf_counter()
        if kind == "full":
            sim.forces()
        else:
            sim.forces(relax=True, moving=moving if kind == "subset" else None)
        return time.perf_counter() - t

    kinds = ("full", "relax", "subset")
    for kind in kinds:
        evaluation(kind)
    times = {kind: [] for kind in kinds}
    for _ in range(rounds):
        for kind in kinds:
            times[kind].append(evaluation(kind))
    med = {kind: statistics.median(t) for kind, t in times.items()}
    print(f"{os.path.basename(path)}: {n} particles, {len(new)} new, {int(moving.sum())} moving; "
          + ", ".join(f"{kind} {1e3 * med[kind]:.2f} ms ({med[kind] / med['full']:.3f})" for kind in kinds)
          + f" (medians of {rounds}, alternating)")


if __name__ == "__main__":
    main()
