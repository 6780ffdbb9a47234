"""Migration: particles that left their slab move to their new owner with every field.

One ``Alltoallv`` of packed float64 rows of every carried field
(:data:`parsph.particles.CARRIED`; ids are exact in float64 up to 2^53), so
slab faces that moved by a load balance are handled by the same code as the few particles that cross a face.
"""
import numpy as np
from mpi4py import MPI

from ..particles import CARRIED, pack_rows, unpack_rows, width


def pack(parts, index):
    return pack_rows({n: getattr(parts, n) for n in CARRIED}, CARRIED, index, parts.dim)


def unpack(buf, dim):
    return unpack_rows(buf, CARRIED, dim)


def migrate(comm, parts, dest):
    """Send each owned particle to rank ``dest[i]``; keep the ones that stay."""
    size, rank = comm.Get_size(), comm.Get_rank()
    if size == 1:
        return 0
    order = np.argsort(dest, kind="stable")
    counts = np.bincount(dest, minlength=size)
    leaving = order[dest[order] != rank]
    staying = np.flatnonzero(dest == rank)
    send_counts = counts.copy()
    send_counts[rank] = 0
    recv_counts = np.empty(size, np.int64)
    comm.Alltoall(send_counts.astype(np.int64), recv_counts)
    ncol = sum(width(n, parts.dim) for n in CARRIED)
    sendbuf = pack(parts, leaving) if len(leaving) else np.empty((0, ncol))
    recvbuf = np.empty((int(recv_counts.sum()), ncol))
    sc = send_counts * ncol
    rc = recv_counts * ncol
    comm.Alltoallv([sendbuf, (sc, _displ(sc)), MPI.DOUBLE],
                   [recvbuf, (rc, _displ(rc)), MPI.DOUBLE])
    parts.keep(staying)
    if len(recvbuf):
        parts.append_owned(unpack(recvbuf, parts.dim))
    return len(leaving)


def _displ(counts):
    return np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
