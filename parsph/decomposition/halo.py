"""Ghost particles: selection at a rebuild, exchange, and per-stage refresh.

Ghost layout on a rank: [owned | ghosts from the right neighbour | ghosts
from the left neighbour]. Rank 0's particles near x = 0 reach its left
neighbour (rank P-1) shifted by +L, rank P-1's near x = L reach rank 0
shifted by -L; with one rank both are the rank's own particles. Messages
are packed float64 buffers, sent with nonblocking Isend/Irecv, one per
direction (tags: 0 leftwards, 1 rightwards).
"""
from dataclasses import dataclass

import numpy as np
from mpi4py import MPI

from ..particles import GHOST, gather_rows, unpack_rows

TAG_LEFTWARDS, TAG_RIGHTWARDS = 0, 1


@dataclass
class HaloPlan:
    to_left: np.ndarray        # owned indices sent to the left neighbour
    to_right: np.ndarray
    shift_left: float          # added to x of what goes left (+L from rank 0)
    shift_right: float
    n_from_right: int = 0
    n_from_left: int = 0


def select(parts, x_lo, x_hi, width, L, rank, size):
    """The owned particles within ``width`` of each face."""
    x0 = parts.x[:parts.n_owned, 0]
    to_left = np.flatnonzero(x0 < x_lo + width)
    to_right = np.flatnonzero(x0 >= x_hi - width)
    return HaloPlan(to_left=to_left, to_right=to_right,
                    shift_left=L if rank == 0 else 0.0,
                    shift_right=-L if rank == size - 1 else 0.0)


def _columns(parts, names, index, shift):
    """The rows ``index`` of the named fields as one float64 buffer (x shifted)."""
    srcs = [getattr(parts, name) for name in names]
    srcs = [a.reshape(len(a), -1) for a in srcs]
    out = np.empty((len(index), sum(a.shape[1] for a in srcs)))
    c = 0
    for name, src in zip(names, srcs):
        gather_rows(src, index, out, c, shift, name == "x")
        c += src.shape[1]
    return out


def _width(parts, name):
    arr = getattr(parts, name)
    return 1 if arr.ndim == 1 else arr.shape[1]


# what this rank has sent: point-to-point messages and bytes (the planner's check)
TRAFFIC = {"messages": 0, "bytes": 0}


def _swap(comm, send_left, send_right, n_from_right, n_from_left, ncol, left, right):
    """Both directions at once; returns (from_right, from_left) buffers."""
    TRAFFIC["messages"] += 2
    TRAFFIC["bytes"] += send_left.nbytes + send_right.nbytes
    from_right = np.empty((n_from_right, ncol))
    from_left = np.empty((n_from_left, ncol))
    reqs = [comm.Irecv(from_right, source=right, tag=TAG_LEFTWARDS),
            comm.Irecv(from_left, source=left, tag=TAG_RIGHTWARDS),
            comm.Isend(send_left, dest=left, tag=TAG_LEFTWARDS),
            comm.Isend(send_right, dest=right, tag=TAG_RIGHTWARDS)]
    MPI.Request.Waitall(reqs)
    return from_right, from_left


def exchange(comm, parts, plan, left, right):
    """New ghosts (x, v, phase, id) from the neighbours, per ``plan``."""
    counts = np.array([len(plan.to_left), len(plan.to_right)], np.int64)
    got_r = np.empty(2, np.int64)
    got_l = np.empty(2, np.int64)
    reqs = [comm.Irecv(got_r, source=right, tag=TAG_LEFTWARDS),
            comm.Irecv(got_l, source=left, tag=TAG_RIGHTWARDS),
            comm.Isend(counts, dest=left, tag=TAG_LEFTWARDS),
            comm.Isend(counts, dest=right, tag=TAG_RIGHTWARDS)]
    MPI.Request.Waitall(reqs)
    plan.n_from_right = int(got_r[0])     # what the right neighbour sends leftwards
    plan.n_from_left = int(got_l[1])      # what the left neighbour sends rightwards
    send_l = _columns(parts, GHOST, plan.to_left, plan.shift_left)
    send_r = _columns(parts, GHOST, plan.to_right, plan.shift_right)
    fr, fl = _swap(comm, send_l, send_r, plan.n_from_right, plan.n_from_left,
                   send_l.shape[1], left, right)
    parts.set_ghosts(unpack_rows(np.concatenate([fr, fl]), GHOST, parts.dim))


def refresh(comm, parts, plan, names, left, right):
    """Copy the owners' current values of ``names`` into the ghost slots."""
    if plan is None or not names:
        return
    send_l = _columns(parts, names, plan.to_left, plan.shift_left)
    send_r = _columns(parts, names, plan.to_right, plan.shift_right)
    ncol = send_l.shape[1]
    fr, fl = _swap(comm, send_l, send_r, plan.n_from_right, plan.n_from_left, ncol, left, right)
    buf = np.concatenate([fr, fl])
    n0 = parts.n_owned
    c = 0
    for name in names:
        w = _width(parts, name)
        arr = getattr(parts, name)
        vals = buf[:, c:c + w]
        if arr.ndim == 1:
            arr[n0:] = vals[:, 0].astype(arr.dtype)
        else:
            arr[n0:] = vals
        c += w
