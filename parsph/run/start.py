"""A run's set-up: a fresh start or the continuation of a checkpoint.

:func:`start` prepares the run directory (or finds the checkpoint of
``--restart``, checking that it was written by the same case and derived
rules), builds the :class:`parsph.simulation.Simulation` and logs what it
runs with.
"""
import logging
import os

from ..case import Case, derived_changes, stored_tree
from ..health import past_stability
from ..io import checkpoint, rundir, snapshot
from ..simulation import RELAX_ITERATIONS, Simulation
from . import driver

log = logging.getLogger("parsph.run")


def start(case, slabs, run_dir, overwrite, restart):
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
    stored = stored_tree(text=state["case"])
    old = Case.from_stored(state["case"])
    # the input (derived values re-derived by today's rules are compared next)
    same_input = (old.scene, old.dim, old.resolution, old.flow, old.params) == \
        (case.scene, case.dim, case.resolution, case.flow, case.params)
    if not same_input:
        raise checkpoint.CheckpointError(
            f"--restart: checkpoint {path!r} was written by a different case "
            "(scene, dim, flow, resolution or the scene's block differ); only time, output and "
            "checkpoint keys may change")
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


def log_start(sim, restart_path):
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
    if sim.settle is not None:
        it, before, after = sim.settle
        log.info("two sizes: the start settled beside the size boundaries in %d iterations, "
                 "density error there %.2f %% -> %.2f %%", it, 100 * before, 100 * after)
    if sim.refinement is not None and s.is_root():
        log.warning("resolution.fine_zone 'interface': the band of fine particles follows the "
                    "interface by splits and merges, each relaxed for up to %d force "
                    "evaluations; density errors beside new particles can pass "
                    "flow.density_error_target (experimental: docs/method.md, 'Refinement that "
                    "follows the interface')", RELAX_ITERATIONS)
    for key, value, stable in past_stability(c.time):
        if s.is_root():
            log.warning("time.%s = %g is past its stability limit %g: expect the run to fail",
                        key, value, stable)
