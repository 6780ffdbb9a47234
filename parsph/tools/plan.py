"""``python -m parsph plan CASE.yaml --ranks N [--threads T] [--nodes K]``: size a job.

A model of one run on N slabs, from the case alone (no MPI, nothing runs):

* particles total and liquid; owned and ghost particles per rank (ghosts:
  the particles within one halo, 2h + skin, of each of the two slab faces,
  across the periodic wrap too, so they do not shrink as ranks are added);
* the rank limit floor(L / halo) and the imbalance that whole lattice planes
  along x force at N (with the nearest rank counts that split them evenly);
* halo bytes and messages per step (the ghost refreshes of :mod:`parsph.stages`
  and :mod:`parsph.simulation`: x and v, then 1/theta, 1/theta^2, p/theta^2,
  colour, n^ and the mask), and memory per rank from the arrays a particle
  carries and its neighbour lists;
* the number of steps from the time-step limits at the start (the flow's
  speed adds to the acoustic limit as it develops, so it is a lower bound);
* with two sizes, the particle-step at :data:`MULTIRES` (static zones) or
  :data:`MULTIRES_INTERFACE` (the band following the interface) times the
  one-size cost;
* wall time and node-hours from per-particle-step costs measured by
  ``make bench`` on a 2-core workstation (:data:`COST`; ``plan --measure``
  times them on the machine it runs on, :mod:`parsph.tools.calibrate`) and network latency
  and bandwidth parameters (:data:`NETWORK`); threads inside a rank follow
  Amdahl's law with the serial share of a step and the efficiency of the
  threaded pair loops measured by ``benchmarks/threads.py`` (:data:`THREADS`);
* with ``--cores C`` instead of ``--ranks``, the ranks x threads split of C
  cores that the model runs fastest (:func:`recommend`).
"""
import math

import numpy as np

from ..integrator import TimeStep
from ..particles import DTYPES, width
from ..simulation import RELAX_ITERATIONS, SETTLE_MAX_ITERATIONS
from ..stages import csf_terms

# seconds per owned-or-ghost particle-step on one core, full two-phase physics,
# from benchmarks/throughput.py on the 2-core development machine (2 ranks x 1
# thread, initial lattice: 2D L/h = 128 at 2.03e6, 3D L/h = 32 at 8.1e5
# particle-steps/s over both cores, ghosts included in the work)
COST = {2: 2 / 2.03e6, 3: 2 / 8.1e5}
# developed flows rebuild the neighbour lists more often: a whole run of the
# shipped case at the defaults (rebuilds, snapshots and checkpoints included)
# against ``plan --measure``'s lattice cost on the same host, 2 ranks x 1 thread
# (docs/performance.md, "The model against whole runs"): 0.87 for 2D L/h = 128
# to t+ 2 and 0.80 for 3D L/h = 32 to t+ 5.6 (the 0.43 measured in 3D before
# the tensile floor calmed the gas no longer holds)
DEVELOPED = {2: 0.87, 3: 0.80}
# a two-size particle-step over a one-size one (resolution.coarse_factor > 1): the
# interface band's stages run on as many particles as with one size, a larger share
# of fewer, and the pairs beside a size boundary take per-pair scales;
# benchmarks/two_sizes.py, one process, alternating (2D: finest L/h 64, band 0.25;
# 3D: finest L/h 32, cylinder 0.25), docs/performance.md
MULTIRES = {2: 1.72, 3: 2.1}
# the band following the interface (resolution.fine_zone: interface): a developed
# flow's particle-step over uniform resolution's, with its refinement, relaxations
# and extra list builds; benchmarks/profile_step.py on the two runs' checkpoints,
# 2 ranks (2D finest L/h 64 at t+ 1.3, 3D finest L/h 32 at t+ 1.3), docs/performance.md;
# the whole 3D run at the shipped form (finest L/h 32 to t+ 6.5) came to 2.7-3.0x
MULTIRES_INTERFACE = {2: 1.76, 3: 2.95}
NETWORK = {"latency_s": 2e-6, "bandwidth_Bps": 10e9}
# a step on T threads takes t1 ((1 - serial) / (T efficiency) + serial): serial is the
# share of a one-thread step outside the Numba-threaded loops (ghost path, net CSF
# force, time step, update), efficiency that of the threaded loops at 2 threads
# (benchmarks/threads.py on developed-flow checkpoints, docs/performance.md); held
# at its 2-thread value for more threads, which this machine cannot measure
THREADS = {2: {"serial": 0.058, "efficiency": 0.96}, 3: {"serial": 0.034, "efficiency": 0.96}}
# doubles per ghost per step in the refreshes (x, v: 2D; volume, inv_theta2,
# p_over_theta2, colour: 4; n^: D; the mask, sent as a double: 1); 4 refreshes
# x 2 directions; the density-weighted CSF form adds acc_st (D) in a fifth
def _ghost_bytes(dim, weighted=False):
    return 8 * (3 * dim + 5 + (dim if weighted else 0))


