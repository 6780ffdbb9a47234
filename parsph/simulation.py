"""One run: case -> scene -> decomposition -> {step loop} -> run directory.

Data flow of docs/method.md. The loop per step: kick, drift, then either a
neighbour-list rebuild (wrap, migrate, new ghosts, new list) or a refresh of
the ghosts' x and v, stages 1-5 (ghost fields refreshed between them), kick,
global dt; stats, snapshots and checkpoints at their times.
"""
import logging
import math
import os
import time
import traceback

import numpy as np
import yaml

from . import __version__, driver, faults, host
from .case import STABLE_NUMBERS, build_case, derived_changes
from .integrator import TimeStep, choose, drift, drift_transport, kick, max_norm, two_largest_displacements
from .io import checkpoint, rundir, snapshot, xdmf
from .kernels.cells import build_neighbour_list
from .particles import Particles
from .scenes import build_particles, scene_module
from .stages import Pipeline

log = logging.getLogger("parsph.run")


class RunFailed(RuntimeError):
    """The simulation became unphysical (NaN, runaway density), or every rank
    failed at the same point (a write error); message says why. Raised on
    every rank after the diagnostic snapshot and summary are written."""


class RankFailed(RuntimeError):
    """An exception on some ranks only; the others did not join the failure
    path (:mod:`parsph.decomposition.failure`). This rank wrote what it could
    alone; the caller aborts the job. ``failed``: the ranks that failed; the
    exception itself is ``__cause__``."""

    def __init__(self, message, failed):
        super().__init__(message)
        self.failed = failed


# a density error (either phase) above this is a blown-up run, not weak compressibility
BLOWUP_DENSITY_ERROR = 0.5
# a particle faster than this fraction of its phase's sound speed: not weakly compressible
MACH_LIMIT = 0.5
# a time step below this fraction of the run's first: a runaway, not a flow
DT_COLLAPSE = 1e-3
PHASES = ("gas", "liquid")


def past_stability(time):
    """(key, value, limit) of each time-step number above its stable value."""
    return [(k, getattr(time, k), v) for k, v in STABLE_NUMBERS.items() if getattr(time, k) > v]


