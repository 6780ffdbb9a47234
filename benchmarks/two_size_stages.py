"""The two-size loops against their references on one developed list, 1 process.

    NUMBA_NUM_THREADS=1 python benchmarks/two_size_stages.py --checkpoint RUN_DIR/checkpoints/ckpt_N.h5
        [--rounds 7]

Continues the checkpoint's flow for one force evaluation, keeps the arguments
of its stage-1 (and, with two sizes, acceleration) calls, and times, alternating
within each round, the medians over ``--rounds``:

* a one-size run: the two-size stage 1 (:func:`parsph.kernels.multires.make_density_multires`,
  every row one size) against the one-size stage 1 (:func:`parsph.kernels.pairloops.make_density`)
  on the same list, and checks that theta is the same to the bit;
* a two-size run: stage 1 and the accelerations with the rows beside the other size on
  the scratch rows (what the solver runs) against ``scalar_rows=True`` (one pair at a
  time, the tests' reference), and checks that their fields are the same to the bit.
"""
import argparse
import statistics
import time

import numpy as np
from mpi4py import MPI
from throughput import load

from parsph.kernels import multires


def _capture(pipe, name):
    """Wrap ``pipe.<name>`` so that its last call's arguments are kept."""
    calls, fn = {}, getattr(pipe, name)

    def kept(*args):
        calls["args"] = args
        return fn(*args)
    setattr(pipe, name, kept)
    return fn, calls


def _time(fns, rounds):
    """Median seconds of each (label, function, args) over the rounds, alternating."""
    for _, fn, args in fns:
        fn(*args)
    t = {label: [] for label, _, _ in fns}
    for _ in range(rounds):
        for label, fn, args in fns:
            t0 = time.perf_counter()
            fn(*args)
            t[label].append(time.perf_counter() - t0)
    return {label: statistics.median(v) for label, v in t.items()}


def one_size(sim, rounds):
    pipe = sim.pipeline
    fn, calls = _capture(pipe, "_density")
    sim.forces()
    (x, phase, n, off, nbr, longest, length, periodic, inv_h, c_norm, mass, rho0, b, gamma, p_back,
     theta, volume, rho, p, it2, pt2, sup, nsup) = calls["args"]
    h = np.full(len(x), 1.0 / inv_h)
    ls = multires.ListState(h, phase, n, off, nbr)
    two = multires.make_density_multires(sim.case.dim, pair_density=True)
    theta_two = theta.copy()
    args_two = (x, h, np.ones(len(x)), mass[phase], phase, ls.mixed, ls.rows, off, nbr, ls.longest,
                length, periodic,
                rho0, b, gamma, p_back, theta_two, volume.copy(), rho.copy(), p.copy(), it2.copy(),
                pt2.copy(), ls.support_nbr, ls.n_support_nbr)
    t = _time([("one-size stage 1", fn, calls["args"]), ("two-size stage 1", two, args_two)], rounds)
    same = np.array_equal(theta_two[:n], theta[:n])
    print(f"{n} particles, {int(off[n])} candidates: one-size stage 1 {1e3 * t['one-size stage 1']:.1f} ms, "
          f"two-size {1e3 * t['two-size stage 1']:.1f} ms "
          f"({t['two-size stage 1'] / t['one-size stage 1']:.2f}x); theta the same to the bit: {same}")


def two_sizes(sim, rounds):
    pipe, dim = sim.pipeline, sim.case.dim
    dens, dcalls = _capture(pipe, "_density_mr")
    acc, acalls = _capture(pipe, "_accel_mr")
    sim.forces()
    # stages.Pipeline's factories with its flags, and their scalar-row references
    scalar_d = multires.make_density_multires(dim, pair_density=True, scalar_rows=True)
    scalar_a = multires.make_accelerations_multires(dim, pipe.viscous, pipe.interface, pipe.transport,
                                                    tv_at_boundary=True, scalar_rows=True)
    args_d = [a.copy() if isinstance(a, np.ndarray) else a for a in dcalls["args"]]
    args_a = [a.copy() if isinstance(a, np.ndarray) else a for a in acalls["args"]]
    t = _time([("stage 1", dens, dcalls["args"]), ("stage 1, scalar rows", scalar_d, args_d),
               ("accelerations", acc, acalls["args"]),
               ("accelerations, scalar rows", scalar_a, args_a)], rounds)
    same = all(np.array_equal(a, b) for a, b in zip([*dcalls["args"], *acalls["args"]], args_d + args_a)
               if isinstance(a, np.ndarray))
    ls = pipe._state
    print(f"{sim.parts.n_owned} particles, {int(ls.mixed.sum())} rows beside the other size: "
          + ", ".join(f"{k} {1e3 * v:.1f} ms" for k, v in t.items())
          + f"; every field the same to the bit: {same}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--rounds", type=int, default=7)
    a = ap.parse_args()
    sim = load(MPI.COMM_SELF, None, a.checkpoint)
    (two_sizes if sim.pipeline.multires else one_size)(sim, a.rounds)


if __name__ == "__main__":
    main()
