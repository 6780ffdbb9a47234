"""How far from rest a split's children start, and what their relaxation costs
(``resolution.fine_zone: interface``; docs/method.md, "Refinement that follows
the interface", "Children start at a larger h"):

    NUMBA_NUM_THREADS=1 python benchmarks/split_start.py [t_plus] [VARIANTS] [--3d]
    python benchmarks/split_start.py --ideal

The 2D column at L/h 32 with the band following the interface (0.15) (``--3d``:
the 3D column of cases/rp3d_L32.yaml at L/h 24, band 0.17, the smallest the
coarse support allows), from its settled start to ``t_plus`` (default 0.4),
one process, each variant after the other in one invocation. For every
relaxation it records the density errors the new particles and their
neighbours start with and the evaluations it takes; it prints the medians
over the run, its wall and the gas's largest error. VARIANTS (comma-separated,
default ``shipped``): ``shipped``; ``child-h-S``, the children starting at S
times the fine h (1: the fine h at once; shipped: ``adaptive.CHILD_H_START``),
shrinking to it over ``adaptive.CHILD_H_STEPS`` steps; ``spread-S``, the
children on the fine sites of their cell spread S times further from the
parent; ``damping-D``, the relaxation's damping D instead of 0.9; ``dt-F``,
the relaxation's time step F times its stable one; ``bar-all``, the
relaxation until every particle it moves (the new ones and their neighbours)
is within half the density target, instead of within it or, where larger,
within the largest error of the particles it does not move (phase by phase).

``--ideal``: the pair-kernel density (eq. 2.11 at h_ab) of a child on a
perfect lattice, 2D (h/dr 2) and 3D (h/dr 1.5): its k^D siblings in a sea of
coarse particles at spreads 1, 1.2, 1.4, and at the fine sites with the
children's h between the fine and the parent's (their mass and reference volume
m / rho0 kept), with the coarse neighbour of the children, against the uniform
lattice's own sum.
"""
import itertools
import sys
import time

import numpy as np
from mpi4py import MPI

import parsph.adaptive as adaptive
import parsph.physics.refinement as refinement
from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.kernels.wendland import normalisation, unit_kernel
from parsph.simulation import RELAX_ITERATIONS, Simulation

COLUMN = {"scene": "rayleigh_plateau", "dim": 2,
          "resolution": {"L_over_h": 32, "h_over_dr": 2.0, "coarse_factor": 2,
                         "fine_zone": "interface", "fine_radius": 0.15},
          "flow": {"We": 1.4, "Re": 18, "density_ratio": 1000, "viscosity_ratio": 100,
                   "epsilon": 0.0},
          "rayleigh_plateau": {"r0": 0.1, "u0": 1.0}}


COLUMN_3D = {**COLUMN, "dim": 3,
             "resolution": {**COLUMN["resolution"], "L_over_h": 24, "h_over_dr": 1.5,
                            "fine_radius": 0.17},
             "flow": {**COLUMN["flow"], "epsilon": 0.1}}


def kernel(r, h, dim):
    return normalisation(dim, h) * np.vectorize(unit_kernel)(r / h)


def ideal():
    """The pair-kernel densities of a perfect split, relative to the uniform sum."""
    k = 2
    for dim, h_over_dr in ((2, 2.0), (3, 1.5)):
        h_f, m = h_over_dr, 1.0
        h_c, m_c = k * h_f, k ** dim * m
        g = np.arange(-8, 9)
        sites = np.stack([a.ravel() for a in np.meshgrid(*([g] * dim), indexing="ij")], 1).astype(float)
        fine = sites + 0.5
        uniform = (m * kernel(np.linalg.norm(fine - 0.5, axis=1), h_f, dim)).sum()
        coarse = sites * k
        sea = coarse[np.any(coarse != 0, axis=1)]          # the parent's site emptied
        unit = np.array(list(itertools.product([-0.5, 0.5], repeat=dim)))
        for spread in (1.0, 1.2, 1.4):
            kids = unit * spread
            a = kids[-1]
            rho = ((m * kernel(np.linalg.norm(kids - a, axis=1), h_f, dim)).sum()
                   + (m_c * kernel(np.linalg.norm(sea - a, axis=1), 0.5 * (h_f + h_c), dim)).sum())
            print(f"{dim}D, spread {spread}: a child in a sea of coarse particles "
                  f"{100 * (rho / uniform - 1):+.2f} % off rho0")
        nb = np.zeros(dim)
        nb[0] = k
        for scale in (1.0, 1.25, 1.5, 1.75, 2.0):
            h_k = scale * h_f        # the children's h; the reference volume m / rho0 kept
            a = unit[-1]
            rho = ((m * kernel(np.linalg.norm(unit - a, axis=1), h_k, dim)).sum()
                   + (m_c * kernel(np.linalg.norm(sea - a, axis=1), 0.5 * (h_k + h_c), dim)).sum())
            rho_nb = ((m_c * kernel(np.linalg.norm(sea[np.any(sea != nb, axis=1)] - nb, axis=1),
                                    h_c, dim)).sum()
                      + m_c * kernel(0.0, h_c, dim)
                      + (m * kernel(np.linalg.norm(unit - nb, axis=1), 0.5 * (h_k + h_c), dim)).sum())
            print(f"{dim}D, the children at {scale} h_f: a child {100 * (rho / uniform - 1):+.2f} %, "
                  f"their coarse neighbour {100 * (rho_nb / uniform - 1):+.2f} % off rho0")