class Simulation:
    """State and loop of one run on one communicator (through ``slabs``)."""

    def __init__(self, case, slabs, init=None, state=None):
        self.case = case
        self.slabs = slabs
        self.pipeline = Pipeline(case)
        self.steps = TimeStep(case)
        if init is None:
            init = build_particles(case, slabs.x_lo, slabs.x_hi)
        self.parts = Particles(case.dim, init["x"], init["v"], init["phase"], init["id"],
                               acc=init.get("acc"), x_build=init.get("x_build"),
                               acc_tv=init.get("acc_tv"))
        self.n_global = slabs.total(self.parts.n_owned)
        self.t = 0.0
        self.step = 0
        self.dt = 0.0
        self.dt_limit = ""
        self.support = 2.0 * case.derived.h
        # Verlet list: neighbours within support + skin, rebuilt once the two
        # largest displacements since the last build add up to the skin (no
        # pair can have closed in by more; global, so the same on every rank).
        # One fast particle, e.g. a spurious gas current, then costs half as
        # many rebuilds as with the usual 2 max |dx| >= skin.
        self.skin = case.derived.skin
        self.travel = math.inf
        self.nbr = None
        self.n_builds = 0
        self.timers = {"neighbours": 0.0, "stages": 0.0, "halo": 0.0, "update": 0.0}
        self.force_rebuild = False
        self.n_out = 0
        # density errors per phase (0 gas, 1 liquid): now, and the largest of the run
        self.density_error = np.zeros(2)
        self.max_density_error = np.zeros(2)
        self.target_warned = [False, False]
        self.max_speed = 0.0
        self.force_bound = False       # the force limit bound with |a| h > s^2 (check_step)
        self.dt0 = None                # the first time step of this process (the collapse check)
        if state is not None:          # a restart: the loop state of the checkpoint
            self.t, self.step = float(state["t"]), int(state["step"])
            self.travel = float(state["travel"])
            self.n_out = int(state["n_out"])
            self.max_density_error = np.array([float(state.get("max_density_error_gas", 0.0)),
                                               float(state.get("max_density_error_liquid", 0.0))])
            self.target_warned = [bool(e > case.derived.density_error_target)
                                  for e in self.max_density_error]
            self.force_rebuild = True

    def loop_state(self):
        """What a checkpoint needs besides the particles to continue exactly."""
        return {"t": self.t, "step": self.step, "travel": self.travel, "n_out": self.n_out,
                "max_density_error_gas": float(self.max_density_error[0]),
                "max_density_error_liquid": float(self.max_density_error[1]),
                "time": self.t, "t_plus": self.t / self.case.derived.t_c, "dim": self.case.dim,
                "case": self.case.to_yaml()}
    # -- one force evaluation ------------------------------------------------------------
    def forces(self):
        s, p = self.slabs, self.parts
        due = self.travel >= self.skin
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
            s.rebuild(p)
        else:
            s.refresh(p, ["x", "v"])
        t1 = time.perf_counter()
        lo, length, periodic = s.search_box()
        if rebuild:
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
                self.travel = 0.0
                p.x_build = p.x[:p.n_owned].copy()
            self.n_builds += 1
        self.force_rebuild = False
        nbr = self.nbr
        t2 = time.perf_counter()
        self.pipeline.compute(p, nbr, (length, periodic), refresh=lambda names: s.refresh(p, names),
                              reduce_sum=s.exact_sum)
        t3 = time.perf_counter()
        self.timers["halo"] = s.comm_seconds
        self.timers["neighbours"] += t2 - t1
        self.timers["stages"] += t3 - t2
        self.n_pairs = int(nbr[0][-1])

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

    def global_dt(self, check=True):
        """(dt, binding limit) from one global reduction that also checks the
        state of this step (:meth:`check_step`). ``check=False`` right after a
        restart, whose state was checked before it was written and whose
        densities are not yet computed."""
        p, n, d = self.parts, self.parts.n_owned, self.case.derived
        red = self.slabs.min(self.steps.local_state(p.x[:n], p.v[:n], p.acc[:n], p.rho[:n],
                                                    p.phase[:n], self.pipeline.rho0, d.L))
        self.limits = red[:4]
        dt, limit = choose(self.limits)
        if self.dt0 is None:
            self.dt0 = dt
        if check:
            self.check_step(-red[4:6], -red[6], -red[7], -red[8:10], dt, limit)
        return dt, limit

    def check_step(self, err, n_bad, n_out, speed, dt, limit):
        """Every step: non-finite values, particles outside the box, speeds past
        MACH_LIMIT of a phase's sound speed, density errors past the blow-up limit
        (RunFailed, with the worst particle and the knob to turn), a time step
        collapsed below DT_COLLAPSE of the run's first, and the density-error
        target (a WARNING the first time each phase exceeds it)."""
        d = self.case.derived
        when = f"at step {self.step} (t+ {self.t_plus:.4f})"
        self.checked_limit = limit
        ts = self.steps
        a_max = ts.h * (ts.force_number / self.limits[3]) ** 2 if limit == "force" else 0.0
        if a_max * ts.h > ts.s_max ** 2 and not self.force_bound:
            # only forces past (sound speed)^2 / h are past weak compressibility; below
            # that the force limit binds where force_number < cfl and is an ordinary limit
            self.force_bound = True
            warn = log.warning if self.slabs.is_root() else log.debug
            warn("the force limit binds %s: the largest acceleration is %.3g (sound speed)^2 / h, so "
                 "a particle gains about %.2g of its sound speed per step; forces this strong break "
                 "weak compressibility whatever the time step (check flow.epsilon, flow.sigma, the "
                 "initial velocities)", when, a_max * ts.h / ts.s_max ** 2,
                 a_max * self.limits[3] / ts.s_max)
        self.density_error = err
        self.max_speed = float(max(speed))
        np.maximum(self.max_density_error, err, out=self.max_density_error)
        if n_bad > 0:
            raise RunFailed(f"{int(n_bad)} particle(s) with a non-finite velocity, acceleration or "
                            f"density {when}{self._locate('nonfinite')}; likely cause: a time step "
                            f"past its stability limit (lower {self._knob()}) or a sound speed too "
                            "low for the flow")
        if n_out > 0:
            raise RunFailed(f"{int(n_out)} particle(s) more than one box length outside the box "
                            f"{when}{self._locate('outside')}; likely cause: a runaway particle "
                            "(lower time.cfl; check the initial velocities)")
        phases = (1, 0) if d.two_phase else (1,)
        sound = (d.sound_speed_g, d.sound_speed_l)
        for k in phases:
            if speed[k] > MACH_LIMIT * sound[k]:
                raise RunFailed(
                    f"{PHASES[k]} particle at speed {speed[k]:.4g} > {MACH_LIMIT} x its sound speed "
                    f"{sound[k]:.4g} {when}{self._locate('speed_' + PHASES[k])}: weak compressibility no "
                    f"longer holds; likely cause: {self._cause_of_speed()}")
        for k in phases:
            if err[k] > BLOWUP_DENSITY_ERROR:
                raise RunFailed(
                    f"{PHASES[k]} density error {err[k]:.3g} > {BLOWUP_DENSITY_ERROR} {when}"
                    f"{self._locate(PHASES[k])}: the run blew up; likely cause: a sound speed too low "
                    "for the flow (raise flow.sound_speed_l or lower flow.density_error_target) or a "
                    f"time step too large (lower {self._knob()})")
        if dt < DT_COLLAPSE * self.dt0:
            raise RunFailed(f"time step {dt:.3g} ({limit}) fell below {DT_COLLAPSE:g} of the run's "
                            f"first, {self.dt0:.3g}, {when}; the run would crawl; likely cause: a "
                            "runaway particle (see max_speed in stats.csv; lower time.cfl)")
        target = d.density_error_target
        for k in phases:
            if err[k] > target and not self.target_warned[k]:
                self.target_warned[k] = True
                warn = log.warning if self.slabs.is_root() else log.debug
                warn("%s density error %.3f %% exceeds flow.density_error_target = %.2f %% %s; "
                     "the run is outside its accuracy envelope (%s)",
                     PHASES[k], 100 * err[k], 100 * target, when, self._target_advice())

    def _target_advice(self):
        """What to change when a density error leaves its target: the given
        sound speed, or, where it was derived, what the rule missed."""
        d = self.case.derived
        past = past_stability(self.case.time)
        if past:
            return (", ".join(f"time.{k} = {v:g}" for k, v, _ in past)
                    + " past its stability limit: lower it first")
        if self.case.flow.sound_speed_l is None:
            return (f"the derived liquid sound speed {d.sound_speed_l:.3g}, set by the rule's "
                    f"'{d.sound_speed_rule}' term, does not cover this flow: give flow.sound_speed_l "
                    "above it or lower flow.density_error_target")
        return (f"raise flow.sound_speed_l (given: {d.sound_speed_l:.3g}), or leave it null to "
                "derive it from the target")

    def _cause_of_speed(self):
        if self.force_bound:
            return ("forces too strong for weak compressibility: the force limit bound with "
                    "|a| h > (sound speed)^2 (a smaller time.force_number does not help; lower "
                    "flow.epsilon or flow.sigma, or raise flow.sound_speed_l)")
        return f"a blow-up or spurious currents (lower {self._knob()}, raise flow.sound_speed_l)"

    def _knob(self):
        """The case key of the time-step limit that bound the step that led here."""
        limit = self.dt_limit or getattr(self, "checked_limit", None) or "acoustic"
        return {"acoustic": "time.cfl"}.get(limit, f"time.{limit}_number")

    @property
    def t_plus(self):
        return self.t / self.case.derived.t_c

    def _locate(self, what):
        """' (worst particle: id, x, phase)' for a failure message; collective."""
        p, n = self.parts, self.parts.n_owned
        if what == "nonfinite":
            bad = ~(np.isfinite(p.v[:n]).all(axis=1) & np.isfinite(p.acc[:n]).all(axis=1)
                    & np.isfinite(p.rho[:n]))
            score = bad.astype(float)
        elif what == "outside":
            L = self.case.derived.L
            score = np.maximum(-p.x[:n] - L, p.x[:n] - 2 * L).max(axis=1) if n else np.zeros(0)
        elif what.startswith("speed_"):
            k = PHASES.index(what[6:])
            score = np.where(p.phase[:n] == k, np.sqrt((p.v[:n] ** 2).sum(axis=1)), -1.0)
        else:
            k = PHASES.index(what)
            score = np.where(p.phase[:n] == k, np.abs(p.rho[:n] / self.pipeline.rho0[k] - 1.0), -1.0)
        a = int(np.argmax(score)) if n else -1
        mine = ((float(score[a]), int(p.id[a]), p.x[a].tolist(), int(p.phase[a])) if n
                else (-np.inf, -1, [], -1))
        best = max(self.slabs.allgather_objects(mine), key=lambda m: m[0])
        if best[1] < 0:
            return ""
        xs = ", ".join(f"{c:.4f}" for c in best[2])
        return f" (worst particle: id {best[1]} at x = ({xs}), {PHASES[best[3]]})"

    def advance(self, dt):
        """One KDK step of size dt (integrator.py)."""
        p = self.parts
        faults.at_step(self.slabs.rank, self.step, p)      # the test hook (off by default)
        t0 = time.perf_counter()
        n = p.n_owned
        kick(p.v[:n], p.acc[:n], 0.5 * dt)
        # wrapped into the box at the next rebuild
        if self.pipeline.transport:      # x moves with v~ = v + dt/2 a~ (physics/transport.py)
            drift_transport(p.x[:n], p.v[:n], p.acc_tv[:n], dt)
        else:
            drift(p.x[:n], p.v[:n], dt)
        # the two largest displacements since the last neighbour build (global)
        top = np.sort(self.slabs.allgather(two_largest_displacements(p.x[:n], p.x_build)))
        self.travel = float(top[-1] + top[-2])
        self.timers["update"] += time.perf_counter() - t0
        self.forces()
        t0 = time.perf_counter()
        kick(p.v[:p.n_owned], p.acc[:p.n_owned], 0.5 * dt)
        self.timers["update"] += time.perf_counter() - t0
        self.t += dt
        self.step += 1

    # -- diagnostics ---------------------------------------------------------------------
    def stats(self):
        """Global stats of the owned particles (the stats.csv columns of docs/method.md)."""
        c, d, p, s = self.case, self.case.derived, self.parts, self.slabs
        n = p.n_owned
        ph = p.phase[:n]
        m = self.pipeline.mass[ph]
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

    def check_health(self, st):
        """The stats row's own check (kinetic energy and momentum are reduced there only)."""
        if not all(math.isfinite(st[k]) for k in ("kinetic_energy", "max_speed")):
            raise RunFailed(f"non-finite kinetic energy at step {self.step} (t+ = {st['t_plus']:.4f})")

    def accuracy(self):
        """The run's largest density errors against the target (summary.json keys)."""
        d = self.case.derived
        e_g, e_l = (float(e) for e in self.max_density_error)
        within = e_l <= d.density_error_target and (not d.two_phase or e_g <= d.density_error_target)
        return {"max_density_error_liquid": e_l, "max_density_error_gas": e_g if d.two_phase else None,
                "density_error_target": d.density_error_target, "within_target": bool(within),
                "sound_speed_l": d.sound_speed_l, "sound_speed_rule": d.sound_speed_rule}

    def snapshot_fields(self):
        p, n = self.parts, self.parts.n_owned
        all_fields = {"x": p.x[:n], "v": p.v[:n], "rho": p.rho[:n], "p": p.p[:n],
                      "phase": p.phase[:n], "id": p.id[:n]}
        if self.pipeline.surface_tension:
            all_fields["color"] = p.color[:n]
        return {k: v for k, v in all_fields.items() if k in self.case.output.fields}


