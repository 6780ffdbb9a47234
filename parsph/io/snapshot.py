"""HDF5 snapshots in the layout of docs/method.md's output contract.

One file per output time, ``snapshots/snap_NNNNNN.h5``. Datasets under
``/particles/``: x (N, D), v (N, D), rho, p, phase, id, color (where
computed); root attributes time, t_plus, step, dim, n_ranks, case (YAML
text), version. With several ranks the file is written collectively
(h5py's ``mpio`` driver), each rank at the offset given by an exclusive scan
of the particle counts; a rank with no particles still takes part.
"""
import os

import h5py
import numpy as np

from .. import __version__, faults
from . import communicator

H5PY_MPI_BUILD = ("CC=mpicc HDF5_MPI=ON HDF5_PKGCONFIG_NAME=hdf5-openmpi "
                  "pip install --force-reinstall --no-binary=h5py --no-build-isolation h5py")


class ParallelIOError(RuntimeError):
    pass


class WriteError(OSError):
    """A snapshot or checkpoint that could not be written (a full disk, a quota);
    the message names the file. Written to ``<name>.tmp`` first, so the files
    written before it, the last checkpoint among them, are untouched."""


def require_parallel_hdf5(comm):
    """Stop a multi-rank run at start-up when h5py cannot write collectively."""
    comm = communicator(comm)
    if comm.Get_size() > 1 and not h5py.get_config().mpi:
        raise ParallelIOError(
            f"h5py {h5py.__version__} was built without MPI, so {comm.Get_size()} ranks cannot "
            f"write one snapshot together; rebuild it against parallel HDF5: {H5PY_MPI_BUILD} "
            "(or `make setup`), or run on one rank")


def snapshot_path(run_dir, index):
    return os.path.join(run_dir, "snapshots", f"snap_{index:06d}.h5")


def snapshot_index(path):
    """The output index of a snapshot file (the inverse of :func:`snapshot_path`)."""
    return int(os.path.basename(path)[len("snap_"):-len(".h5")])


def _write_rows(dset, offset, arr):
    """This rank's rows; a rank with none still joins the collective write."""
    if len(arr):
        dset[offset:offset + len(arr)] = arr
    else:
        fspace = dset.id.get_space()
        fspace.select_none()
        shape = (1,) + arr.shape[1:]
        mspace = h5py.h5s.create_simple(shape)
        mspace.select_none()
        dset.id.write(mspace, fspace, np.zeros(shape, arr.dtype), dxpl=dset._dxpl)


def write_snapshot(path, comm, fields, attrs, compression=None, kind="snapshot"):
    """Write ``fields`` (this rank's owned rows) into one file at ``path``.

    Parameters
    ----------
    path : str
    comm : the decomposition (or an mpi4py communicator); all ranks call this
    fields : dict name -> array (first axis: this rank's particles)
    attrs : dict of root attributes
    compression : None or a gzip level 1-9 (chunked datasets; with several
        ranks the writes are collective, as parallel HDF5 requires for filters)
    kind : 'snapshot' or 'checkpoint' (the message of a failed write; the test hook)

    Raises
    ------
    WriteError
        The file could not be written (its ``.tmp`` is removed where possible).
    """
    try:
        _write(path, comm, fields, attrs, compression, kind)
    except OSError as exc:
        if isinstance(exc, WriteError):
            raise
        try:        # a partial file on a full disk only takes the space a restart needs
            os.remove(path + ".tmp")
        except OSError:
            pass
        raise WriteError(f"writing the {kind} {path} failed: {exc.strerror or exc}; the files "
                         "written before it (snapshots, checkpoints) are untouched") from exc


def _write(path, comm, fields, attrs, compression, kind):
    comm = communicator(comm)
    n_local = len(next(iter(fields.values()))) if fields else 0
    size = comm.Get_size()
    if size > 1:
        require_parallel_hdf5(comm)
        offset = comm.exscan(n_local) or 0
        from mpi4py import MPI  # here, not at import: serial post reads without MPI
        total = comm.allreduce(n_local, op=MPI.SUM)
        fh = h5py.File(path + ".tmp", "w", driver="mpio", comm=comm)
    else:
        offset, total = 0, n_local
        fh = h5py.File(path + ".tmp", "w")
    with fh:
        grp = fh.create_group("particles")
        for name, arr in fields.items():
            arr = np.ascontiguousarray(arr)
            kw = {}
            if compression is not None and total > 0:
                kw = {"compression": "gzip", "compression_opts": int(compression), "chunks": True}
            dset = grp.create_dataset(name, shape=(total,) + arr.shape[1:], dtype=arr.dtype, **kw)
            if size > 1:
                with dset.collective:
                    _write_rows(dset, offset, arr)
            elif n_local:
                dset[offset:offset + n_local] = arr
        for k, v in attrs.items():
            fh.attrs[k] = v
        fh.attrs["version"] = __version__
        fh.attrs["n_ranks"] = size
        faults.at_write(kind, comm.Get_rank(), attrs.get("step"), path)
    comm.Barrier()
    if comm.Get_rank() == 0:
        os.replace(path + ".tmp", path)
    comm.Barrier()


def write_local(path, fields, attrs):
    """This rank's ``fields`` alone into ``path`` (serial HDF5, no collective): what
    a rank that failed on its own can still write while the others wait elsewhere."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with h5py.File(path + ".tmp", "w") as fh:
        grp = fh.create_group("particles")
        for name, arr in fields.items():
            grp.create_dataset(name, data=np.ascontiguousarray(arr))
        for k, v in attrs.items():
            fh.attrs[k] = v
        fh.attrs["version"] = __version__
    os.replace(path + ".tmp", path)


def read_snapshot(path):
    """(fields dict, attrs dict) of a snapshot, read whole (serial)."""
    return read_snapshot_rows(path, None)


def list_snapshots(run_dir):
    d = os.path.join(run_dir, "snapshots")
    if not os.path.isdir(d):
        return []
    return sorted(os.path.join(d, f) for f in os.listdir(d) if f.startswith("snap_") and f.endswith(".h5"))


def read_snapshot_rows(path, names, part=0, parts=1):
    """(fields, attrs) with this part's equal share of the rows of ``names`` (None: all).

    Every rank of a parallel ``post`` opens the file read-only and reads its
    own contiguous rows: no collective needed, and the rows of all parts
    together are the whole snapshot.
    """
    with h5py.File(path, "r") as fh:
        n = fh["particles"]["x"].shape[0]
        lo, hi = n * part // parts, n * (part + 1) // parts
        fields = {k: fh["particles"][k][lo:hi] for k in (fh["particles"] if names is None else names)}
        attrs = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in fh.attrs.items()}
    return fields, attrs


class SnapshotReader:
    """Reads snapshots for ``post`` on one or many ranks; sums partial grids.

    ``comm`` None is one process. The communicator stays here (io/), the
    post-processing sees only ``read`` / ``sum`` / ``is_root``.
    """

    def __init__(self, comm=None):
        self.comm = comm
        self.rank = comm.Get_rank() if comm is not None else 0
        self.size = comm.Get_size() if comm is not None else 1
        self.is_root = self.rank == 0

    def read(self, path, names):
        return read_snapshot_rows(path, names, self.rank, self.size)

    def sum(self, arr):
        """Element-wise sum over the ranks (the result on every rank)."""
        if self.size == 1:
            return arr
        out = np.empty_like(arr)
        self.comm.Allreduce(np.ascontiguousarray(arr), out)
        return out
