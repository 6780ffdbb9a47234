"""Where one step's time goes: per stage, neighbour build, halo, update.

    python benchmarks/profile_step.py [--case 2d_L128] [--steps 40]
    python benchmarks/profile_step.py --checkpoint runs/X/checkpoints/ckpt_N.h5 --steps 200
    mpirun -n 2 python benchmarks/profile_step.py --case 2d_L128
    NUMBA_NUM_THREADS=2 python benchmarks/profile_step.py --threads 2 --json

Wraps the pair loops, the neighbour-list build (and its serial binning), the
rebuild/refresh of the decomposition and the integrator pieces with timers
(the code itself is not changed), runs the benchmark case of throughput.py
or continues a developed flow from a checkpoint, and prints milliseconds per
step for each piece on each rank (max over ranks for the total), plus how
often the Verlet list was rebuilt. ``--json`` prints one JSON line instead,
for benchmarks/threads.py.
"""
import argparse
import collections
import json
import time

import numba
from mpi4py import MPI
from throughput import CASES, load

import parsph.kernels.cells as cells
import parsph.simulation as simulation

STAGES = ("_density", "_colour", "_normals", "_accel", "_transfer", "_remove_net_csf_force",
          # the two-size loops (kernels/multires.py) and a relaxation's rows
          "_density_mr", "_colour_mr", "_normals_mr", "_accel_mr", "_csf_mr", "_relaxation_rows")


class Timers:
    """Seconds per named piece, accumulated into ``self.now`` (a dict the caller may swap)."""

    def __init__(self):
        self.now = collections.defaultdict(float)

    def wrap(self, name, fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            out = fn(*a, **k)
            self.now[name] += time.perf_counter() - t0
            return out
        return wrapper

    def instrument(self, sim):
        """Wrap the pieces of ``sim`` (and the module functions it calls)."""
        pipe = sim.pipeline
        for name in STAGES:
            if hasattr(pipe, name):
                setattr(pipe, name, self.wrap(name.strip("_"), getattr(pipe, name)))
        sim.slabs.rebuild = self.wrap("rebuild (wrap, migrate, sort, ghosts)", sim.slabs.rebuild)
        sim.slabs.refresh = self.wrap("ghost refresh", sim.slabs.refresh)
        simulation.build_neighbour_list = self.wrap("neighbour list", simulation.build_neighbour_list)
        simulation.build_neighbour_list_multires = self.wrap(
            "neighbour list", simulation.build_neighbour_list_multires)
        if sim.refinement is not None:
            # splits, merges and the relaxation of the new particles (its force
            # evaluations are counted in the stages as well)
            sim._refine = self.wrap("  of which refinement (splits, merges, relaxation)", sim._refine)
        cells.bin_particles = self.wrap("  of which binning (serial)", cells.bin_particles)
        simulation.kick = self.wrap("kick+drift", simulation.kick)
        simulation.drift = self.wrap("kick+drift", simulation.drift)
        sim.global_dt = self.wrap("global dt", sim.global_dt)


def run_steps(sim, steps):
    """Wall seconds per step over ``steps`` steps (all ranks, max) and the builds made."""
    comm = sim.slabs.comm
    builds0 = sim.n_builds
    comm.Barrier()
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.advance(sim.global_dt()[0])
    comm.Barrier()
    return (time.perf_counter() - t0) / steps, sim.n_builds - builds0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="2d_L128")
    ap.add_argument("--checkpoint", help="continue a developed flow from this checkpoint")
    ap.add_argument("--steps", type=int, default=0, help="default: the case's bench steps x 3")
    ap.add_argument("--warmup", type=int, default=3)
    ap.add_argument("--epsilon", type=float, default=0.5)
    ap.add_argument("--threads", type=int, default=0, help="Numba threads (default: all)")
    ap.add_argument("--json", action="store_true", help="one JSON line on rank 0")
    args = ap.parse_args()
    comm = MPI.COMM_WORLD
    if args.threads:
        numba.set_num_threads(args.threads)
    sim = load(comm, args.case, args.checkpoint, args.epsilon)
    sim.forces()
    for _ in range(args.warmup):
        sim.advance(sim.global_dt()[0])
    timers = Timers()
    timers.instrument(sim)
    steps = args.steps or 3 * CASES[args.case]["steps"]
    wall, builds = run_steps(sim, steps)
    pieces = {k: v / steps for k, v in timers.now.items()}
    every = comm.gather(pieces, root=0)
    if comm.Get_rank() != 0:
        return
    if args.json:
        print(json.dumps({"particles": sim.n_global, "ranks": comm.Get_size(),
                          "threads": numba.get_num_threads(), "steps": steps, "builds": builds,
                          "seconds_per_step": wall, "pieces": pieces}))
        return
    print(f"{args.checkpoint or args.case}: {sim.n_global} particles, {comm.Get_size()} rank(s) x "
          f"{numba.get_num_threads()} thread(s), {steps} steps, {builds} neighbour builds")
    # one column per rank: a piece that differs between ranks makes the others
    # wait at the next halo refresh or reduction (counted there)
    accounted = [0.0] * len(every)
    print(f"  {'ms/step, rank':38s}" + "".join(f"{r:>9d}" for r in range(len(every))))
    for k, _ in sorted(pieces.items(), key=lambda kv: -kv[1]):
        vals = [e.get(k, 0.0) for e in every]
        print(f"  {k:38s}" + "".join(f"{1e3 * v:9.3f}" for v in vals))
        for r, v in enumerate(vals):
            accounted[r] += 0.0 if k.startswith("  of which") else v
    print(f"  {'other':38s}" + "".join(f"{1e3 * (wall - a):9.3f}" for a in accounted))
    print(f"  {'total':38s} {1e3 * wall:8.3f} ms/step  "
          f"({sim.n_global / wall:.3g} particle-steps/s)")


if __name__ == "__main__":
    main()