def _start(case, slabs, run_dir, overwrite, restart):
    """A fresh Simulation, or one continued from a checkpoint (``restart``)."""
    s = slabs
    if restart == "auto":
        # one command line for a chain of jobs: continue if there is a checkpoint
        found = None
        if s.is_root():
            found = any(checkpoint.readable(p) for p in checkpoint.list_checkpoints(run_dir))
        if s.root_decides(found):
            restart = "latest"
        else:
            log.info("--restart auto: no checkpoint in %s, starting the run", run_dir)
            restart, overwrite = None, True
    if restart is None:
        rundir.prepare(run_dir, case.to_yaml(), overwrite, s.is_root(), s)
        return Simulation(case, slabs), None
    rundir.require_existing(run_dir, s)
    path = None
    err = None
    if s.is_root():
        try:
            path = checkpoint.resolve(run_dir, restart)
        except checkpoint.CheckpointError as exc:
            err = str(exc)
    path, err = s.root_decides((path, err))
    if err:
        raise checkpoint.CheckpointError(err)
    init, state = checkpoint.read_share(path, s)
    checkpoint.check_format(path, state)
    stored = yaml.safe_load(state["case"])
    old = build_case(stored)
    if old.derived != case.derived or old.scene != case.scene or old.flow != case.flow:
        raise checkpoint.CheckpointError(
            f"--restart: checkpoint {path!r} was written by a different case "
            "(scene, flow or resolution differ); only time, output and checkpoint keys may change")
    changed = derived_changes(stored, case)
    if changed:
        raise checkpoint.CheckpointError(
            f"--restart: checkpoint {path!r} was written with other derived values ("
            + "; ".join(changed) + "): the rules that derive them have changed since; "
            "start the run afresh (--overwrite) or set the values explicitly")
    sim = Simulation(case, slabs, init=init, state=state)
    if old.time.output_every != case.time.output_every:
        _follow_new_cadence(sim, old.time.output_every, run_dir, s)
    return sim, path


