"""Milliseconds per step of the 2D paper case on one process, for comparing two trees.

    cd TREE && NUMBA_NUM_THREADS=1 PYTHONPATH=TREE python /path/to/benchmarks/step_cost.py [L_over_h] [steps]

Run it alternately on two checkouts (e.g. ``git worktree add /tmp/old COMMIT``)
to compare their per-step cost in one sitting: full two-phase physics
(epsilon = 0.5), the sound speed fixed at 33.8 u0 so that both trees take the
same steps, 5 warm-up steps, then ``steps`` timed steps; it prints ms per step,
particle-steps per second and the neighbour builds in the timed window. Uses
only ``Simulation.forces``, ``global_dt`` and ``advance``, which every tree has.
"""
import sys
import time

from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation


def main():
    L = int(sys.argv[1]) if len(sys.argv) > 1 else 128
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 60
    case = build_case({"scene": "rayleigh_plateau", "dim": 2,
                       "resolution": {"L_over_h": L, "h_over_dr": 2.0},
                       "flow": {"epsilon": 0.5, "sound_speed_l": 33.8}})
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    sim.forces()
    for _ in range(5):
        dt, _ = sim.global_dt()
        sim.advance(dt)
    b0 = sim.n_builds
    t0 = time.perf_counter()
    for _ in range(steps):
        dt, _ = sim.global_dt()
        sim.advance(dt)
    w = (time.perf_counter() - t0) / steps
    print(f"{1e3 * w:.2f} ms/step, {sim.n_global / w:.3g} particle-steps/s, builds {sim.n_builds - b0}")


if __name__ == "__main__":
    main()
