"""Test-only fault injection (the fault suite, tests/faults): off unless
``PARSPH_TEST_INJECT_FAULT`` is set.

The variable holds one or more faults, separated by commas, each
``ACTION[:rank=R][:step=N]``; a fault fires once per process, on rank R (any
rank if not given), at the first of its points whose step is at least N (the
first such point if not given):

========  ==================  =====================================================
action    point               what it does
========  ==================  =====================================================
raise     start of a step     raises RuntimeError on that rank (an exception on one
                              rank only: the others wait in the step's collectives)
nan       start of a step     sets the velocity of the rank's first owned particle
                              to NaN (the next per-step check fails on every rank)
kill      checkpoint write    SIGKILL to the rank itself, its datasets written, the
                              file still ``.tmp`` (a job killed during a checkpoint)
enospc    snapshot write      OSError(ENOSPC) after the file is opened (a disk full)
========  ==================  =====================================================

Example: ``PARSPH_TEST_INJECT_FAULT="raise:rank=1:step=30"``. The name says
what it is so that nobody sets it by accident; a run with it set says so in
its log. The hook reads no MPI: its callers pass their rank.
"""
import errno
import os
import signal
import sys

ENV = "PARSPH_TEST_INJECT_FAULT"
POINTS = {"raise": "step", "nan": "step", "kill": "checkpoint", "enospc": "snapshot"}

_fired = set()


class FaultSpecError(ValueError):
    """A malformed ``PARSPH_TEST_INJECT_FAULT``."""


def parse(text):
    """The faults of ``text`` as a list of dicts (action, point, rank, step).

    Parameters
    ----------
    text : str
        The variable's value, e.g. ``"raise:rank=1:step=30"``.

    Returns
    -------
    list of dict
    """
    out = []
    for item in filter(None, (s.strip() for s in (text or "").split(","))):
        action, *keys = item.split(":")
        if action not in POINTS:
            raise FaultSpecError(f"{ENV}: unknown fault {action!r} in {item!r}; "
                                 f"known: {', '.join(POINTS)}")
        fault = {"action": action, "point": POINTS[action], "rank": None, "step": None,
                 "text": item}
        for kv in keys:
            k, _, v = kv.partition("=")
            if k not in ("rank", "step") or not v.lstrip("-").isdigit():
                raise FaultSpecError(f"{ENV}: {kv!r} in {item!r}; allowed: rank=R, step=N")
            fault[k] = int(v)
        out.append(fault)
    return out


def active():
    """The faults set for this process (empty: the ordinary case)."""
    return parse(os.environ.get(ENV, ""))


def reset():
    """Forget which faults fired: the warm-up's steps on rank 0 are not the run's."""
    _fired.clear()


def _due(point, rank, step):
    for k, f in enumerate(active()):
        if f["point"] != point or k in _fired:
            continue
        if f["rank"] is not None and f["rank"] != rank:
            continue
        if f["step"] is not None and (step is None or step < f["step"]):
            continue
        _fired.add(k)
        # said at the moment it fires: the suite times the exit from this line
        print(f"parsph: test hook: injecting {f['text']!r} on rank {rank} at step {step}",
              file=sys.stderr, flush=True)
        return f
    return None


def at_step(rank, step, parts):
    """The start of a step (:meth:`parsph.simulation.Simulation.advance`)."""
    f = _due("step", rank, step)
    if f is None:
        return
    if f["action"] == "raise":
        raise RuntimeError(f"injected fault ({ENV}={f['text']!r}) on rank {rank} at step {step}")
    if parts.n_owned:
        parts.v[0, 0] = float("nan")


def at_write(point, rank, step, path):
    """Inside a snapshot or checkpoint write (:func:`parsph.io.snapshot.write_snapshot`),
    after the file is opened: a disk full (OSError) or a kill."""
    f = _due(point, rank, step)
    if f is None:
        return
    if f["action"] == "kill":
        os.kill(os.getpid(), signal.SIGKILL)
    raise OSError(errno.ENOSPC, f"{os.strerror(errno.ENOSPC)} (injected: {ENV}={f['text']!r})",
                  path)
