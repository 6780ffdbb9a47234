"""The run loop: a small driver, stop conditions, and output handlers on cadences.

After the model of Dedalus' solver and evaluator: the :class:`Driver` steps the
simulation while no stop condition holds; after each step every handler is
asked whether it is due (on a step count, a simulated time or a wall-clock
interval) and, if so, does its one job. Handlers are independent and each
testable alone; none of them touches MPI directly.

Wall-clock decisions (checkpoint every M minutes, SIGTERM) must fall on the
same step on every rank: every ``DECIDE_EVERY`` steps the driver gathers the
handlers' local wall-clock flags and lets rank 0 decide for all, in one
broadcast (:meth:`parsph.decomposition.slabs.Slabs.root_decides`).

Order of the handlers after a step, as registered by ``simulation.run``:
stats (every N steps and at output times), snapshots (at output times),
checkpoints (every N steps or M minutes), the signal stop (checkpoint, then
stop), progress (every S seconds).
"""
import logging
import math
import signal
import threading
import time

log = logging.getLogger("parsph.run")

DECIDE_EVERY = 10
# fractional slack when comparing simulated times (output times, the end)
TIME_EPS = 1e-12


class Stop(Exception):
    """Raised by a handler to end the run after this step (message: the status)."""


class EndTime:
    """Stop condition: the simulated time has reached ``t_end``."""

    def __init__(self, t_end):
        self.t_end = t_end

    def reached(self, sim):
        return sim.t >= self.t_end * (1 - TIME_EPS)


class MaxSteps:
    """Stop condition: ``max_steps`` steps taken (None: no limit)."""

    def __init__(self, max_steps):
        self.max_steps = max_steps if max_steps is not None else 10 ** 12

    def reached(self, sim):
        return sim.step >= self.max_steps


class OutputTimes:
    """Simulated times 0, dt_out, 2 dt_out, ... up to t_end; the driver clips
    each step so that it lands on the next one exactly."""

    def __init__(self, dt_out, t_end):
        self.dt_out, self.t_end = dt_out, t_end

    def next_after(self, n_done):
        return min(n_done * self.dt_out, self.t_end)

    def n_done_at(self, t):
        """Outputs of this cadence at or before ``t`` (0 included): the ``n_done``
        whose next output lies after ``t``."""
        return int(math.floor(t / self.dt_out * (1 + TIME_EPS))) + 1


class Handler:
    """A job after a step: ``due(sim, ctx)`` says whether, ``fire(sim, ctx)`` does it.

    ``ctx`` holds what the driver knows about this step: ``reached`` (an output
    time was reached), ``decided`` (rank 0's wall-clock flags, by handler
    name; empty between decisions) and ``now`` (perf_counter).
    """

    name = "handler"

    def wall_flag(self, now):
        """This rank's wall-clock wish (only rank 0's counts); None: no wish."""
        return None

    def due(self, sim, ctx):
        return False

    def fire(self, sim, ctx):
        pass

    def after_step(self, sim, ctx):
        if self.due(sim, ctx):
            self.fire(sim, ctx)


class StatsHandler(Handler):
    """One stats.csv row every ``every_steps`` steps and at each output time."""

    name = "stats"

    def __init__(self, every_steps, write_row):
        self.every_steps = every_steps
        self.write_row = write_row

    def due(self, sim, ctx):
        return sim.step % self.every_steps == 0 or ctx["reached"]

    def fire(self, sim, ctx):
        self.write_row()


class SnapshotHandler(Handler):
    """A snapshot at each output time (``write`` does the collective write)."""

    name = "snapshots"

    def __init__(self, write):
        self.write = write

    def due(self, sim, ctx):
        return ctx["reached"]

    def fire(self, sim, ctx):
        self.write()


