"""Slabs of the periodic box along x, one per rank; the communicator's owner.

Each rank owns the particles with x in [x_lo, x_hi). On one rank the slab
is the whole box and the neighbour search wraps x by the minimum image, so
no ghosts are needed. Multi-rank halo exchange and migration are the subject
of the decomposition issue; until then more than one rank stops at start-up
with a clear message.
"""
import numpy as np
from mpi4py import MPI


class DecompositionError(RuntimeError):
    """A decomposition that cannot work for this case (message for the user)."""


class Slabs:
    """Slab ownership, ghosts and global reductions for one communicator."""

    def __init__(self, comm, case):
        self.comm = comm
        self.rank = comm.Get_rank()
        self.size = comm.Get_size()
        self.dim = case.dim
        self.L = case.derived.L
        self.halo = 2.0 * case.derived.h          # kernel support
        if self.size > 1:
            raise DecompositionError(
                f"this build runs on one rank only (got {self.size}); "
                "run without mpirun or with -n 1")
        self.x_lo, self.x_hi = 0.0, self.L

    # -- geometry for the neighbour search -------------------------------------------
    def search_box(self):
        """(lo, length, periodic) of the region this rank's particles and ghosts fill."""
        lo = np.zeros(self.dim)
        length = np.full(self.dim, self.L)
        periodic = np.ones(self.dim, np.bool_)
        return lo, length, periodic

    # -- per-step particle bookkeeping -------------------------------------------------
    def wrap(self, x):
        """Put positions back into the periodic box [0, L)^dim."""
        np.mod(x, self.L, out=x)
        x[x >= self.L] -= self.L        # np.mod can return L for tiny negatives

    def migrate(self, parts):
        """Hand particles that left the slab to their new owner (none on one rank)."""
        return 0

    def exchange_ghosts(self, parts):
        """Rebuild this rank's ghosts from the neighbours (none on one rank)."""
        return 0

    def refresh(self, parts, names):
        """Update the named fields of the ghosts (nothing on one rank)."""
        return None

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

    def total(self, n):
        return int(self.comm.allreduce(int(n), op=MPI.SUM))

    def any(self, flag):
        return bool(self.comm.allreduce(bool(flag), op=MPI.LOR))

    def is_root(self):
        return self.rank == 0