def _follow_new_cadence(sim, old_every, run_dir, slabs):
    """A restart with another ``time.output_every``: the checkpoint's ``n_out``
    counts the old cadence's outputs, so the next output time ``n_out * every``
    could lie behind t and the first step would be negative. Continue with the
    new cadence's first output after t, unless that would overwrite snapshots
    already in the run directory."""
    c, t_c = sim.case, sim.case.derived.t_c
    every = c.time.output_every
    times = driver.OutputTimes(every * t_c, c.time.end * t_c)
    n_new = times.n_done_at(sim.t)
    clash = None
    if slabs.is_root():
        clash = [os.path.basename(f) for f in snapshot.list_snapshots(run_dir)
                 if snapshot.snapshot_index(f) >= n_new]
    clash = slabs.root_decides(clash)
    if clash:
        raise checkpoint.CheckpointError(
            f"--restart: time.output_every changed from {old_every:g} to {every:g}, and the new "
            f"cadence would overwrite {len(clash)} snapshot(s) of this run directory from "
            f"{clash[0]} on; restart in a fresh output.dir (copy the checkpoint into its "
            f"checkpoints/) or keep time.output_every = {old_every:g}")
    if slabs.is_root():
        log.info("restart with time.output_every %g (the checkpoint's: %g): snapshot %d next, at t+ %.4f",
                 every, old_every, n_new, times.next_after(n_new) / t_c)
    sim.n_out = n_new


