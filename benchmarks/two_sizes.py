"""Cost of a step with two sizes against one size, back to back in one invocation.

    NUMBA_NUM_THREADS=1 python benchmarks/two_sizes.py [L_over_h] [steps] [rounds] [dim]

The paper case (cases/rp2d_L64.yaml's flow; dim 3: cases/rp3d_L32.yaml's, h/dr
1.5625, with epsilon 0.5, the 3D cases' value when docs/performance.md's
figures were taken) at finest L/h, one process: one size, and two sizes
(resolution.coarse_factor 2 outside the band |y - L/2| <= fine_radius 0.25).
Each round times ``steps`` steps of each after 5 warm-up steps, alternating,
and prints ms per step, particles and particle-steps per second; the last
lines give the medians and their ratios (wall per step, and per particle-step).
"""
import statistics
import sys
import time

from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation

TWO = {"coarse_factor": 2, "fine_zone": "cylinder", "fine_radius": 0.25}


def time_steps(L, steps, two, dim=2):
    res = {"L_over_h": L, "h_over_dr": 2.0 if dim == 2 else 1.5625, **(TWO if two else {})}
    case = build_case({"scene": "rayleigh_plateau", "dim": dim, "resolution": res,
                       "flow": {"We": 1.4, "Re": 18, "density_ratio": 1000, "viscosity_ratio": 100,
                                "epsilon": 0.0 if dim == 2 else 0.5}})
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    sim.forces()
    for _ in range(5):
        sim.advance(sim.global_dt()[0])
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.advance(sim.global_dt()[0])
    w = (time.perf_counter() - t0) / steps
    return w, sim.n_global


def main():
    L = int(sys.argv[1]) if len(sys.argv) > 1 else 64
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 200
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    dim = int(sys.argv[4]) if len(sys.argv) > 4 else 2
    got = {False: [], True: []}
    n = {}
    for r in range(rounds):
        for two in (False, True):
            w, n[two] = time_steps(L, steps, two, dim)
            got[two].append(w)
            print(f"round {r + 1} {'two sizes' if two else 'one size '}: {1e3 * w:.2f} ms/step, "
                  f"{n[two]} particles, {n[two] / w:.3g} particle-steps/s", flush=True)
    m1, m2 = statistics.median(got[False]), statistics.median(got[True])
    print(f"median: one size {1e3 * m1:.2f} ms/step ({n[False]} particles), two sizes "
          f"{1e3 * m2:.2f} ms/step ({n[True]} particles)")
    print(f"two sizes / one size: wall per step {m2 / m1:.3f}, per particle-step "
          f"{(m2 / n[True]) / (m1 / n[False]):.3f}")


if __name__ == "__main__":
    main()