class CheckpointHandler(Handler):
    """A checkpoint every ``every_steps`` steps and/or every ``every_minutes`` of wall time."""

    name = "checkpoint"

    def __init__(self, every_steps, every_minutes, write, now=None):
        self.every_steps = every_steps
        self.every_seconds = None if every_minutes is None else 60.0 * every_minutes
        self.write = write
        self.last = time.perf_counter() if now is None else now
        self.wrote_at = None      # the step of the last checkpoint written

    def wall_flag(self, now):
        return self.every_seconds is not None and now - self.last >= self.every_seconds

    def due(self, sim, ctx):
        by_steps = self.every_steps is not None and sim.step % self.every_steps == 0
        return by_steps or bool(ctx["decided"].get(self.name))

    def fire(self, sim, ctx):
        self.write()
        self.wrote_at = sim.step
        self.last = time.perf_counter()


class SignalStop(Handler):
    """SIGTERM (Slurm's warning before the time limit, or a kill) or SIGUSR1 ends
    the run at the next decision step with a checkpoint, so nothing is lost.

    SIGUSR1 is for ``mpirun``: Open MPI's mpirun forwards it to the ranks as it
    is, while a SIGTERM sent to mpirun itself kills the ranks one second later
    (``odls_base_sigkill_timeout``), before a decision step comes round."""

    name = "signal"
    SIGNALS = (signal.SIGTERM, signal.SIGUSR1)

    def __init__(self, checkpoints):
        self.checkpoints = checkpoints
        self.caught = []
        self._old = {}

    def install(self):
        if threading.current_thread() is threading.main_thread():
            for sig in self.SIGNALS:
                self._old[sig] = signal.signal(sig, lambda signum, frame: self.caught.append(signum))

    def uninstall(self):
        for sig, old in self._old.items():
            signal.signal(sig, old)
        self._old = {}

    def wall_flag(self, now):
        return bool(self.caught)

    def due(self, sim, ctx):
        return bool(ctx["decided"].get(self.name))

    def fire(self, sim, ctx):
        if self.checkpoints.wrote_at != sim.step:
            self.checkpoints.fire(sim, ctx)
        raise Stop(f"interrupted by {signal.Signals(self.caught[0]).name} at step {sim.step} "
                   f"(t+ {sim.t_plus:.4f}); "
                   "continue with --restart latest")


class ProgressHandler(Handler):
    """A progress line every ``every_seconds`` of wall time (log only: no collective)."""

    name = "progress"

    def __init__(self, every_seconds, line, now=None):
        self.every_seconds = every_seconds
        self.line = line
        self.last = time.perf_counter() if now is None else now

    def due(self, sim, ctx):
        return ctx["now"] - self.last >= self.every_seconds

    def fire(self, sim, ctx):
        self.last = ctx["now"]
        log.info("%s", self.line())


class Driver:
    """Steps ``sim`` until a stop condition holds; handlers after each step.

    ``sim`` needs ``t``, ``step``, ``dt``, ``n_out``, ``advance(dt)`` and
    ``global_dt()``; ``decide(flags)`` is rank 0's decision for every rank.
    """

    def __init__(self, sim, stops, handlers, outputs, decide):
        self.sim = sim
        self.stops = stops
        self.handlers = handlers
        self.outputs = outputs
        self.decide = decide

    def stopped(self):
        return any(s.reached(self.sim) for s in self.stops)

    def step(self):
        """One step and its handlers; raises :class:`Stop` when a handler ends the run."""
        sim = self.sim
        t_next = self.outputs.next_after(sim.n_out)
        sim.advance(min(sim.dt, t_next - sim.t))
        sim.dt, sim.dt_limit = sim.global_dt()
        now = time.perf_counter()
        decided = {}
        if sim.step % DECIDE_EVERY == 0:
            wishes = {h.name: h.wall_flag(now) for h in self.handlers}
            wishes = {k: bool(v) for k, v in wishes.items() if v is not None}
            if wishes:
                decided = self.decide(wishes)
        ctx = {"reached": sim.t >= t_next * (1 - TIME_EPS), "decided": decided, "now": now}
        for h in self.handlers:
            h.after_step(sim, ctx)

    def run(self):
        """Step until a stop condition; returns the status ('completed' or a Stop's message)."""
        while not self.stopped():
            try:
                self.step()
            except Stop as exc:
                return str(exc)
        return "completed"
