"""Where one step's time goes: per stage, neighbour build, halo, update.

    python benchmarks/profile_step.py [--case 2d_L128] [--steps 40]
    mpirun -n 2 python benchmarks/profile_step.py --case 2d_L128

Wraps the pair loops, the neighbour-list build, the rebuild/refresh of the
decomposition and the integrator pieces with timers (the code itself is not
changed), runs the benchmark case of throughput.py and prints milliseconds
per step for each piece (rank 0's times; max over ranks for the total),
plus how often the Verlet list was rebuilt.
"""
import argparse
import collections
import time

from mpi4py import MPI
from throughput import CASES

import parsph.simulation as simulation
from parsph.case import build_case
from parsph.decomposition.slabs import Slabs

T = collections.defaultdict(float)


def timed(name, fn):
    def wrapper(*a, **k):
        t0 = time.perf_counter()
        out = fn(*a, **k)
        T[name] += time.perf_counter() - t0
        return out
    return wrapper


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="2d_L128")
    ap.add_argument("--steps", type=int, default=0, help="default: the case's bench steps x 3")
    ap.add_argument("--epsilon", type=float, default=0.5)
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    spec = CASES[args.case]
    case = build_case({"scene": "rayleigh_plateau", "dim": spec["dim"],
                       "resolution": spec["resolution"], "flow": {"epsilon": args.epsilon}})
    slabs = Slabs(comm, case)
    sim = simulation.Simulation(case, slabs)
    sim.forces()
    for _ in range(3):
        sim.advance(sim.global_dt()[0])
    pipe = sim.pipeline
    for name in ("_density", "_colour", "_normals", "_accel",
                 "_remove_net_csf_force"):
        if hasattr(pipe, name):
            setattr(pipe, name, timed(name.strip("_"), getattr(pipe, name)))
    slabs.rebuild = timed("rebuild (wrap, migrate, ghosts)", slabs.rebuild)
    slabs.refresh = timed("ghost refresh", slabs.refresh)
    simulation.build_neighbour_list = timed("neighbour list", simulation.build_neighbour_list)
    simulation.kick = timed("kick+drift", simulation.kick)
    simulation.drift = timed("kick+drift", simulation.drift)
    sim.global_dt = timed("global dt", sim.global_dt)
    steps = args.steps or 3 * spec["steps"]
    builds0 = sim.n_builds
    comm.Barrier()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.advance(sim.global_dt()[0])
    comm.Barrier()
    wall = (time.perf_counter() - t0) / steps
    if comm.Get_rank() == 0:
        import numba
        print(f"{args.case}: {sim.n_global} particles, {comm.Get_size()} rank(s) x "
              f"{numba.get_num_threads()} thread(s), {steps} steps, "
              f"{sim.n_builds - builds0} neighbour builds")
        accounted = 0.0
        for k, v in sorted(T.items(), key=lambda kv: -kv[1]):
            print(f"  {k:34s} {1e3 * v / steps:8.3f} ms/step")
            accounted += v / steps
        print(f"  {'other':34s} {1e3 * (wall - accounted):8.3f} ms/step")
        print(f"  {'total':34s} {1e3 * wall:8.3f} ms/step  "
              f"({sim.n_global / wall:.3g} particle-steps/s)")


if __name__ == "__main__":
    main()
