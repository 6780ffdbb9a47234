"""The failure path of a parallel run: who failed, and an abort where a rank cannot join.

A check that fails is decided on globally reduced values, so every rank
raises it at the same step; an exception (a bug, a write error, a signal
handler's error) may be raised on one rank only, while the others wait in
that step's next collective and never return from it. Neither case may end
in a collective that some ranks never reach: that is a hang that burns the
allocation.

So a failing rank first *joins*: it tells every other rank that it failed
(point-to-point, on a tag of its own, so no collective is involved) and
waits up to :data:`JOIN_SECONDS` for the same word from each of them. If
every rank failed, they know it, and the run can write its diagnostic
snapshot and summary collectively (guarded by a :class:`Watchdog`). If not,
the ranks that did not answer are busy elsewhere: the failing rank writes
what it can alone and aborts the communicator, naming itself and them.
"""
import sys
import threading
import time

from mpi4py import MPI

# far from the halo's tags (0, 1) and migration's
TAG = 31249
# how long a failing rank waits for the others: ranks are at most one step
# apart (every step ends in a global reduction), which takes well under this
JOIN_SECONDS = 3.0
# the failure path's collective writes (diagnostic snapshot, summary): a
# rank that has not finished them by then is stuck, and the job is aborted
WRITE_SECONDS = 60.0
POLL_SECONDS = 0.01


def join(comm, seconds=JOIN_SECONDS):
    """Tell every other rank of ``comm`` that this one failed; the ranks that said the same.

    Parameters
    ----------
    comm : mpi4py communicator
    seconds : float
        How long to wait for the others' word.

    Returns
    -------
    list of int
        The ranks (this one included) that reported a failure within
        ``seconds``, in order; all of them when every rank failed.
    """
    rank, size = comm.Get_rank(), comm.Get_size()
    if size == 1:
        return [0]
    others = [r for r in range(size) if r != rank]
    sends = [comm.isend(rank, dest=r, tag=TAG) for r in others]
    pending = {r: comm.irecv(source=r, tag=TAG) for r in others}
    joined = {rank}
    deadline = time.monotonic() + seconds
    while pending:
        for r, req in list(pending.items()):
            done, _ = req.test()
            if done:
                joined.add(r)
                del pending[r]
        if not pending or time.monotonic() > deadline:
            break
        time.sleep(POLL_SECONDS)
    if not pending:
        # every word arrived, so every rank posted its receives: the sends complete
        MPI.Request.Waitall(sends)
    return sorted(joined)


def abort(comm, message, code=1):
    """Print ``message`` (one line, as given) and abort every rank of ``comm``; does not return."""
    print(message, file=sys.stderr, flush=True)
    comm.Abort(code)


class Watchdog:
    """Aborts ``comm`` if the ``with`` block has not finished within ``seconds``.

    For the collective writes of the failure path: every rank joined, so they
    should finish; if one does not (a file system that hangs, a rank stuck in
    a write that failed on another), the timer thread aborts the job rather
    than let it hang.
    """

    def __init__(self, comm, seconds, what):
        self.comm, self.seconds, self.what = comm, seconds, what
        self._timer = None

    def _fire(self):
        abort(self.comm, f"parsph: rank {self.comm.Get_rank()}: {self.what} did not finish "
                         f"within {self.seconds:g} s; aborting all ranks")

    def __enter__(self):
        if self.comm.Get_size() > 1:
            self._timer = threading.Timer(self.seconds, self._fire)
            self._timer.daemon = True
            self._timer.start()
        return self

    def __exit__(self, *exc):
        if self._timer is not None:
            self._timer.cancel()
        return False
