"""The Verlet skin against the cost of a step, in a developed flow.

    mpirun -n 2 python benchmarks/skin.py --checkpoint runs/X/checkpoints/ckpt_N.h5
        [--skins 0.1 0.15 0.2 0.3] [--steps 400] [--rounds 2] [--threads 1]

Continues the flow of the checkpoint for ``--steps`` steps at each skin (in
units of h), the skins alternating within each round so that a noisy machine
affects them alike, and prints per skin the median milliseconds per step over
the rounds, the neighbour builds, the candidate pairs per particle (what the
build and the density pass visit) and the speed-up against the case's skin.

The skin only decides which steps rebuild the lists: every pair within the
support 2h is in the list at every step whatever the skin, and the candidates
beyond it add exact zeros, so the flow agrees between skins at round-off (the
periodic wraps and slab migrations happen at the rebuilds). Figures go to the
dated record in benchmarks/runs/.
"""
import argparse
import statistics
import time

import numba
from mpi4py import MPI
from throughput import load

import parsph.case

SKIN_OVER_H = parsph.case.SKIN_OVER_H


def timed(comm, ckpt, skin_over_h, steps, warmup=3):
    """(seconds per step, builds, candidate pairs per particle) over ``steps``
    steps continued from ``ckpt`` at the given skin.

    The skin is set where the case derives it, so the halo (2h + skin, the
    ghosts) follows it as it would in a run."""
    parsph.case.SKIN_OVER_H = skin_over_h
    try:
        sim = load(comm, ckpt=ckpt)
    finally:
        parsph.case.SKIN_OVER_H = SKIN_OVER_H
    assert abs(sim.skin - skin_over_h * sim.case.derived.h) < 1e-12 * sim.case.derived.h
    sim.forces()
    for _ in range(warmup):
        sim.advance(sim.global_dt()[0])
    builds0 = sim.n_builds
    comm.Barrier()
    t0 = time.perf_counter()
    pairs = 0
    for _ in range(steps):
        sim.advance(sim.global_dt()[0])
        pairs += sim.n_pairs
    comm.Barrier()
    wall = (time.perf_counter() - t0) / steps
    cand = sim.slabs.total(pairs) / steps / sim.n_global
    return wall, sim.n_builds - builds0, cand


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", required=True, help="a developed flow to continue")
    ap.add_argument("--skins", type=float, nargs="+", default=[0.1, 0.15, 0.2, 0.3],
                    help="skins in units of h")
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="Numba threads per rank")
    a = ap.parse_args()
    comm = MPI.COMM_WORLD
    numba.set_num_threads(a.threads)
    rows = {s: [] for s in a.skins}
    for _ in range(a.rounds):
        for s in a.skins:
            rows[s].append(timed(comm, a.checkpoint, s, a.steps))
    if comm.Get_rank() != 0:
        return
    base = SKIN_OVER_H if SKIN_OVER_H in rows else a.skins[-1]
    med = {s: statistics.median(r[0] for r in rows[s]) for s in a.skins}
    print(f"{a.checkpoint}: {comm.Get_size()} rank(s) x {a.threads} thread(s), {a.steps} steps, "
          f"{a.rounds} round(s); speed-up against skin {base:g} h")
    record = []
    for s in a.skins:
        builds = rows[s][0][1]
        cand = rows[s][0][2]
        print(f"  skin {s:5.3f} h: {1e3 * med[s]:8.2f} ms/step  {builds:4d} builds  "
              f"{cand:6.1f} candidates/particle  {med[base] / med[s]:.3f}x")
        record.append({"skin_over_h": s, "ms_per_step": [1e3 * r[0] for r in rows[s]],
                       "median_ms_per_step": 1e3 * med[s], "builds": builds,
                       "candidates_per_particle": cand})
    from _out import write_record

    path = write_record(f"skin {a.checkpoint}", {"ranks": comm.Get_size(), "threads": a.threads,
                                                  "steps": a.steps, "rounds": a.rounds, "rows": record})
    print(f"recorded in {path}")


if __name__ == "__main__":
    main()
