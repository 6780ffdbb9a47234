"""A full two-size force evaluation against one of the relaxation of new particles
(``Pipeline.compute(relax=True)``: stages 2-3 and the CSF skipped, the last full
evaluation's surface tension kept), alternating, one process.

    NUMBA_NUM_THREADS=1 python benchmarks/relax_evaluation.py [CASE] [rounds]

CASE defaults to cases/rp2d_L64_interface.yaml (its start). Prints the medians
in ms and their ratio.
"""
import os
import statistics
import sys
import time

from mpi4py import MPI

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "cases", "rp2d_L64_interface.yaml")
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 21
    case = load_case(path)
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    sim.forces()
    s, p = sim.slabs, sim.parts
    lo, length, periodic = s.search_box()

    def evaluation(relax):
        t = time.perf_counter()
        sim.pipeline.compute(p, sim.nbr, (length, periodic), refresh=lambda names: s.refresh(p, names),
                             reduce_sum=s.exact_sum, relax=relax)
        return time.perf_counter() - t

    evaluation(False)
    evaluation(True)
    full, relax = [], []
    for _ in range(rounds):
        full.append(evaluation(False))
        relax.append(evaluation(True))
    f, r = statistics.median(full), statistics.median(relax)
    print(f"{os.path.basename(path)}: {p.n_owned} particles; full evaluation {1e3 * f:.2f} ms, "
          f"relaxation evaluation {1e3 * r:.2f} ms (medians of {rounds}, alternating); ratio {r / f:.3f}")


if __name__ == "__main__":
    main()
