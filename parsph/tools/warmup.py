"""Compile a case's Numba kernels once, before many ranks start.

Numba caches compiled kernels on disk (``NUMBA_CACHE_DIR``), but ranks that
start together on an empty cache all compile and may race on the cache's
index (numba issues 4807, 10434). :func:`compile_kernels` runs one force
evaluation and one step of a small copy of the case (the same scene,
dimension and physics flags, so the same kernel specialisations and argument
types) in one process; afterwards every rank loads the kernels from the
cache. ``python -m parsph compile CASE.yaml`` does it from the command line
(the Slurm templates run it before ``srun``), and a multi-rank run does it on
rank 0 while the others wait.
"""
import copy
import time

from ..case import CaseError, build_case

# resolutions tried for the small copy, smallest first
SMALL = (16, 24, 32, 48, 64)
# force evaluations of a two-size start's settle in the warm-up: enough to compile
# its path, not the run's settle (up to SETTLE_MAX_ITERATIONS, minutes in 3D)
WARMUP_SETTLE = 2


def small_copy(case):
    """The smallest valid copy of ``case`` (same scene, dim and flags)."""
    for n in SMALL:
        if n >= case.resolution.L_over_h:
            break
        raw = copy.deepcopy(case.raw)
        raw["resolution"]["L_over_h"] = n
        raw["time"]["max_steps"] = 1
        try:
            return build_case(raw)
        except CaseError:
            continue
    return case


def warm_simulation(case):
    """One force evaluation and one step of :func:`small_copy` on one process (a
    two-size start settles for WARMUP_SETTLE evaluations); the simulation."""
    from ..decomposition.slabs import Slabs
    from ..simulation import Simulation

    small = small_copy(case)
    sim = Simulation(small, Slabs.serial(small), settle_iterations=WARMUP_SETTLE, settle_progress=None)
    sim.forces()
    # no per-step check: a failing check is for the run to report, on every rank
    dt, _ = sim.global_dt(check=False)
    sim.advance(dt)
    return sim


def compile_kernels(case):
    """:func:`warm_simulation`; seconds taken."""
    t0 = time.perf_counter()
    warm_simulation(case)
    return time.perf_counter() - t0