class Outputs:
    """Snapshots, checkpoints and stats rows of one run, and what they cost."""

    def __init__(self, sim, run_dir, stats_writer, wall0):
        self.sim, self.run_dir, self.stats, self.wall0 = sim, run_dir, stats_writer, wall0
        self.bytes, self.seconds = 0, 0.0

    def snapshot(self):
        sim, s = self.sim, self.sim.slabs
        if sim.case.output.snapshots:
            t1 = time.perf_counter()
            path = snapshot.snapshot_path(self.run_dir, sim.n_out)
            snapshot.write_snapshot(path, s, sim.snapshot_fields(), sim.loop_state(),
                                    compression=sim.case.output.compression)
            self.seconds += time.perf_counter() - t1
            if s.is_root():
                self.bytes += os.path.getsize(path)
                xdmf.write_xdmf(self.run_dir, snapshot.list_snapshots(self.run_dir))
        sim.n_out += 1

    def checkpoint(self):
        sim, s = self.sim, self.sim.slabs
        t1 = time.perf_counter()
        path = checkpoint.write_checkpoint(self.run_dir, s, sim.parts, sim.loop_state(),
                                           sim.case.checkpoint.keep)
        if s.is_root():
            log.info("checkpoint %s (%.3g MB in %.2f s)", os.path.basename(path),
                     os.path.getsize(path) / 1e6, time.perf_counter() - t1)

    def _diagnostic_fields(self):
        p, n = self.sim.parts, self.sim.parts.n_owned
        return {"x": p.x[:n], "v": p.v[:n], "acc": p.acc[:n], "rho": p.rho[:n], "p": p.p[:n],
                "phase": p.phase[:n], "id": p.id[:n]}

    def diagnostic(self):
        """Every field of the failing step, for a look at what went wrong (collective)."""
        sim, s = self.sim, self.sim.slabs
        path = os.path.join(self.run_dir, "diagnostics", f"failed_step_{sim.step:09d}.h5")
        if s.is_root():
            os.makedirs(os.path.dirname(path), exist_ok=True)
        s.barrier()
        snapshot.write_snapshot(path, s, self._diagnostic_fields(), sim.loop_state())
        return path

    def local_diagnostic(self):
        """This rank's fields alone (no collective): a rank that failed by itself."""
        sim = self.sim
        path = os.path.join(self.run_dir, "diagnostics",
                            f"failed_step_{sim.step:09d}_rank{sim.slabs.rank}.h5")
        snapshot.write_local(path, self._diagnostic_fields(),
                             {**sim.loop_state(), "rank": sim.slabs.rank})
        return path

    def stats_row(self):
        st = self.sim.stats()
        st["wall_seconds"] = time.perf_counter() - self.wall0
        self.stats.row(st)
        self.sim.check_health(st)
        return st


