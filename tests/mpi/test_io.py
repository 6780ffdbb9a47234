"""Parallel HDF5 output and restart on any rank count (run under mpirun -n 2 and -n 3)."""
import os
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.io.checkpoint import list_checkpoints
from parsph.io.snapshot import list_snapshots, read_snapshot
from parsph.run import run

from ..helpers import fits

RAW = {"scene": "rayleigh_plateau", "dim": 2, "resolution": {"L_over_h": fits(24), "h_over_dr": 2.0},
       "flow": {"epsilon": 0.5}, "time": {"end": 1.0, "output_every": 0.002, "stats_every": 5},
       "checkpoint": {"every_minutes": None}}


def _on_root(comm, check):
    """Run ``check`` on rank 0 and fail on every rank if it fails (no rank left waiting)."""
    err = None
    if comm.Get_rank() == 0:
        try:
            check()
        except AssertionError as exc:
            err = f"{exc!r}"
    err = comm.bcast(err, root=0)
    assert err is None, err


def _shared_dir(comm):
    d = tempfile.mkdtemp(prefix="parsph_io_") if comm.Get_rank() == 0 else None
    return comm.bcast(d, root=0)


# particles of two sizes: twice the spacing and h beyond 0.3 of the column's axis
TWO_SIZES = {**RAW["resolution"], "coarse_factor": 2, "fine_zone": "cylinder", "fine_radius": 0.3}


def _run(comm, run_dir, max_steps, restart=None, compression=None, end=None, resolution=None):
    raw = {**RAW, "time": {**RAW["time"], "max_steps": max_steps, **({"end": end} if end else {})},
           "output": {"dir": run_dir, "compression": compression},
           **({"resolution": resolution} if resolution else {})}
    case = build_case(raw)
    return run(case, Slabs(comm, case), run_dir, overwrite=restart is None, restart=restart)


def _final(run_dir):
    with h5py.File(list_checkpoints(run_dir)[-1]) as fh:
        ids = fh["particles/id"][()]
        o = np.argsort(ids)
        return {k: fh["particles"][k][()][o] for k in ("id", "x", "v", "acc")}, dict(fh.attrs)


@pytest.mark.mpi(min_size=2)
def test_collective_snapshot_equals_serial_and_xdmf_names_existing_datasets():
    comm = MPI.COMM_WORLD
    base = _shared_dir(comm)
    _run(comm, os.path.join(base, "par"), 50, compression=4)     # gzip, collective writes
    if comm.Get_rank() == 0:
        _run(MPI.COMM_SELF, os.path.join(base, "ser"), 50)

    def check():
        snaps = list_snapshots(os.path.join(base, "par"))
        assert len(snaps) == len(list_snapshots(os.path.join(base, "ser"))) > 1
        for fp, fs in zip(snaps, list_snapshots(os.path.join(base, "ser"))):
            a, aa = read_snapshot(fp)
            b, ba = read_snapshot(fs)
            assert aa["n_ranks"] == comm.Get_size() and ba["n_ranks"] == 1
            with h5py.File(fp) as fh:
                assert fh["particles/x"].compression == "gzip"
            oa, ob = np.argsort(a["id"]), np.argsort(b["id"])
            for k in b:
                assert np.array_equal(a[k][oa], b[k][ob]), k
        run_dir = os.path.join(base, "par")
        tree = ET.parse(os.path.join(run_dir, "snapshots.xdmf"))
        items = [e.text for e in tree.iter("DataItem") if e.get("Format") == "HDF"]
        assert items
        for it in items:
            fname, dset = it.split(":")
            with h5py.File(os.path.join(run_dir, fname)) as fh:
                assert dset in fh

    _on_root(comm, check)


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("resolution", [None, TWO_SIZES], ids=["one_size", "two_sizes"])
def test_restart_on_another_rank_count_matches_uninterrupted(resolution):
    """2N steps == N steps on 1 rank + restart on this job's ranks + N steps, with
    one size and with two (the settled start, levels and per-particle sizes in
    the checkpoint, the balancer by pair work)."""
    comm = MPI.COMM_WORLD
    base = _shared_dir(comm)
    n = 30
    _run(comm, os.path.join(base, "straight"), 2 * n, resolution=resolution)
    split = os.path.join(base, "split")
    if comm.Get_rank() == 0:
        _run(MPI.COMM_SELF, split, n, resolution=resolution)
    comm.Barrier()
    _run(comm, split, 2 * n, restart="latest", resolution=resolution)

    def check():
        a, sa = _final(os.path.join(base, "straight"))
        b, sb = _final(split)
        assert int(sa["step"]) == int(sb["step"]) == 2 * n
        assert np.array_equal(a["id"], b["id"])
        for k in ("x", "v", "acc"):
            rel = np.abs(a[k] - b[k]).max() / max(np.abs(a[k]).max(), 1e-300)
            assert rel < 1e-12, (k, rel)
            assert np.array_equal(a[k], b[k]), f"{k} not bit for bit ({rel:.1e})"

    _on_root(comm, check)


