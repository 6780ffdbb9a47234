"""Set-up shared by the tests: a simulation in-process on COMM_SELF, the environment for mpirun."""
import math
import os

import numpy as np
from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import Simulation


def fits(L_over_h, even=False):
    """The smallest resolution >= L_over_h that COMM_WORLD's size fits (slabs at
    least one halo, 2.3 h, wide), so the MPI tests run on any rank count
    (make test-scale)."""
    n = max(L_over_h, math.ceil(2.3 * MPI.COMM_WORLD.Get_size() * 1.001))
    return n + (n % 2) if even else n


def make_sim(raw):
    case = build_case(raw)
    return case, Simulation(case, Slabs(MPI.COMM_SELF, case))


# what mpirun needs here: root allowed, one Numba thread per rank (ranks share 2 cores)
MPI_ENV = {**os.environ, "OMPI_ALLOW_RUN_AS_ROOT": "1", "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
           "NUMBA_NUM_THREADS": "1"}


# A moving 2D drop with the band of fine particles following its interface
# (resolution.fine_zone: interface): the start's band is 0.25 wide, the run's
# first narrower (0.17: fine gas beyond it merges), then wider (coarse
# particles ahead of the drop split).
ADAPTIVE_DROP = {"scene": "drop", "dim": 2,
                 "resolution": {"L_over_h": 24, "h_over_dr": 2.0, "coarse_factor": 2,
                                "fine_zone": "interface", "fine_radius": 0.25},
                 "flow": {"sigma": 1.0, "mu_l": 0.2, "density_ratio": 1000,
                          "viscosity_ratio": 100, "epsilon": 0.0},
                 "drop": {"radius": 0.2, "velocity": [20.0, 0.0]}}


# The same in 3D at L/h 16 (the band 0.25 is the smallest the coarse support
# allows): 20 steps narrowed to 0.1 (fine gas merges), then 30 widened (coarse
# particles split; the merges' relaxation builds a wide list, so the next build
# falls some 25 steps later).
ADAPTIVE_DROP_3D = {**ADAPTIVE_DROP, "dim": 3,
                    "resolution": {**ADAPTIVE_DROP["resolution"], "L_over_h": 16, "h_over_dr": 1.5},
                    "drop": {"radius": 0.2, "velocity": [20.0, 0.0, 0.0]}}
ADAPTIVE_DROP_3D_RUN = {"raw": ADAPTIVE_DROP_3D, "narrow": 0.1, "narrow_steps": 20, "wide_steps": 30}


def _totals(sim):
    p, n, s = sim.parts, sim.parts.n_owned, sim.slabs
    m = sim.pipeline.particle_mass(p.phase[:n], p.level[:n])
    size = sim.case.derived.coarse_factor ** sim.case.dim
    fine_eq = [int(((p.phase[:n] == ph) * np.where(p.level[:n] == 0, 1, size)).sum()) for ph in (0, 1)]
    vol = [float((m[p.phase[:n] == ph] / sim.pipeline.rho0[ph]).sum()) for ph in (0, 1)]
    mom = (m[:, None] * p.v[:n]).sum(axis=0)
    sums = s.sum(np.concatenate([[m.sum()], vol, mom, [(m[:, None] * np.abs(p.v[:n])).sum()]]))
    ids = np.concatenate([g.ravel() for g in s.allgather_objects(p.id[:n])])
    return {"mass": sums[0], "volume": sums[1:3], "momentum": sums[3:-1], "momentum_scale": sums[-1],
            "fine_equivalent": [int(s.total(c)) for c in fine_eq], "ids": np.sort(ids)}


def adaptive_drop(comm=MPI.COMM_SELF, narrow_steps=50, wide_steps=20, relax_subset=True,
                  raw=None, narrow=0.17, flow_bar=True):
    """(totals at the start, totals at the end, the Simulation) of ``raw`` (default
    ADAPTIVE_DROP) run ``narrow_steps`` with the split/merge distances of
    fine_radius ``narrow``, then ``wide_steps`` with those of a band wider than
    the start's, adapting at every neighbour build (``relax_subset``, ``flow_bar``:
    Simulation.relax_subset, Simulation.relax_flow_bar)."""
    case = build_case(ADAPTIVE_DROP if raw is None else raw)
    sim = Simulation(case, Slabs(comm, case))
    sim.relax_subset = relax_subset
    sim.relax_flow_bar = flow_bar
    r, h = sim.refinement, case.derived.h
    r.every = 0.0                   # adapt at every build
    sim.forces()                    # the scene's velocities in the forces, as run() starts
    before = _totals(sim)
    for split_within, merge_beyond, steps in ((narrow, narrow + r.dr_coarse, narrow_steps),
                                              (0.25 + 2 * h + r.dr_coarse, 1.0, wide_steps)):
        r.split_within, r.merge_beyond = split_within, merge_beyond
        for _ in range(steps):
            dt, _ = sim.global_dt()
            sim.advance(dt)
    return before, _totals(sim), sim