def _log_start(sim, restart_path):
    c, d, s = sim.case, sim.case.derived, sim.slabs
    if restart_path:
        log.info("restart from %s at step %d (t+ %.4f) on %d rank(s)", restart_path, sim.step,
                 sim.t_plus, s.size)
    log.info("scene %s, dim %d, %d particles on %d rank(s); h = %.5g, dr = %.5g, t_c = %.5g",
             c.scene, c.dim, sim.n_global, s.size, d.h, d.dr, d.t_c)
    log.info("sound speeds: liquid %.4g, gas %.4g (B = %.4g%s), set by %s; rule for density "
             "error <= %.3g %%: %s", d.sound_speed_l, d.sound_speed_g, d.B,
             f", gas's own B_g = {d.B_g:.4g}" if d.B_g != d.B else "", d.sound_speed_rule,
             100 * d.density_error_target,
             ", ".join(f"{k} {v:.3g}" for k, v in d.sound_speed_terms.items()))
    if d.background_pressure:
        transport = d.background_pressure_acts == "transport"
        rule = ("4 rho_l U s_max" if transport
                else "tensile floor: p >= 0 while the density is within the target")
        log.info("background pressure p_b = %.4g in %s (%s)", d.background_pressure,
                 "the transport velocity only" if transport else "eq. 2.12",
                 rule if c.flow.background_pressure is None else "flow.background_pressure")
    if "initial_velocity" in c.params:
        log.info("initial velocity: %s", c.params["initial_velocity"])
    log.info("stages: %s", sim.pipeline.describe())
    for key, value, stable in past_stability(c.time):
        if s.is_root():
            log.warning("time.%s = %g is past its stability limit %g: expect the run to fail",
                        key, value, stable)


def _progress_line(sim, loop0, steps0, t_end):
    def line():
        now = time.perf_counter()
        rate = (sim.step - steps0) * sim.n_global / max(now - loop0, 1e-300)
        steps_left = (t_end - sim.t) / max(sim.dt, 1e-300)
        eta = steps_left * sim.n_global / max(rate, 1e-300)
        s = sim.slabs
        extra = f"  imbalance {100 * s.imbalance:.1f} %" if s.size > 1 else ""
        return (f"step {sim.step}  t+ {sim.t_plus:.4f}  dt {sim.dt:.3g} ({sim.dt_limit})  "
                f"{rate:.3g} particle-steps/s  ETA {_hms(eta)}{extra}")
    return line