@pytest.mark.mpi(min_size=2)
def test_parallel_post_equals_serial_post():
    """post under mpirun (each rank grids its share of the particles) = serial post."""
    from parsph.io.snapshot import SnapshotReader
    from parsph.post.report import post_run

    comm = MPI.COMM_WORLD
    base = _shared_dir(comm)
    run_dir = os.path.join(base, "run")
    _run(comm, run_dir, None, end=0.0105)        # 6 snapshots on any rank count
    par = post_run(run_dir, reader=SnapshotReader(comm))
    assert (par is None) == (comm.Get_rank() != 0)

    def check():
        ser = post_run(run_dir)
        g_par, g_ser = par["disturbance_growth"], ser["disturbance_growth"]
        assert len(g_ser["t_plus"]) >= 5 and g_par["t_plus"] == g_ser["t_plus"]
        assert np.allclose(g_par["value"], g_ser["value"], rtol=0, atol=1e-12)
        assert par["min_neck_over_r0_grid"] == pytest.approx(ser["min_neck_over_r0_grid"], abs=1e-12)
        assert len(par["droplets"]) == len(ser["droplets"]) >= 1
        assert abs(ser["droplet_volume_over_initial"] - 1) < 0.05     # liquid conserved
        for a, b in zip(par["droplets"], ser["droplets"]):
            assert a["radius_over_r0"] == pytest.approx(b["radius_over_r0"], rel=1e-9)
        # the root reads every liquid particle for the clumping count: the same on any rank count,
        # and none so soon after the lattice start
        assert par["liquid_clumping"]["history"] == ser["liquid_clumping"]["history"]
        assert ser["liquid_clumping"]["max_fraction"] == 0.0
        # and no gas inside the liquid yet
        assert par["phase_mixing"]["history"] == ser["phase_mixing"]["history"]
        assert ser["phase_mixing"]["max_gas_in_liquid_fraction"] == 0.0

    _on_root(comm, check)


@pytest.mark.mpi(min_size=2)
@pytest.mark.parametrize("compression", [None, 4])
def test_collective_writes_with_a_rank_that_owns_nothing(compression):
    """Rank 0 owns no particle: it still joins the collective checkpoint and
    snapshot writes, and the files hold every other rank's rows exactly."""
    from parsph.io.checkpoint import read_share, write_checkpoint
    from parsph.io.snapshot import write_snapshot
    from parsph.particles import Particles

    comm = MPI.COMM_WORLD
    rank, size = comm.Get_rank(), comm.Get_size()
    base = _shared_dir(comm)
    rng = np.random.default_rng(7)
    n_all = 50 * (size - 1)
    x_all, v_all = rng.random((n_all, 2)), rng.standard_normal((n_all, 2))
    mine = np.arange(n_all)[(np.arange(n_all) % (size - 1)) + 1 == rank]     # none on rank 0
    parts = Particles(2, x_all[mine], v_all[mine], (mine % 2).astype(np.int8), mine)
    write_checkpoint(base, comm, parts, {"step": 7, "t": 0.5}, keep=2)
    snap = os.path.join(base, "snap.h5")
    write_snapshot(snap, comm, {"id": parts.id, "x": parts.x}, {"t": 0.5}, compression=compression)
    fields, state = read_share(list_checkpoints(base)[-1], comm)
    got = {k: np.concatenate(comm.allgather(fields[k])) for k in ("id", "x", "v")}
    assert int(state["step"]) == 7 and len(got["id"]) == n_all
    o = np.argsort(got["id"])
    assert np.array_equal(got["id"][o], np.arange(n_all))
    assert np.array_equal(got["x"][o], x_all) and np.array_equal(got["v"][o], v_all)

    def check():
        with h5py.File(snap) as fh:
            ids, x = fh["particles/id"][()], fh["particles/x"][()]
        assert np.array_equal(x[np.argsort(ids)], x_all)

    _on_root(comm, check)
