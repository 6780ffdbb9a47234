"""Migration: particles that left their slab move to their new owner with every field.

One ``Alltoallv`` of packed float64 rows (x, v, acc, x_build, phase, id: ids are
exact in float64 up to 2^53), so slab faces that moved by a load balance
are handled by the same code as the few particles that cross a face.
"""
import numpy as np
from mpi4py import MPI


def pack(parts, index):
    d = parts.dim
    n = len(index)
    buf = np.empty((n, 4 * d + 2))
    buf[:, 0:d] = parts.x[index]
    buf[:, d:2 * d] = parts.v[index]
    buf[:, 2 * d:3 * d] = parts.acc[index]
    buf[:, 3 * d:4 * d] = parts.x_build[index]
    buf[:, 4 * d] = parts.phase[index]
    buf[:, 4 * d + 1] = parts.id[index]
    return buf


def unpack(buf, dim):
    d = dim
    return {"x": buf[:, 0:d].copy(), "v": buf[:, d:2 * d].copy(), "acc": buf[:, 2 * d:3 * d].copy(),
            "x_build": buf[:, 3 * d:4 * d].copy(),
            "phase": buf[:, 4 * d].astype(np.int8), "id": buf[:, 4 * d + 1].astype(np.int64)}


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
    ncol = 4 * parts.dim + 2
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
