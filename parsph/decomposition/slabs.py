"""Slabs of the periodic box along x, one per rank; the communicator's owner.

Rank r owns the particles with x in [bounds[r], bounds[r+1]). Ghosts are
copies of the particles within the halo width of each face, from the
neighbouring ranks, across the periodic wrap too (shifted by +-L); with one
or two ranks the neighbour may be the rank itself and the same code runs.
The neighbour search therefore sees x as non-periodic (ghosts supply the
wrap) and y, z as periodic (minimum image), on every rank count.

Halo width = kernel support 2h + Verlet skin: a neighbour list built at
step n stays valid until two particles may have closed in by the skin (see
:mod:`parsph.simulation`), so ghosts are re-selected and particles migrate
only when the list is rebuilt; in between, ghost fields are refreshed.

Ownership, ghosts and migration are bit-for-bit independent of the rank
count: every rank computes each particle's sums over the same neighbours in
the same order (sorted by global id), from the same positions.
"""
import logging
import time

import numpy as np
from mpi4py import MPI

from ..kernels.cells import cell_order
from ..kernels.reductions import column_abs_max, quantised_column_sums
from . import balance, failure, halo, migration

log = logging.getLogger("parsph.decomposition")


class DecompositionError(RuntimeError):
    """A decomposition that cannot work for this case (message for the user)."""


