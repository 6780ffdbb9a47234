"""Checkpoints and restart on any number of ranks.

``RUN_DIR/checkpoints/ckpt_SSSSSSSSS.h5`` holds every particle's carried
fields (x, v, acc, x_build, phase, id) and the loop state as attributes (t, step,
dt, dt_limit, travel, n_out, the resolved case). It is written collectively
like a snapshot, to ``<name>.tmp`` first and renamed when complete, so a
crash during a write never damages the last good checkpoint; only the last
``keep`` are kept.

On restart each rank reads an equal contiguous share of the rows and the
decomposition's migration then sends every particle to its owner, so the
rank count may differ from the run that wrote the file.
"""
import logging
import os
import re

import h5py
import numpy as np

from ..particles import CARRIED
from . import communicator
from .snapshot import write_snapshot

# a checkpoint of a run without the transport velocity may lack acc_tv (zero
# then), one written before particles had sizes its level (0: one size) and
# h_scale and h_scale_build (1: every h its level's)
REQUIRED = tuple(k for k in CARRIED if k not in ("acc_tv", "level", "h_scale", "h_scale_build"))

log = logging.getLogger("parsph.checkpoint")

_NAME = re.compile(r"^ckpt_(\d+)\.h5$")
# the layout of a checkpoint (its datasets and state attributes); a restart
# refuses any other. Files without the attribute have layout 1.
FORMAT = 1


class CheckpointError(RuntimeError):
    pass


def checkpoint_dir(run_dir):
    return os.path.join(run_dir, "checkpoints")


def write_checkpoint(run_dir, comm, parts, state, keep):
    """Write one checkpoint of the owned particles and ``state``; prune to ``keep``."""
    comm = communicator(comm)
    d = checkpoint_dir(run_dir)
    if comm.Get_rank() == 0:
        os.makedirs(d, exist_ok=True)
    comm.Barrier()
    n = parts.n_owned
    fields = {name: getattr(parts, name)[:n] for name in CARRIED}
    path = os.path.join(d, f"ckpt_{state['step']:09d}.h5")
    write_snapshot(path, comm, fields, {**state, "checkpoint_format": FORMAT}, kind="checkpoint")
    if comm.Get_rank() == 0:
        for old in list_checkpoints(run_dir)[:-keep]:
            os.remove(old)
    return path


def list_checkpoints(run_dir):
    """Complete checkpoint files, oldest first (``.tmp`` leftovers are ignored)."""
    d = checkpoint_dir(run_dir)
    if not os.path.isdir(d):
        return []
    names = sorted((int(m.group(1)), f) for f in os.listdir(d) if (m := _NAME.match(f)))
    return [os.path.join(d, f) for _, f in names]


def _readable(path):
    try:
        with h5py.File(path, "r") as fh:
            return all(f"particles/{k}" in fh for k in REQUIRED) and "step" in fh.attrs
    except OSError:
        return False


def readable(path):
    """Whether ``path`` is a complete parsph checkpoint."""
    return _readable(path)


def resolve(run_dir, which):
    """The checkpoint file for ``--restart which`` ('latest' or a path)."""
    if which != "latest":
        if not _readable(which):
            raise CheckpointError(f"--restart {which!r}: not a readable parsph checkpoint")
        return which
    for path in reversed(list_checkpoints(run_dir)):
        if _readable(path):
            return path
        log.warning("checkpoint %s is unreadable (truncated or incomplete); trying the one before",
                    path)
    raise CheckpointError(f"--restart latest: no readable checkpoint in {checkpoint_dir(run_dir)!r}")


def check_format(path, state):
    """Refuse a checkpoint of another layout, naming both (CheckpointError)."""
    fmt = int(state.get("checkpoint_format", 1))
    if fmt != FORMAT:
        raise CheckpointError(
            f"--restart: checkpoint {path!r} has layout {fmt} (written by parsph "
            f"{state.get('version', '?')}); this parsph reads layout {FORMAT} only: restart it "
            "with the version that wrote it, or start the run again")


def read_share(path, comm):
    """This rank's equal share of the rows of a checkpoint, and its state attributes."""
    comm = communicator(comm)
    rank, size = comm.Get_rank(), comm.Get_size()
    with h5py.File(path, "r") as fh:
        total = fh["particles/x"].shape[0]
        lo, hi = rank * total // size, (rank + 1) * total // size
        fields = {k: np.asarray(fh["particles"][k][lo:hi]) for k in CARRIED if k in fh["particles"]}
        state = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in fh.attrs.items()}
    return fields, state