MESSAGES_PER_STEP = 8                # 4 refreshes x 2 directions; + 2 for the weighted form
COLLECTIVES_PER_STEP = 4
def _ball(dim, radius_over_dr):
    """Lattice sites within a radius (in lattice spacings): the ball's volume."""
    return (math.pi if dim == 2 else 4 / 3 * math.pi) * radius_over_dr ** dim


def memory_model(dim, owned, ghosts, h_over_dr, skin_over_h):
    """Bytes of one rank's arrays, as :meth:`parsph.simulation.Simulation.memory_bytes`
    counts them: every field of :data:`parsph.particles.DTYPES` for owned and
    ghost particles (x_build for the owned only), and per owned particle the
    CSR offsets, the int32 Verlet list (candidates within 2h + skin) and the
    support list drawn from it (allocated at the Verlet list's size)."""
    per = sum(np.dtype(t).itemsize * width(name, dim) for name, t in DTYPES.items())
    x_build = 8 * dim
    cand = _ball(dim, (2 + skin_over_h) * h_over_dr)
    return {"particles": (owned + ghosts) * per - ghosts * x_build,
            "neighbour_lists": owned * (8 + 4 + 2 * 4 * cand)}


def rank_counts_that_balance(n_planes, near, limit):
    """Rank counts up to ``limit`` that divide the lattice planes evenly, nearest ``near`` first."""
    ok = [r for r in range(1, limit + 1) if n_planes % r == 0]
    return sorted(ok, key=lambda r: (abs(r - near), r))[:4]


def thread_factor(dim, threads):
    """Time of a step on ``threads`` threads over its time on one (:data:`THREADS`)."""
    m = THREADS[dim]
    if threads <= 1:
        return 1.0
    return (1 - m["serial"]) / (threads * m["efficiency"]) + m["serial"]