def run(case, slabs, run_dir, overwrite=False, restart=None):
    """Run ``case`` to time.end (or max_steps); returns the summary dict.

    ``restart`` ('latest' or a checkpoint path) continues the run in ``run_dir``.
    The loop is a :class:`parsph.driver.Driver` with the handlers of this run.
    """
    c, d, s = case, case.derived, slabs
    wall0 = time.perf_counter()
    snapshot.require_parallel_hdf5(s)
    sim, restart_path = _start(case, slabs, run_dir, overwrite, restart)
    _log_start(sim, restart_path)
    stats = rundir.StatsWriter(f"{run_dir}/stats.csv", sim.stats_columns(), s.is_root(),
                               resume_step=sim.step if restart_path else None)
    wall0 -= stats.wall_offset
    out = Outputs(sim, run_dir, stats, wall0)
    t_end = c.time.end * d.t_c
    ck = c.checkpoint
    summary = {"scene": c.scene, "dim": c.dim, "n_particles": sim.n_global, "n_ranks": s.size,
               "version": __version__}
    loop0 = None
    steps0 = sim.step
    failure = None
    checkpoints = driver.CheckpointHandler(ck.every_steps, ck.every_minutes, out.checkpoint)
    sigterm = driver.SignalStop(checkpoints)
    sigterm.install()
    try:
        t0 = time.perf_counter()
        if restart_path is None:
            sim.forces()
            log.info("first force evaluation (includes any Numba compilation): %.1f s",
                     time.perf_counter() - t0)
        sim.dt, sim.dt_limit = sim.global_dt(check=restart_path is None)
        log.info("time step %.4g (binding limit: %s); limits acoustic/viscous/capillary/force "
                 "= %s", sim.dt, sim.dt_limit, " / ".join(f"{v:.3g}" for v in sim.limits))
        if restart_path is None:
            out.stats_row()
            out.snapshot()
        loop0 = time.perf_counter()
        steps0 = sim.step
        checkpoints.last = loop0
        end, max_steps = driver.EndTime(t_end), driver.MaxSteps(c.time.max_steps)
        loop = driver.Driver(
            sim, [end, max_steps],
            [driver.StatsHandler(c.time.stats_every, out.stats_row),
             driver.SnapshotHandler(out.snapshot), checkpoints, sigterm,
             driver.ProgressHandler(c.time.progress_seconds, _progress_line(sim, loop0, steps0, t_end),
                                    now=loop0)],
            driver.OutputTimes(c.time.output_every * d.t_c, t_end), s.root_decides)
        status = loop.run()
        if status != "completed" and s.is_root():
            log.warning("%s", status)
        stepped = sim.step > steps0 or restart_path is None
        if max_steps.reached(sim) and not end.reached(sim):
            log.info("stopped at time.max_steps = %d (t+ %.4f)%s", max_steps.max_steps, sim.t_plus,
                     "" if stepped else "; the checkpoint was already there, nothing to do")
            if stepped:         # a restart that takes no step has no forces to report
                out.stats_row()
        if ck.at_end and stepped and status == "completed":
            out.checkpoint()
    except Exception as exc:  # noqa: BLE001 - every failure takes the failure path below
        failure = exc
    finally:
        sigterm.uninstall()
    stats.close()
    if failure is None:
        return _finish(case, sim, s, run_dir, summary, status, wall0, loop0, steps0,
                       out.bytes, out.seconds, restart_path)
    # raises RankFailed (after this rank's own writes) where some ranks did not join
    status, failure = _fail(failure, sim, out, s, run_dir, summary)
    with s.watchdog("the summary of the failed run"):
        _finish(case, sim, s, run_dir, summary, status, wall0, loop0, steps0,
                out.bytes, out.seconds, restart_path)
    raise failure