def run(t_plus, variant, raw=COLUMN):
    name, _, value = variant.rpartition("-") if variant.startswith("child-h") else variant.partition("-")
    value = float(value) if value and name != "bar" else None
    split, relax, global_dt = refinement.split, Simulation._relax, Simulation.global_dt
    dim = raw["dim"]
    child_h = adaptive.CHILD_H_START[dim]
    if name == "child-h":
        adaptive.CHILD_H_START[dim] = value       # the dict simulation.py shares
    elif name == "spread":
        adaptive.split = lambda x, v, m, dim, k, dr: split(x, v, m, dim, k, dr * value)
    elif name == "damping":
        def _relax(self, moving, max_iterations, tol=None, damping=0.9, **kw):
            if max_iterations == RELAX_ITERATIONS:      # the new particles' relaxation only
                damping = value
            return relax(self, moving, max_iterations, tol, damping, **kw)
        Simulation._relax = _relax
    elif name == "dt":
        def _dt(self, check=True, rows=None):
            dt, limit = global_dt(self, check, rows)
            return (dt * value if not check and rows is not None else dt), limit
        Simulation.global_dt = _dt
    elif variant not in ("shipped", "bar-all"):
        raise SystemExit(f"variant {variant!r}: shipped, child-h-S, spread-S, damping-D, dt-F "
                         "or bar-all")
    try:
        case = build_case(raw)
        sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
        sim.relax_flow_bar = variant != "bar-all"
        sim.settle_size_boundaries(progress=None)
        sim.forces()
        starts, evaluations = [], []
        relax_new = sim._relax_new_particles

        def recorded():
            p, n = sim.parts, sim.parts.n_owned
            new = np.isin(p.id[:n], sim.relax_new)
            beside = sim._beside(sim.relax_new) & ~new
            e = p.rho[:n] / sim.pipeline.rho0[p.phase[:n]] - 1.0
            starts.append((e[new].min(), e[new].max(), e[beside].min(), e[beside].max()))
            relax_new()
            evaluations.append(sim.last_relax[0] + 1)
        sim._relax_new_particles = recorded
        gas, t0 = 0.0, time.perf_counter()
        while sim.t_plus < t_plus:
            sim.advance(sim.global_dt()[0])
            p, n = sim.parts, sim.parts.n_owned
            gas_rows = p.phase[:n] == 0
            gas = max(gas, float(np.abs(p.rho[:n][gas_rows] / sim.pipeline.rho0[0] - 1).max()))
        wall = time.perf_counter() - t0
    finally:
        adaptive.split, Simulation._relax, Simulation.global_dt = split, relax, global_dt
        adaptive.CHILD_H_START[dim] = child_h
    s = 100 * np.median(np.array(starts), axis=0) if starts else np.zeros(4)
    print(f"{variant:>12}: {sim.step} steps in {wall:.0f} s, {sim.refinement.n_split} splits, "
          f"{len(evaluations)} relaxations, {sum(evaluations)} evaluations "
          f"({np.mean(evaluations):.1f} each); new particles start {s[0]:+.1f} to {s[1]:+.1f} %, "
          f"their neighbours {s[2]:+.1f} to {s[3]:+.1f} % (medians); "
          f"the gas's largest error {100 * gas:.2f} %",
          flush=True)


def main():
    if "--ideal" in sys.argv:
        ideal()
        return
    args = [a for a in sys.argv[1:] if a != "--3d"]
    raw = COLUMN_3D if "--3d" in sys.argv else COLUMN
    t_plus = float(args[0]) if args else 0.4
    for variant in (args[1].split(",") if len(args) > 1 else ["shipped"]):
        run(t_plus, variant, raw)


if __name__ == "__main__":
    main()