class Slabs:
    """Slab ownership, ghosts, migration and global reductions for one communicator.

    Parameters
    ----------
    comm : mpi4py communicator (the CLI passes COMM_WORLD, tests COMM_SELF or a split)
    case : parsph.case.Case
    skin : float
        Verlet skin added to the kernel support for the halo width.
    """

    @classmethod
    def serial(cls, case):
        """One process on its own (MPI.COMM_SELF)."""
        return cls(MPI.COMM_SELF, case)

    def __init__(self, comm, case, imbalance_threshold=0.1):
        self.comm = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.dim = case.dim
        self.L = case.derived.L
        self.halo = 2.0 * case.derived.h_max + case.derived.skin      # the largest support
        self.imbalance_threshold = imbalance_threshold
        max_ranks = balance.max_slabs(self.L, self.halo)
        if self.size > max_ranks:
            raise DecompositionError(
                f"{self.size} ranks need slabs of width {self.L / self.size:.4g}, below the halo "
                f"width {self.halo:.4g} (2h + skin); this case runs on at most {max_ranks} ranks")
        self.bounds = np.linspace(0.0, self.L, self.size + 1)
        self.left = (self.rank - 1) % self.size
        self.right = (self.rank + 1) % self.size
        self.plan = None                    # ghost send lists of the current build
        self.comm_seconds = 0.0
        self.imbalance = 0.0
        self.reached = 0.0                  # the imbalance right after the last rebalance

    @property
    def x_lo(self):
        return float(self.bounds[self.rank])

    @property
    def x_hi(self):
        return float(self.bounds[self.rank + 1])

    # -- geometry for the neighbour search -------------------------------------------
    def search_box(self):
        """(lo, length, periodic) of the region the owned particles and ghosts fill."""
        lo = np.zeros(self.dim)
        length = np.full(self.dim, self.L)
        periodic = np.ones(self.dim, np.bool_)
        lo[0] = self.x_lo - self.halo
        length[0] = (self.x_hi - self.x_lo) + 2.0 * self.halo
        periodic[0] = False
        return lo, length, periodic

    # -- rebuild: wrap, balance, migrate, ghosts ----------------------------------------
    def wrap(self, x):
        """Put positions back into the periodic box [0, L)^dim."""
        np.mod(x, self.L, out=x)
        x[x >= self.L] -= self.L        # np.mod can return L for tiny negatives

    def owner_of(self, x0):
        """Rank owning each x coordinate under the current bounds."""
        return np.clip(np.searchsorted(self.bounds, x0, side="right") - 1, 0, self.size - 1)

    def rebuild(self, parts, wrap=True, work=None, rebalance=True):
        """At a neighbour-list rebuild: wrap, rebalance if needed, migrate, sort, new ghosts.

        The owned particles are put in cell order (:func:`parsph.kernels.cells.cell_order`)
        for memory locality; sums run in neighbour-id order, so results do not
        depend on the local order.

        ``wrap=False`` (the first build after a restart) leaves positions as they
        are, so that a restarted run repeats the uninterrupted one bit for bit.
        ``work`` (one weight per owned particle, its pair count in the last list)
        makes the balancer measure and level the pairs per rank instead of the
        particles; the faces never change a result (sums run in id order).
        ``rebalance=False`` keeps the faces and the measured imbalance (the second
        pass after the refinement that follows the interface, adaptive.py).
        """
        t0 = time.perf_counter()
        parts.drop_ghosts()
        if wrap:
            self.wrap(parts.x)
        x0 = parts.x[:parts.n_owned, 0]
        if rebalance and work is None:
            self.imbalance = _spread(self.comm.allgather(parts.n_owned))
        elif rebalance:
            work = np.asarray(work, dtype=np.float64)
            self.imbalance = self._work_imbalance(x0, work)
        moved = False
        if rebalance and self.size > 1 and balance.should_rebalance(
                self.imbalance, self.imbalance_threshold, self.reached):
            new = balance.equal_count_bounds(self.comm, x0, self.L, self.halo, weights=work)
            log.info("load balance: %s imbalance %.1f %% > %.0f %%; slab faces moved",
                     "particle" if work is None else "pair", 100 * self.imbalance,
                     100 * self.imbalance_threshold)
            self.bounds = new
            moved = True
            if work is not None:
                # what the balancer could reach: no new attempt until the flow drifts past it
                self.reached = self._work_imbalance(x0, work)
        migration.migrate(self.comm, parts, self.owner_of(parts.x[:, 0]))
        if moved and work is None:
            self.reached = _spread(self.comm.allgather(parts.n_owned))
        lo, length, _ = self.search_box()
        parts.keep(cell_order(parts.x, lo, length, self.halo))
        self.plan = halo.select(parts, self.x_lo, self.x_hi, self.halo, self.L,
                                self.rank, self.size)
        halo.exchange(self.comm, parts, self.plan, self.left, self.right)
        self.comm_seconds += time.perf_counter() - t0

    def _work_imbalance(self, x0, work):
        """max over the slabs of their summed ``work`` / its mean - 1, each particle
        counted in the slab the current faces give it."""
        local = np.bincount(self.owner_of(x0), weights=work, minlength=self.size)
        loads = np.empty_like(local)
        self.comm.Allreduce(local, loads, op=MPI.SUM)
        return _spread(loads)

    def refresh(self, parts, names):
        """Update the named fields of the ghosts from their owners."""
        t0 = time.perf_counter()
        halo.refresh(self.comm, parts, self.plan, names, self.left, self.right)
        self.comm_seconds += time.perf_counter() - t0

    # -- global reductions -------------------------------------------------------------
    def min(self, values):
        return self._reduce(values, MPI.MIN)

    def max(self, values):
        return self._reduce(values, MPI.MAX)

    def sum(self, values):
        return self._reduce(values, MPI.SUM)

    def _reduce(self, values, op):
        arr = np.ascontiguousarray(values, dtype=np.float64)
        if self.size == 1:
            return arr.copy()
        out = np.empty_like(arr)
        self.comm.Allreduce(arr, out, op=op)
        return out

    def exact_sum(self, values, bits=36):
        """Column sums of ``values`` (n, k) over all ranks, independent of the decomposition.

        Each value is rounded to a multiple of a power of two 2^-bits below the
        column's global max |value| and the integers are summed: integer addition
        is associative, so the result is the same on any rank count (to
        2^-bits relative to the largest term; |terms| <= 2^36 keeps int64 exact
        for up to 2^26 particles per rank).
        """
        values = np.atleast_2d(np.ascontiguousarray(values, np.float64))
        gmax = self.max(column_abs_max(values))
        expo = np.where(gmax > 0, np.ceil(np.log2(np.where(gmax > 0, gmax, 1.0))), 0.0)
        scale = np.ldexp(1.0, (expo - bits).astype(int))
        q = quantised_column_sums(values, scale)
        if self.size > 1:
            out = np.empty_like(q)
            self.comm.Allreduce(q, out, op=MPI.SUM)
            q = out
        return q.astype(np.float64) * scale

    def allgather(self, values):
        """The ``values`` (1D) of every rank, concatenated in rank order."""
        arr = np.ascontiguousarray(values, dtype=np.float64).ravel()
        if self.size == 1:
            return arr.copy()
        out = np.empty(arr.size * self.size)
        self.comm.Allgather(arr, out)
        return out

    def allgather_objects(self, obj):
        """A small Python object of every rank, as a list in rank order."""
        return [obj] if self.size == 1 else self.comm.allgather(obj)

    def root_decides(self, obj):
        """Rank 0's ``obj`` on every rank (e.g. its clock and signal flags)."""
        return obj if self.size == 1 else self.comm.bcast(obj, root=0)

    def barrier(self):
        if self.size > 1:
            self.comm.Barrier()

    def total(self, n):
        return int(self.comm.allreduce(int(n), op=MPI.SUM))

    def is_root(self):
        return self.rank == 0

    # -- the failure path (:mod:`parsph.decomposition.failure`) --------------------------
    JOIN_SECONDS = failure.JOIN_SECONDS

    def join_failure(self, seconds=failure.JOIN_SECONDS):
        """The ranks that failed as this one did (point-to-point, no collective):
        all of them when the failure was global, e.g. a per-step check."""
        return failure.join(self.comm, seconds)

    def watchdog(self, what, seconds=failure.WRITE_SECONDS):
        """A ``with`` guard that aborts the job if the block hangs (failure path writes)."""
        return failure.Watchdog(self.comm, seconds, what)

    def abort(self, message, code=1):
        """Print ``message`` (one line) and end every rank of the communicator (MPI_Abort)."""
        failure.abort(self.comm, message, code)


def _spread(loads):
    """max(loads) / mean(loads) - 1 (0 for no load): the imbalance the balancer reads."""
    total = float(sum(loads))
    return float(max(loads)) / (total / len(loads)) - 1.0 if total else 0.0