def _fail(exc, sim, out, s, run_dir, summary):
    """The failure path that every rank leaves (:mod:`parsph.decomposition.failure`).

    A failing check is raised on every rank at once; any other exception may be
    this rank's alone, the others waiting in a collective. So first the ranks
    that failed join (point-to-point, a few seconds at most). All of them: the
    diagnostic snapshot is written together and the failure is a
    :class:`RunFailed` on every rank. Some only: this rank writes its own
    fields and summary.json alone and raises :class:`RankFailed`, for the CLI
    to abort the job.

    Returns
    -------
    (status, RunFailed) for the summary and for the caller to raise.
    """
    failed = s.join_failure()
    where = f"at step {sim.step} (t+ {sim.t_plus:.4f})"
    if len(failed) < s.size:
        missing = [r for r in range(s.size) if r not in failed]
        traceback.print_exception(exc)
        msg = f"failed {where}: {type(exc).__name__}: {exc}"
        try:
            path = out.local_diagnostic()
            fields = f"its fields are in {os.path.relpath(path, run_dir)}"
        except Exception as err:  # noqa: BLE001 - on the way out: report, do not mask
            path, fields = None, f"its fields could not be written ({err})"
        try:
            rundir.write_summary(run_dir, {**summary, "status": f"failed: rank {s.rank} {msg}",
                                           "failed_ranks": failed, "steps": sim.step,
                                           "t_end_plus": sim.t_plus, "diagnostic": path}, True)
        except OSError as err:
            fields += f"; summary.json could not be written ({err.strerror or err})"
        raise RankFailed(f"{where}, {type(exc).__name__}; {fields}; rank(s) "
                         f"{', '.join(map(str, missing))} did not join the failure path within "
                         f"{s.JOIN_SECONDS:g} s (waiting in a collective)", failed) from exc
    if not isinstance(exc, RunFailed):
        # the same exception on every rank, e.g. a full disk: a failed run, said once
        if s.is_root() and not isinstance(exc, OSError):
            log.error("%s", "".join(traceback.format_exception(exc)).rstrip())
        every = " on every rank" if s.size > 1 else ""
        wrapped = RunFailed(f"{type(exc).__name__}{every} {where}: {exc}")
        wrapped.__cause__ = exc
        exc = wrapped
    with s.watchdog("the diagnostic snapshot of the failed run"):
        try:
            path = out.diagnostic()
            fields = f"the fields of that step are in {os.path.relpath(path, run_dir)}"
        except OSError as err:
            fields = f"the fields of that step could not be written ({err})"
    if s.is_root():
        log.error("run failed: %s; %s, the last checkpoint (if any) holds the last checked state",
                  exc, fields)
    return f"failed: {exc}", exc


def _finish(case, sim, s, run_dir, summary, status, wall0, loop0, steps0, io_bytes,
            io_seconds, restart_path):
    """Global run facts into summary.json (collective: every rank calls it)."""
    d = case.derived
    wall = time.perf_counter() - wall0
    loop_wall = max(time.perf_counter() - (loop0 or wall0), 1e-12)
    timed = sim.step - steps0 if loop0 else 0
    summary.update({
        "steps": sim.step, "t_end_plus": sim.t / d.t_c, "wall_seconds": wall,
        "particle_steps_per_second": timed * sim.n_global / loop_wall,
        "pair_interactions_per_step": s.total(getattr(sim, "n_pairs", 0)),
        "support_pairs_per_step": s.total(sim.n_support),
        "neighbour_builds": sim.n_builds,
        "array_bytes_per_rank_max": int(s.max([sum(sim.memory_bytes().values())])[0]),
        "timers_seconds": {k: float(s.max([v])[0]) for k, v in sim.timers.items()},
        "snapshot_bytes": io_bytes, "snapshot_write_seconds": io_seconds,
        "stages": sim.pipeline.describe(), "snapshots": sim.n_out, "status": status,
        "nodes": host.nodes(s.allgather_objects(host.this_node()))})
    summary.update(sim.accuracy())
    if restart_path:
        summary["restarted_from"] = restart_path
    rundir.write_summary(run_dir, summary, s.is_root())
    if io_bytes:
        log.info("snapshots: %.3g MB written at %.3g MB/s", io_bytes / 1e6,
                 io_bytes / 1e6 / max(io_seconds, 1e-9))
    log.info("done: %d steps to t+ %.4f in %s (%.3g particle-steps/s)", summary["steps"],
             summary["t_end_plus"], _hms(summary["wall_seconds"]), summary["particle_steps_per_second"])
    return summary


def _hms(seconds):
    seconds = int(round(seconds))
    h, rem = divmod(seconds, 3600)
    m, sec = divmod(rem, 60)
    return f"{h:d}:{m:02d}:{sec:02d}" if h else f"{m:d}:{sec:02d}"
