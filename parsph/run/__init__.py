"""One run: set-up, the loop, its outputs, and the way out of a failure.

:func:`run` is the small driver of Dedalus' kind: a
:class:`~parsph.run.driver.Driver` steps the simulation while no stop
condition holds, with output handlers on their cadences; the set-up is in
:mod:`.start`, the outputs in :mod:`.outputs`, the per-step checks in
:mod:`parsph.health`.
"""
import logging
import os
import time
import traceback

from .. import __version__
from ..health import RunFailed
from ..io import rundir, snapshot
from ..tools import host
from . import driver
from .outputs import Outputs, hms, progress_line
from .start import log_start, start

__all__ = ["run", "RunFailed", "RankFailed"]
log = logging.getLogger("parsph.run")


class RankFailed(RuntimeError):
    """An exception on some ranks only; the others did not join the failure
    path (:mod:`parsph.decomposition.failure`). This rank wrote what it could
    alone; the caller aborts the job. ``failed``: the ranks that failed; the
    exception itself is ``__cause__``."""

    def __init__(self, message, failed):
        super().__init__(message)
        self.failed = failed


def run(case, slabs, run_dir, overwrite=False, restart=None):
    """Run ``case`` to time.end (or max_steps); returns the summary dict.

    ``restart`` ('latest' or a checkpoint path) continues the run in ``run_dir``.
    The loop is a :class:`parsph.run.driver.Driver` with the handlers of this run.
    """
    c, d, s = case, case.derived, slabs
    wall0 = time.perf_counter()
    snapshot.require_parallel_hdf5(s)
    sim, restart_path = start(case, slabs, run_dir, overwrite, restart)
    log_start(sim, restart_path)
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
        sim.particle_steps = 0          # the throughput counts the loop's steps
        checkpoints.last = loop0
        end, max_steps = driver.EndTime(t_end), driver.MaxSteps(c.time.max_steps)
        loop = driver.Driver(
            sim, [end, max_steps],
            [driver.StatsHandler(c.time.stats_every, out.stats_row),
             driver.SnapshotHandler(out.snapshot), checkpoints, sigterm,
             driver.ProgressHandler(c.time.progress_seconds, progress_line(sim, loop0, t_end),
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
        return _finish(case, sim, s, run_dir, summary, status, wall0, loop0,
                       out.bytes, out.seconds, restart_path)
    # raises RankFailed (after this rank's own writes) where some ranks did not join
    status, failure = _fail(failure, sim, out, s, run_dir, summary)
    with s.watchdog("the summary of the failed run"):
        _finish(case, sim, s, run_dir, summary, status, wall0, loop0,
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


def _finish(case, sim, s, run_dir, summary, status, wall0, loop0, io_bytes,
            io_seconds, restart_path):
    """Global run facts into summary.json (collective: every rank calls it)."""
    d = case.derived
    wall = time.perf_counter() - wall0
    loop_wall = max(time.perf_counter() - (loop0 or wall0), 1e-12)
    timed = sim.particle_steps if loop0 else 0     # the loop's steps, each at its own count
    summary.update({
        "steps": sim.step, "t_end_plus": sim.t / d.t_c, "wall_seconds": wall,
        "particle_steps_per_second": timed / loop_wall,
        "pair_interactions_per_step": s.total(getattr(sim, "n_pairs", 0)),
        "support_pairs_per_step": s.total(sim.n_support),
        "neighbour_builds": sim.n_builds,
        "array_bytes_per_rank_max": int(s.max([sum(sim.memory_bytes().values())])[0]),
        "timers_seconds": {k: float(s.max([v])[0]) for k, v in sim.timers.items()},
        "snapshot_bytes": io_bytes, "snapshot_write_seconds": io_seconds,
        "stages": sim.pipeline.describe(), "snapshots": sim.n_out, "status": status,
        "nodes": host.nodes(s.allgather_objects(host.this_node()))})
    summary.update(sim.health.accuracy())
    if sim.refinement is not None:
        summary["refinement"] = {**sim.refinement.loop_state(),
                                 "relax_evaluations": sim.relax_evaluations}
        summary["n_particles_end"] = sim.n_global       # splits and merges change the count
    if restart_path:
        summary["restarted_from"] = restart_path
    rundir.write_summary(run_dir, summary, s.is_root())
    if io_bytes:
        log.info("snapshots: %.3g MB written at %.3g MB/s", io_bytes / 1e6,
                 io_bytes / 1e6 / max(io_seconds, 1e-9))
    log.info("done: %d steps to t+ %.4f in %s (%.3g particle-steps/s)", summary["steps"],
             summary["t_end_plus"], hms(summary["wall_seconds"]), summary["particle_steps_per_second"])
    return summary
