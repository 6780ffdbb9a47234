"""One neighbour-list build on a developed flow's particles, timed.

    python benchmarks/neighbour_build.py --checkpoint FILE [--case 3d_L32] [--repeat 10] [--threads 1]

Loads the checkpoint (as ``profile_step.py`` does), makes one force evaluation,
then times the list build the run makes (``build_neighbour_list``, or with two
sizes ``build_neighbour_list_multires`` to h_a + h_b + skin) on the owned and
ghost particles of rank 0 ``--repeat`` times after one warm-up, and prints the
median milliseconds per build and the list entries per particle. The lists do not depend on
the code's version (they are the candidates within 2h + skin in global-id
order), so two commits can be compared on the same checkpoint with
``benchmarks/commits.py`` or by running this script in both trees.
"""
import argparse
import statistics
import time

import numba
from mpi4py import MPI
from throughput import load

from parsph.kernels.cells import build_neighbour_list, build_neighbour_list_multires


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--case", default="2d_L128")
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--epsilon", type=float, default=0.5)
    args = ap.parse_args()
    numba.set_num_threads(args.threads)
    sim = load(MPI.COMM_WORLD, args.case, args.checkpoint, args.epsilon)
    sim.forces()
    p = sim.parts
    lo, length, periodic = sim.slabs.search_box()
    if sim.pipeline.multires:
        h, _ = sim.pipeline.sizes(p)

        def build():
            return build_neighbour_list_multires(p.x, h, p.n_owned, lo, length, periodic, ids=p.id,
                                                 skin=sim.skin, reach="pair")
    else:
        def build():
            return build_neighbour_list(p.x, p.n_owned, lo, length, periodic,
                                        sim.support + sim.skin, ids=p.id)
    offsets, _ = build()
    times = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        build()
        times.append(time.perf_counter() - t0)
    print(f"{args.checkpoint}: {p.n_owned} owned + {len(p.x) - p.n_owned} ghost particles, "
          f"{offsets[-1] / p.n_owned:.1f} entries per particle, {args.threads} thread(s): "
          f"{1e3 * statistics.median(times):.1f} ms per build (median of {args.repeat})")


if __name__ == "__main__":
    main()
