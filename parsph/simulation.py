"""The state of one run and its step: case -> scene -> particles -> {step}.

Data flow of docs/method.md. A step: kick, drift, then either a
neighbour-list rebuild (wrap, migrate, new ghosts, new list) or a refresh of
the ghosts' x and v, stages 1-5 (ghost fields refreshed between them), kick;
then the global dt, whose reduction carries the state :mod:`parsph.health`
checks. The loop around it, the run set-up and the outputs are in
:mod:`parsph.run`.
"""
import logging
import math
import time

import numpy as np

from . import faults
from .adaptive import CHILD_H_START, CHILD_H_STEPS, InterfaceRefinement
from .health import Health
from .integrator import TimeStep, choose, drift, drift_transport, kick, max_norm, two_largest_displacements
from .kernels.cells import build_neighbour_list, build_neighbour_list_multires
from .kernels.multires import beside_flagged
from .particles import Particles
from .scenes import build_particles, scene_module
from .stages import Pipeline

log = logging.getLogger("parsph.run")

# the most force evaluations a two-size start settles for (plan reports it)
SETTLE_MAX_ITERATIONS = 1000
# the most force evaluations that the particles of one split or merge relax for
# (with their neighbours, until their largest density error of each phase is below
# RELAX_TOL of flow.density_error_target or that of the particles beside them, or
# RELAX_STALL evaluations bring no new best)
RELAX_ITERATIONS = 200
RELAX_STALL = 50
RELAX_TOL = 0.5
# the skin, in h, of the lists a relaxation of new particles builds for the pairs
# with a fine particle (at most (k - 1) h + the usual skin, which the halo holds):
# its new particles move 0.2-0.5 h, so with the usual 0.3 h it rebuilt the lists
# two to four times, each with a full evaluation; the pairs of two coarse
# particles keep the usual skin
RELAX_SKIN_OVER_H = 0.6
# seconds of wall between the progress lines of the two-size start's settle
SETTLE_PROGRESS_SECONDS = 30.0