def recommend(case, cores, nodes=1, cost=None):
    """The plan of the ranks x threads split of ``cores`` that the model runs
    fastest: threads divide the cores of a node, ranks stay within the rank limit."""
    per_node = max(1, cores // nodes)
    best = None
    for threads in range(1, per_node + 1):
        if per_node % threads or cores % threads:
            continue
        p = plan(case, cores // threads, threads, nodes, cost)
        if p["ranks"] > p["rank_limit"]:
            continue
        if best is None or p["wall_seconds"] < best["wall_seconds"]:
            best = p
    return best


def plan(case, ranks, threads=1, nodes=1, cost=None):
    """The model of module doc, as a dict. ``cost``: seconds per owned-or-ghost
    particle-step on one core in place of :data:`COST` (``plan --measure``,
    :mod:`parsph.tools.calibrate`)."""
    d = case.derived
    halo = 2 * d.h_max + d.skin          # the largest support (two sizes: 2 k h)
    limit = max(1, int(math.floor(d.L / halo * (1 + 1e-12))))
    n_side, dim = d.n_side, case.dim
    n_total = d.n_particles
    n_liquid = int(round(d.liquid_volume / d.dr ** dim))
    # two sizes: the particles of a lattice plane, on average, each at MULTIRES
    # times the one-size cost
    plane = n_total / n_side
    owned = n_total / ranks
    ghosts = int(round(2 * halo / d.dr * plane))       # two halos, on average
    planes_max = math.ceil(n_side / ranks)
    imbalance = planes_max / (n_side / ranks) - 1
    skin_over_h = d.skin / d.h
    mem_parts = memory_model(dim, planes_max * plane, ghosts, case.resolution.h_over_dr, skin_over_h)
    # steps: the smallest limit at the start, with the scene's velocity scale
    ts = TimeStep(case)
    limits = ts._limits(d.velocity_scale, 0.0)
    dt = float(min(limits))
    t_end = case.time.end * d.t_c
    steps = t_end / dt
    follows = case.resolution.fine_zone == "interface"
    ratio = (MULTIRES_INTERFACE if follows else MULTIRES)[dim] if d.coarse_factor > 1 else 1.0
    per_core = (COST[dim] if cost is None else cost) * ratio
    per_step_lattice = (planes_max * plane + ghosts) * per_core * thread_factor(dim, threads)
    per_step_compute = per_step_lattice / DEVELOPED[dim]
    weighted = csf_terms(case)[1]
    halo_bytes = ghosts * _ghost_bytes(dim, weighted)
    messages = MESSAGES_PER_STEP + (2 if weighted else 0)
    per_step_comm = (messages + COLLECTIVES_PER_STEP * math.log2(max(ranks, 2))) * \
        NETWORK["latency_s"] + halo_bytes / NETWORK["bandwidth_Bps"] if ranks > 1 else 0.0
    wall = steps * (per_step_compute + per_step_comm)
    warnings = []
    if ranks > limit:
        warnings.append(f"{ranks} ranks exceed the limit of {limit} slabs (halo {halo:.4g}); "
                        "use threads inside the ranks for more cores")
    if ghosts / (owned + ghosts) > 0.5:
        warnings.append(f"ghosts are {100 * ghosts / (owned + ghosts):.0f} % of each rank's particles "
                        "(over 50 %): fewer ranks with more threads each would do less halo work")
    return {
        "particles": n_total, "liquid": n_liquid, "ranks": ranks, "threads": threads,
        "nodes": nodes, "rank_limit": limit, "owned_per_rank": owned, "ghosts_per_rank": ghosts,
        "ghost_fraction": ghosts / (owned + ghosts), "plane_imbalance": imbalance,
        "balanced_rank_counts": rank_counts_that_balance(n_side, ranks, limit),
        "halo_bytes_per_step_per_rank": halo_bytes, "messages_per_step_per_rank": messages,
        "memory_bytes_per_rank": sum(mem_parts.values()),
        "memory_bytes_per_rank_parts": mem_parts, "dt_start": dt, "steps": steps,
        "binding_limit": ("acoustic", "viscous", "capillary", "force")[int(limits.argmin())],
        "seconds_per_step": per_step_compute + per_step_comm, "wall_seconds": wall,
        # on the initial lattice (few rebuilds): what benchmarks/plan_check.py measures
        "seconds_per_step_lattice": per_step_lattice + per_step_comm,
        "node_hours": wall / 3600 * nodes, "warnings": warnings,
        "cost_per_particle_step": per_core, "cost_measured": cost is not None,
        # two sizes: the start settles first (Simulation.settle_size_boundaries),
        # at most this many force evaluations of the whole box, not in the wall time
        "settle_evaluations_max": SETTLE_MAX_ITERATIONS if d.coarse_factor > 1 else 0,
        # the band following the interface: the start's count, which splits and merges change
        "follows_interface": d.coarse_factor > 1 and follows,
        "multires_ratio": ratio,
    }


def report(p):
    """The plan as lines of text."""
    gb = 1024 ** 3
    lines = [
        f"particles: {p['particles']:,} ({p['liquid']:,} liquid)",
        f"ranks x threads: {p['ranks']} x {p['threads']} on {p['nodes']} node(s); rank limit "
        f"{p['rank_limit']} (slabs at least one halo wide)",
        f"per rank: {p['owned_per_rank']:,.0f} owned + {p['ghosts_per_rank']:,} ghosts "
        f"({100 * p['ghost_fraction']:.0f} % ghosts); lattice-plane imbalance "
        f"{100 * p['plane_imbalance']:.1f} % (rank counts that balance exactly: "
        f"{', '.join(map(str, p['balanced_rank_counts']))})",
        f"halo: {p['halo_bytes_per_step_per_rank'] / 1e6:.3g} MB and {p['messages_per_step_per_rank']} "
        "messages per rank per step",
        f"memory: {p['memory_bytes_per_rank'] / gb:.3g} GiB on the largest rank (particle arrays "
        f"{p['memory_bytes_per_rank_parts']['particles'] / gb:.3g}, neighbour lists "
        f"{p['memory_bytes_per_rank_parts']['neighbour_lists'] / gb:.3g}; add ~0.3 GiB per process "
        "for Python, Numba and MPI)",
        f"steps: {p['steps']:,.0f} (dt {p['dt_start']:.3g} at the start, {p['binding_limit']} limit; "
        "a lower bound: fast flows shorten dt)",
        f"estimate: {p['seconds_per_step']:.3g} s per step, wall {p['wall_seconds'] / 3600:.3g} h, "
        f"{p['node_hours']:.3g} node-hours (model: parsph/tools/plan.py "
        f"{'the measured cost' if p['cost_measured'] else 'COST'}, DEVELOPED, NETWORK, THREADS)",
    ]
    if p["settle_evaluations_max"]:
        most = p["settle_evaluations_max"] * p["seconds_per_step"] / 3600
        lines.append(f"two sizes: the start settles first, up to {p['settle_evaluations_max']} force "
                     f"evaluations (at most {most:.2g} h, not in the estimate)")
    if p["follows_interface"]:
        lines.append(f"the band follows the interface: the particles are the start's (splits and "
                     f"merges change them); a particle-step at the measured "
                     f"{p['multires_ratio']}x the uniform one, the relaxations (up to "
                     f"{RELAX_ITERATIONS} force evaluations each) of a developed flow included")
    return lines + [f"WARNING: {w}" for w in p["warnings"]]
