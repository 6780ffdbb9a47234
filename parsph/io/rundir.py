"""The run directory: resolved case, stats.csv, summary.json (rank 0 writes)."""
import csv
import json
import os
import shutil

import numpy as np

from . import communicator


class RunDirError(RuntimeError):
    pass


def prepare(run_dir, case_yaml, overwrite, is_root, comm):
    """Create RUN_DIR (refusing to clobber a previous run unless ``overwrite``)."""
    comm = communicator(comm)
    err = None
    if is_root:
        try:
            err = _prepare_root(run_dir, case_yaml, overwrite)
        except OSError as exc:
            # unwritable, not a directory, or full: one message, every rank exits 2
            err = (f"output.dir {run_dir!r} cannot be written ({exc.strerror or exc}); "
                   "choose a writable output.dir")
    err = comm.bcast(err, root=0)
    if err:
        raise RunDirError(err)


def _prepare_root(run_dir, case_yaml, overwrite):
    if os.path.exists(os.path.join(run_dir, "summary.json")) or os.path.isdir(
            os.path.join(run_dir, "snapshots")):
        if not overwrite:
            return (f"run directory {run_dir!r} already holds a run; "
                    "pass --overwrite to replace it or set output.dir")
        for sub in ("snapshots", "figures", "checkpoints", "diagnostics"):
            shutil.rmtree(os.path.join(run_dir, sub), ignore_errors=True)
        for f in ("stats.csv", "summary.json", "snapshots.xdmf"):
            if os.path.exists(os.path.join(run_dir, f)):
                os.remove(os.path.join(run_dir, f))
    os.makedirs(os.path.join(run_dir, "snapshots"), exist_ok=True)
    with open(os.path.join(run_dir, "case.yaml"), "w") as fh:
        fh.write(case_yaml)
    return None


class StatsWriter:
    """stats.csv: one row per logged step (rank 0 only).

    ``resume_step`` continues an existing file after a restart: rows logged after that
    step (by the interrupted run, past its last checkpoint) are dropped so the file
    holds each step once; ``wall_offset`` is the wall time of the last kept row.
    """

    def __init__(self, path, columns, active, resume_step=None):
        self.active = active
        self.columns = list(columns)
        self.wall_offset = 0.0
        if active:
            kept = []
            if resume_step is not None and os.path.exists(path):
                with open(path, newline="") as fh:
                    rows = list(csv.reader(fh))
                if rows and rows[0] == self.columns:
                    i_step = self.columns.index("step")
                    i_wall = self.columns.index("wall_seconds") \
                        if "wall_seconds" in self.columns else None
                    for r in rows[1:]:
                        if len(r) == len(self.columns) and int(r[i_step]) <= resume_step:
                            kept.append(r)
                    if kept and i_wall is not None and kept[-1][i_wall]:
                        self.wall_offset = float(kept[-1][i_wall])
            self._fh = open(path, "w", newline="")
            self._w = csv.writer(self._fh)
            self._w.writerow(self.columns)
            self._w.writerows(kept)
            self._fh.flush()

    def row(self, values):
        if self.active:
            self._w.writerow([values.get(c, "") for c in self.columns])
            self._fh.flush()

    def close(self):
        if self.active:
            self._fh.close()


def require_existing(run_dir, comm):
    """A restart continues a run directory that must exist.

    Its ``snapshots/`` is made if missing (a checkpoint copied into a fresh
    directory to branch a run): the first snapshot would otherwise fail deep in
    parallel HDF5, after the run had already spent its time.
    """
    comm = communicator(comm)
    err = None
    if comm.Get_rank() == 0:
        if not os.path.isdir(run_dir):
            err = f"--restart: run directory {run_dir!r} not found"
        else:
            try:
                os.makedirs(os.path.join(run_dir, "snapshots"), exist_ok=True)
            except OSError as exc:
                err = (f"--restart: run directory {run_dir!r} cannot be written "
                       f"({exc.strerror or exc}); choose a writable output.dir")
    err = comm.bcast(err, root=0)
    if err:
        raise RunDirError(err)


def write_summary(run_dir, summary, is_root):
    """Merge ``summary`` into RUN_DIR/summary.json."""
    if not is_root:
        return
    path = os.path.join(run_dir, "summary.json")
    old = {}
    if os.path.exists(path):
        with open(path) as fh:
            old = json.load(fh)
    old.update(summary)
    # a temporary of this process's own: a rank that failed alone writes it too
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as fh:
        json.dump(old, fh, indent=2)
    os.replace(tmp, path)


def read_stats(run_dir):
    """stats.csv as a dict of columns (numeric columns as arrays)."""
    with open(os.path.join(run_dir, "stats.csv")) as fh:
        rows = list(csv.DictReader(fh))
    cols = {}
    for k in rows[0]:
        try:
            cols[k] = np.array([float(r[k]) for r in rows])
        except ValueError:
            cols[k] = [r[k] for r in rows]
    return cols