class Simulation:
    """State and loop of one run on one communicator (through ``slabs``)."""

    def __init__(self, case, slabs, init=None, state=None, settle_iterations=SETTLE_MAX_ITERATIONS,
                 settle_progress=SETTLE_PROGRESS_SECONDS):
        """``settle_iterations``, ``settle_progress``: the most force evaluations a
        fresh two-size start settles for and the seconds between its progress
        lines (:meth:`settle_size_boundaries`; the kernel warm-up takes a few
        evaluations, enough to compile the path, silently)."""
        self.case = case
        self.slabs = slabs
        self.pipeline = Pipeline(case)
        self.steps = TimeStep(case)
        fresh = init is None            # built from the scene here, not from a checkpoint
        if fresh:
            init = build_particles(case, slabs.x_lo, slabs.x_hi)
        self.parts = Particles(case.dim, init["x"], init["v"], init["phase"], init["id"],
                               acc=init.get("acc"), x_build=init.get("x_build"),
                               acc_tv=init.get("acc_tv"), level=init.get("level"),
                               h_scale=init.get("h_scale"), h_scale_build=init.get("h_scale_build"))
        self.n_global = slabs.total(self.parts.n_owned)
        self.t = 0.0
        self.step = 0
        # the particles each step moved, summed over this process's steps: with
        # splits and merges the count changes, so steps x particles misreports it
        self.particle_steps = 0
        self.dt = 0.0
        self.dt_limit = ""
        self.support = 2.0 * case.derived.h_max     # the largest support (two sizes: k h)
        # Verlet list: neighbours within support + skin, rebuilt once the two
        # largest displacements since the last build add up to the skin (no
        # pair can have closed in by more; global, so the same on every rank).
        # One fast particle, e.g. a spurious gas current, then costs half as
        # many rebuilds as with the usual 2 max |dx| >= skin.
        self.skin = case.derived.skin
        self.travel = math.inf
        # the skin of the current list's pairs with a fine particle (a relaxation's
        # lists are wider: relax_skin) and, while it is wider, the travel of the
        # coarse particles, whose pairs among themselves keep the usual skin
        self.list_skin = self.skin
        self.coarse_travel = 0.0
        self.nbr = None
        self.n_builds = 0
        self.timers = {"neighbours": 0.0, "stages": 0.0, "halo": 0.0, "update": 0.0}
        self.force_rebuild = False
        self.relax_new = None          # ids of a refinement's new particles, until they relax
        # a new-particle relaxation's evaluations between builds compute only what
        # its moves change (False: every row, the same bits; the tests compare)
        self.relax_subset = True
        # a new-particle relaxation's bar takes the flow's own error beside it where
        # larger than half the target (False: half the target alone; the benchmarks'
        # bar-all variant and the tests that need long relaxations)
        self.relax_flow_bar = True
        self.relax_evaluations = 0 if state is None else int(state.get("relax_evaluations", 0))
        self.n_out = 0
        self.health = Health(case, state)      # the per-step checks (health.py)
        # the band of fine particles follows the interface (adaptive.py)
        self.refinement = (InterfaceRefinement(case, state)
                           if self.pipeline.multires and case.resolution.fine_zone == "interface"
                           else None)
        d = case.derived
        wide = min(RELAX_SKIN_OVER_H * d.h, (d.coarse_factor - 1) * d.h + self.skin)
        self.relax_skin = max(self.skin, wide) if self.refinement is not None else self.skin
        # h_scale's fall per step for a split's children (0: they start at the fine h)
        self._child_h_step = (CHILD_H_START[case.dim] - 1.0) / CHILD_H_STEPS
        # from a split or merge to the end of the new particles' relaxation: the
        # lists built meanwhile take relax_skin
        self._wide_lists = False
        if state is not None:          # a restart: the loop state of the checkpoint
            self.t, self.step = float(state["t"]), int(state["step"])
            self.travel = float(state["travel"])
            self.list_skin = float(state.get("list_skin", self.skin))
            self.coarse_travel = float(state.get("coarse_travel", 0.0))
            self.n_out = int(state["n_out"])
            self.force_rebuild = True
        self.settle = None
        if fresh and self.pipeline.multires:
            if self.refinement is not None:     # the start's band stays as the scene drew it
                self.refinement.active = False
            self.settle = self.settle_size_boundaries(settle_iterations, progress=settle_progress)
            if self.refinement is not None:
                self.refinement.active = True

    # -- the two-size start ----------------------------------------------------------------
    def settle_size_boundaries(self, max_iterations=SETTLE_MAX_ITERATIONS, tol=None, damping=0.9,
                               progress=SETTLE_PROGRESS_SECONDS):
        """Relax the start lattice beside a size boundary (two sizes only).

        The two tiled lattices are not at rest where they meet: the pair-kernel
        density (docs/method.md, "Two sizes in a run") of a fine particle beside
        coarse ones is 9-11 % off rho0, and the run's first steps would send
        that as a pressure wave through the box. Before the first step the
        particles with a neighbour of the other size move down their force from
        zero velocity (damped dynamics, w <- damping w + dt a, x += dt w, the
        acoustic dt; the scene's velocities are given back after), the rest
        stay, until the global largest density error of the moved ones is below
        ``tol`` (default a tenth of ``flow.density_error_target``) or stops
        falling. Deterministic and made of global reductions, so the same on
        any rank count. ``progress``: seconds of wall between progress lines (None:
        silent, no line before either). Returns (iterations, error before, error after).
        """
        self.forces()                       # the first build orders the particles
        if progress is not None:
            log.info("two sizes: settling the start beside the size boundaries (up to %d force "
                     "evaluations)", max_iterations)
        out = self._relax(self._beside_a_size_boundary, max_iterations, tol, damping,
                          progress=progress)
        self.health.dt0 = None
        return out

    def _relax(self, moving, max_iterations, tol=None, damping=0.9, stall=50, keep_csf=False,
               subset=False, progress=None, flow_bar=False):
        """Damped dynamics at zero velocity for the owned particles ``moving()``
        (a mask of the list, asked again after a build: it reorders) until their global
        largest density error is below ``tol`` (default a tenth of
        ``flow.density_error_target``), has not fallen for ``stall`` iterations,
        or ``max_iterations`` are done. ``flow_bar``: the bar, phase by phase,
        is ``tol`` or, where larger, the largest error of the particles beside
        the moved ones (``_ring``), taken before the first move: the relaxation
        mends what the new particles brought, not the flow's own error around
        them. The velocities are given back after (by
        id across a build), the accelerations are those of the last positions.
        ``keep_csf``: between builds the evaluations keep the surface tension of
        the last full one (``Pipeline.compute(relax=True)``). ``subset``: the time
        step from the moving particles alone, and between builds (with
        ``relax_subset``) the evaluations compute only what their moves change
        (``Pipeline.compute(moving=...)``), to the bits of full evaluations.
        ``progress``: seconds of wall between progress lines (None: silent).
        Returns (iterations, error before, error after)."""
        p, d = self.parts, self.case.derived
        tol = 0.1 * d.density_error_target if tol is None else tol
        n = p.n_owned
        v_start, ids_start, builds = p.v[:n].copy(), p.id[:n].copy(), self.n_builds
        p.v[:n] = 0.0
        w, built = np.zeros_like(p.x[:n]), self.n_builds
        errors = []
        best, stalled = math.inf, 0
        band, asked = None, -1
        shown = time.perf_counter()
        for it in range(max_iterations + 1):
            if it:
                self.forces(relax=keep_csf, moving=band if subset and self.relax_subset else None)
            n = p.n_owned
            if band is None or self.n_builds != asked:     # the same list, the same mask
                band, asked = moving(), self.n_builds
            err = self._density_error(band)
            if not flow_bar:    # the largest error against tol
                e = self.slabs.max([_largest(err)])[0]
                errors.append(e)
                key, bar = e, tol
            else:               # against the bars of the flow's own error, phase by phase
                if it == 0:     # before any move has pushed the particles beside them
                    ring = self._ring(band)
                    bars = np.maximum(tol, self._by_phase(self._density_error(ring), p.phase[:n][ring]))
                e_ph = self._by_phase(err, p.phase[:n][band])
                errors.append(float(e_ph.max()))
                key, bar = float((e_ph / bars).max()), 1.0
            if progress is not None and time.perf_counter() - shown >= progress:
                shown = time.perf_counter()
                log.info("  settle: %d evaluations, density error beside the boundaries %.2f %% "
                         "(stops below %.2f %%)", it, 100 * errors[-1], 100 * tol)
            if key < bar or it == max_iterations:
                break
            # stop where it no longer falls
            best, stalled = (key, 0) if key < best else (best, stalled + 1)
            if stalled >= stall:
                break
            dt, _ = self.global_dt(check=False, rows=band if subset else None)
            if self.n_builds != built:      # a new list reorders: the relaxation velocity restarts
                w, built = np.zeros_like(p.x[:n]), self.n_builds
            w[band] = damping * w[band] + dt * p.acc[:n][band]
            w[~band] = 0.0
            p.x[:n] += dt * w
            self._measure_travel()
        # the scene's velocities back (by id if a build reordered or migrated them);
        # the next force evaluation refreshes the ghosts' and the accelerations
        n = p.n_owned
        p.v[:n] = v_start if self.n_builds == builds else self._by_id(ids_start, v_start, p.id[:n])
        return it, errors[0], errors[-1]

    def _ring(self, band):
        """The owned particles beside the owned mask ``band`` (of every rank) but
        not in it: the flow around a relaxation, which no new particle reaches."""
        ids = np.sort(np.concatenate(self.slabs.allgather_objects(self.parts.id[:len(band)][band])))
        return self._beside(ids) & ~band

    def _density_error(self, mask):
        """|rho / rho0 - 1| of the owned particles of ``mask``."""
        p = self.parts
        rows = np.flatnonzero(mask)
        return np.abs(p.rho[rows] / self.pipeline.rho0[p.phase[rows]] - 1.0)

    def _by_phase(self, err, phase):
        """The global largest of ``err`` for each phase (0, 1) of ``phase``."""
        return self.slabs.max([_largest(err[phase == ph]) for ph in (0, 1)])

    def _beside_a_size_boundary(self):
        """Owned particles with a particle of the other size in their list."""
        off, idx = self.nbr
        p, n = self.parts, self.parts.n_owned
        other = p.level[idx] != np.repeat(p.level[:n], np.diff(off))
        return np.add.reduceat(other.astype(np.int64), off[:-1]) > 0 if n else np.zeros(0, bool)

    def _beside(self, ids):
        """Owned particles whose id is in ``ids`` (sorted) or that have one in their list."""
        off, idx = self.nbr
        p, n = self.parts, self.parts.n_owned
        near = np.empty(n, np.bool_)
        beside_flagged(np.isin(p.id, ids), n, off, idx, near)
        return near

    def _by_id(self, ids, values, want):
        """values[k] of the particle ids[k], for the ids in ``want``, across ranks."""
        got = self.slabs.allgather_objects((ids, values))
        all_ids = np.concatenate([g[0] for g in got])
        all_v = np.concatenate([g[1] for g in got])
        order = np.argsort(all_ids)
        return all_v[order[np.searchsorted(all_ids, want, sorter=order)]]

    @property
    def max_density_error(self):
        """The run's largest density error per phase (0 gas, 1 liquid)."""
        return self.health.max_density_error

    def loop_state(self):
        """What a checkpoint needs besides the particles to continue exactly."""
        return {"t": self.t, "step": self.step, "travel": self.travel, "n_out": self.n_out,
                "max_density_error_gas": float(self.max_density_error[0]),
                "max_density_error_liquid": float(self.max_density_error[1]),
                "time": self.t, "t_plus": self.t / self.case.derived.t_c, "dim": self.case.dim,
                "case": self.case.to_yaml(),
                **({} if self.refinement is None else
                   {**self.refinement.loop_state(), "relax_evaluations": self.relax_evaluations,
                    "list_skin": self.list_skin, "coarse_travel": self.coarse_travel})}

    # -- one force evaluation ------------------------------------------------------------
    def _pair_work(self):
        """Pairs per owned particle in the current list, for a two-size run's
        balancer (a coarse particle beside fine ones holds more pairs than one
        far from them); None with one size, where every list is about as long,
        and before the first list."""
        if not self.pipeline.multires or self.nbr is None:
            return None
        off = self.nbr[0]
        return np.diff(off) if len(off) == self.parts.n_owned + 1 else None

    def forces(self, relax=False, moving=None):
        """Stages 1-5 at the current positions, after a neighbour build where the
        travel makes one due (and the refinement's splits and merges at it) or a
        refresh of the ghosts; ``relax`` and ``moving`` as in
        :meth:`parsph.stages.Pipeline.compute` (ignored after a build)."""
        s, p = self.slabs, self.parts
        due = self.travel >= self.list_skin or self.coarse_travel >= self.skin
        # a restart whose first step is a build step anyway builds as the uninterrupted run does
        forced = self.force_rebuild and not due
        rebuild = forced or due
        if forced:
            # the first build after a restart rebuilds the uninterrupted run's list:
            # from the positions of its last build (x_build, in the checkpoint), not
            # from today's. A list from today's positions holds other candidates
            # beyond 2h, so other per-list flags (n_liquid picks the one-phase
            # acceleration loop, whose vectorised sums round differently) and the
            # run drifts from the uninterrupted one (1e-6 after five restarts).
            # x and x_build swap places for the build; x_build carries the current
            # positions through the migration. Neither wraps nor resets the travel,
            # so later builds (and wraps) fall on the same steps as without a restart.
            p.x, p.x_build = p.x_build, p.x
            s.rebuild(p, wrap=False)
        elif rebuild:
            r = self.refinement
            finite = math.isfinite(self.travel)
            p.h_scale_build[:p.n_owned] = p.h_scale[:p.n_owned]     # the ghosts copy it
            s.rebuild(p, work=self._pair_work())
            if r is not None and finite:
                if r.active:
                    if r.due(self._coarse_interface_approach(p.level[:p.n_owned] == 0)):
                        self._refine()
                else:       # a relaxation's build: its moves at the band's edge count for the next
                    r.moved += self._coarse_interface_approach(r.interface_particles(s, p))
        else:
            s.refresh(p, ["x", "v"])
        t1 = time.perf_counter()
        lo, length, periodic = s.search_box()
        if rebuild:
            if self.pipeline.multires:     # two sizes: each pair to h_a + h_b + skin
                self.pipeline._stale = True
                h = self.pipeline.list_sizes(p)
                if not forced:      # a restart rebuilds the list of the checkpoint's skin
                    self.list_skin = self.relax_skin if self._wide_lists else self.skin
                self.nbr = build_neighbour_list_multires(p.x, h, p.n_owned, lo, length, periodic,
                                                         ids=p.id, skin=self.list_skin, reach="pair",
                                                         skin_large=self.skin)
            else:
                self.nbr = build_neighbour_list(p.x, p.n_owned, lo, length, periodic,
                                                self.support + self.skin, ids=p.id)
            if forced:
                # back to the current positions: the owned ones from x_build, the
                # ghosts' from their owners (the shift of the plan just made)
                n = p.n_owned
                built = p.x[:n].copy()
                p.x[:n] = p.x_build
                p.x_build = built
                s.refresh(p, ["x"])
            else:
                self.travel = self.coarse_travel = 0.0
                p.x_build = p.x[:p.n_owned].copy()
            self.n_builds += 1
        self.force_rebuild = False
        nbr = self.nbr
        t2 = time.perf_counter()
        self.pipeline.compute(p, nbr, (length, periodic), refresh=lambda names: s.refresh(p, names),
                              reduce_sum=s.exact_sum, relax=relax,
                              moving=None if rebuild else moving)
        t3 = time.perf_counter()
        self.timers["halo"] = s.comm_seconds
        self.timers["neighbours"] += t2 - t1
        self.timers["stages"] += t3 - t2
        self.n_pairs = int(nbr[0][-1])

    def _coarse_interface_approach(self, interface):
        """The largest displacement since the last build of a particle of
        ``interface`` (an owned mask) plus that of a coarse one (global; minimum
        image, the build has wrapped): how far a coarse particle may have closed
        in on those particles. In a step the mask is every fine particle (the
        interface particles among them; the fastest, the gas current, sit beside
        the interface), which is tighter than the list's travel, the two largest
        displacements of all, where the coarse gas far from the interface moves
        slowly. At a relaxation's build it is the interface particles
        (``InterfaceRefinement.interface_particles``): the relaxation moves the
        band's edge, where the new particles are, not the interface, and its
        moves of fine particles would otherwise make the next adaptation due at
        once."""
        p, n, L = self.parts, self.parts.n_owned, self.case.derived.L
        d = p.x[:n] - p.x_build
        d -= L * np.round(d / L)
        d2 = (d * d).sum(axis=1)
        coarse = p.level[:n] != 0
        top = self.slabs.max([float(d2[interface].max()) if interface.any() else 0.0,
                              float(d2[coarse].max()) if coarse.any() else 0.0])
        return math.sqrt(top[0]) + math.sqrt(top[1])

    def _refine(self):
        """Split and merge against the interface (adaptive.py), then migrate the
        new particles and rebuild the ghosts; the faces stay."""
        split, merged = self.refinement.adapt(self.slabs, self.parts)
        if split or merged:
            # the quantised global sum of the masses (the CSF net force's) changes
            # with the particles: summed again, as a restart sums today's set
            self.pipeline.m_total = None
            self.slabs.rebuild(self.parts, rebalance=False)
            self.n_global = self.slabs.total(self.parts.n_owned)
            self.relax_new = self.refinement.new_ids
            self._wide_lists = True

    def _measure_travel(self):
        """The list's travel since its build: the two largest displacements
        (global), and while the list is a relaxation's wide one the two largest
        of the coarse particles, whose pairs among themselves keep the usual skin."""
        p, n = self.parts, self.parts.n_owned
        top = np.sort(self.slabs.allgather(two_largest_displacements(p.x[:n], p.x_build)))
        self.travel = float(top[-1] + top[-2])
        if self.list_skin > self.skin:
            c = p.level[:n] != 0
            top = np.sort(self.slabs.allgather(two_largest_displacements(p.x[:n][c], p.x_build[c])))
            self.coarse_travel = float(top[-1] + top[-2])

    def _relax_new_particles(self):
        """The new particles of a split or merge move to rest among their
        neighbours before the step goes on (at most ``RELAX_ITERATIONS`` force
        evaluations and one more with the velocities given back; docs/method.md,
        "Refinement that follows the interface")."""
        new, self.relax_new = self.relax_new, None
        self.refinement.active = False
        dt0 = self.health.dt0
        self.last_relax = self._relax(lambda: self._beside(new), RELAX_ITERATIONS, stall=RELAX_STALL,
                                      tol=RELAX_TOL * self.case.derived.density_error_target,
                                      keep_csf=True, subset=True, flow_bar=self.relax_flow_bar)
        # the relaxation's forces are those of zero velocity (no viscous term): the
        # step's kick takes the forces of the relaxed positions with the velocities back
        self._wide_lists = False
        self.forces()
        self.relax_evaluations += self.last_relax[0] + 1
        self.health.dt0 = dt0
        self.refinement.active = True

    def _shrink_children(self):
        """A split's children (``h_scale`` above 1, owned and ghosts alike) take
        one step of their way from ``CHILD_H_START`` h to the fine h
        (docs/method.md, "Refinement that follows the interface")."""
        if not self._child_h_step:          # children start at the fine h
            return
        p = self.parts
        rows = np.flatnonzero(p.h_scale > 1.0)
        if len(rows):
            self.pipeline.shrink(p, rows, self._child_h_step)

    def memory_bytes(self):
        """Bytes of this rank's arrays: the particles' fields (owned and ghosts)
        and the neighbour lists (the Verlet list and the support list of stage 1);
        what ``parsph plan`` models (``plan.memory_model``)."""
        parts = sum(a.nbytes for a in vars(self.parts).values() if isinstance(a, np.ndarray))
        verlet = sum(a.nbytes for a in (self.nbr or ()))
        return {"particles": parts, "neighbour_lists": verlet + self.pipeline.list_bytes()}

    @property
    def n_support(self):
        """Pairs within the kernel support 2h at the last force evaluation (owned rows)."""
        return self.pipeline.support_pairs()

    def global_dt(self, check=True, rows=None):
        """(dt, binding limit) from one global reduction that also checks the
        state of this step (:meth:`parsph.health.Health.check_step`). ``check=False`` right after a
        restart, whose state was checked before it was written and whose
        densities are not yet computed, and in a relaxation; ``rows`` (an owned
        mask): the limits of those particles only (a relaxation's moving ones)."""
        p, n, d = self.parts, self.parts.n_owned, self.case.derived
        sel = slice(0, n) if rows is None else np.flatnonzero(rows)
        red = self.slabs.min(self.steps.local_state(p.x[sel], p.v[sel], p.acc[sel], p.rho[sel],
                                                    p.phase[sel], self.pipeline.rho0, d.L))
        self.limits = red[:4]
        dt, limit = choose(self.limits)
        if self.health.dt0 is None:
            self.health.dt0 = dt
        if check:
            self.health.check_step(self, -red[4:6], -red[6], -red[7], -red[8:10], dt, limit)
        return dt, limit

    @property
    def t_plus(self):
        return self.t / self.case.derived.t_c

    def advance(self, dt):
        """One KDK step of size dt (integrator.py)."""
        p = self.parts
        faults.at_step(self.slabs.rank, self.step, p)      # the test hook (off by default)
        t0 = time.perf_counter()
        n = p.n_owned
        if self.refinement is not None:
            self._shrink_children()
        kick(p.v[:n], p.acc[:n], 0.5 * dt)
        # wrapped into the box at the next rebuild
        if self.pipeline.transport:      # x moves with v~ = v + dt/2 a~ (physics/transport.py)
            drift_transport(p.x[:n], p.v[:n], p.acc_tv[:n], dt)
        else:
            drift(p.x[:n], p.v[:n], dt)
        self._measure_travel()
        self.timers["update"] += time.perf_counter() - t0
        self.forces()
        if self.relax_new is not None:
            self._relax_new_particles()
        t0 = time.perf_counter()
        kick(p.v[:p.n_owned], p.acc[:p.n_owned], 0.5 * dt)
        self.timers["update"] += time.perf_counter() - t0
        self.t += dt
        self.step += 1
        self.particle_steps += self.n_global

    # -- diagnostics ---------------------------------------------------------------------
    def stats(self):
        """Global stats of the owned particles (the stats.csv columns of docs/method.md)."""
        c, d, p, s = self.case, self.case.derived, self.parts, self.slabs
        n = p.n_owned
        ph = p.phase[:n]
        m = self.pipeline.particle_mass(ph, p.level[:n])
        v = p.v[:n]
        mom = (m[:, None] * v).sum(axis=0)
        ke = 0.5 * float((m * (v * v).sum(axis=1)).sum())
        err = np.abs(p.rho[:n] / self.pipeline.rho0[ph] - 1.0)
        e_l = float(err[ph == 1].max()) if np.any(ph == 1) else 0.0
        e_g = float(err[ph == 0].max()) if np.any(ph == 0) else 0.0
        speed = np.sqrt((v * v).sum(axis=1))
        vmax = float(speed.max()) if n else 0.0
        # per phase: the gas's spurious currents are what the surface-tension form changes
        v_l = float(speed[ph == 1].max()) if np.any(ph == 1) else 0.0
        v_g = float(speed[ph == 0].max()) if np.any(ph == 0) else 0.0
        sums = s.sum(np.concatenate([[ke], mom]))
        # the transport velocity's shift of the last drift, (dt^2 / 2) |a~|, in h
        shift = 0.5 * self.dt ** 2 * max_norm(p.acc_tv[:n]) / d.h if self.pipeline.transport else 0.0
        maxes = s.max([e_l, e_g, vmax, v_l, v_g, shift])
        out = {"step": self.step, "t": self.t, "t_plus": self.t / d.t_c, "dt": self.dt,
               "dt_limit": self.dt_limit, "kinetic_energy": sums[0],
               "max_density_error_liquid": maxes[0], "max_density_error_gas": maxes[1],
               "max_speed": maxes[2]}
        if d.two_phase:
            out["max_speed_liquid"], out["max_speed_gas"] = maxes[3], maxes[4]
        for k, name in enumerate("xyz"[:c.dim]):
            out[f"momentum_{name}"] = sums[1 + k]
        if self.pipeline.surface_tension:
            out["csf_net_force"] = self.pipeline.csf_net_force
        if self.pipeline.transport:
            out["transport_shift_over_h"] = maxes[5]
        out.update(scene_module(c.scene).stats(c, p.x[:n], ph, s.max))
        return out

    def stats_columns(self):
        cols = ["step", "t", "t_plus", "dt", "dt_limit", "kinetic_energy",
                "max_density_error_liquid", "max_density_error_gas", "max_speed"]
        if self.case.derived.two_phase:
            cols += ["max_speed_liquid", "max_speed_gas"]
        cols += [f"momentum_{a}" for a in "xyz"[:self.case.dim]]
        if self.pipeline.surface_tension:
            cols.append("csf_net_force")
        if self.pipeline.transport:
            cols.append("transport_shift_over_h")
        cols += list(scene_module(self.case.scene).STATS_COLUMNS)
        return cols + ["wall_seconds"]

    def snapshot_fields(self):
        p, n = self.parts, self.parts.n_owned
        all_fields = {"x": p.x[:n], "v": p.v[:n], "rho": p.rho[:n], "p": p.p[:n],
                      "phase": p.phase[:n], "id": p.id[:n]}
        if self.pipeline.surface_tension:
            all_fields["color"] = p.color[:n]
        out = {k: v for k, v in all_fields.items() if k in self.case.output.fields}
        if self.pipeline.multires:      # each particle's size, for post and ParaView
            out["h"] = self.pipeline.h_levels[p.level[:n]] * p.h_scale[:n]
        return out


def _largest(values):
    """The largest of an array, 0 where it is empty (a rank with none of a mask)."""
    return float(values.max()) if len(values) else 0.0
