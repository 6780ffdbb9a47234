"""The band following the interface (``resolution.fine_zone: interface``) from
one checkpoint of a two-size run, variants one after the other in one
invocation, one process:

    NUMBA_NUM_THREADS=1 python benchmarks/band_schedule.py CHECKPOINT [steps] [VARIANTS]

VARIANTS (comma-separated, default all): ``shipped``; ``travel``, the schedule
by the list's travel (the two largest displacements of all, the relaxations'
moves counted) instead of the coarse particles' approach to the interface;
``usual-skin``, the relaxations' lists at the usual skin instead of
``simulation.RELAX_SKIN_OVER_H``; ``bar-all``, a relaxation until every
particle it moves is within half the density target, instead of within it or,
where larger, within the largest error of the particles it does not move.
Each continues ``steps`` (default 150) steps after three warm-up steps and
prints its wall, neighbour builds, relaxation evaluations, splits and the
coarse particles found inside an interface particle's support
(docs/method.md, "Refinement that follows the interface").
"""
import sys
import time

from mpi4py import MPI
from throughput import load

VARIANTS = ("shipped", "travel", "usual-skin", "bar-all")


def run(path, steps, variant):
    sim = load(MPI.COMM_SELF, None, path)
    if variant == "travel":     # the list's travel at every build, a relaxation's too
        sim._coarse_interface_approach = lambda interface: sim.travel
    elif variant == "usual-skin":
        sim.relax_skin = sim.skin
    elif variant == "bar-all":
        sim.relax_flow_bar = False
    sim.forces()
    for _ in range(3):
        sim.advance(sim.global_dt()[0])
    r = sim.refinement
    builds, evals, split, t0 = sim.n_builds, sim.relax_evaluations, r.n_split, time.perf_counter()
    for _ in range(steps):
        sim.advance(sim.global_dt()[0])
    wall = time.perf_counter() - t0
    print(f"{variant:>10}: {steps} steps in {wall:.1f} s, {sim.n_builds - builds} builds, "
          f"{sim.relax_evaluations - evals} relaxation evaluations, {r.n_split - split} splits, "
          f"coarse inside the support {r.n_breach} (t+ {sim.t_plus:.4f})", flush=True)


def main():
    path = sys.argv[1]
    steps = int(sys.argv[2]) if len(sys.argv) > 2 else 150
    variants = sys.argv[3].split(",") if len(sys.argv) > 3 else VARIANTS
    for variant in variants:
        if variant not in VARIANTS:
            raise SystemExit(f"variant {variant!r}: one of {', '.join(VARIANTS)}")
        run(path, steps, variant)


if __name__ == "__main__":
    main()
