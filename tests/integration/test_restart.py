"""Checkpoints survive an interrupted write; restart on one rank repeats the run."""
import os

import h5py
import numpy as np
import pytest
from mpi4py import MPI

from parsph.case import build_case
from parsph.decomposition.slabs import Slabs
from parsph.io import checkpoint
from parsph.run import run

RAW = {"scene": "drop", "dim": 2, "resolution": {"L_over_h": 16, "h_over_dr": 2.0},
       "flow": {"epsilon": 0.3}, "drop": {"radius": 0.25, "mode": 2, "amplitude": 0.1},
       "time": {"end": 10.0, "output_every": 5.0}, "checkpoint": {"every_steps": 20, "keep": 2}}


def _run(run_dir, max_steps, restart=None, raw=RAW):
    case = build_case({**raw, "time": {**raw["time"], "max_steps": max_steps},
                       "output": {"dir": str(run_dir)}})
    return run(case, Slabs(MPI.COMM_SELF, case), str(run_dir), overwrite=restart is None,
               restart=restart)


def _state(path):
    with h5py.File(path) as fh:
        o = np.argsort(fh["particles/id"][()])
        return {k: fh["particles"][k][()][o] for k in ("x", "v")}


def test_interrupted_checkpoint_leaves_previous_one_used(tmp_path):
    run_dir = tmp_path / "run"
    _run(run_dir, 60)
    files = checkpoint.list_checkpoints(str(run_dir))
    # every 20 steps and at the end, pruned to keep = 2
    assert [os.path.basename(f) for f in files] == ["ckpt_000000040.h5", "ckpt_000000060.h5"]
    good = files[-1]
    d = checkpoint.checkpoint_dir(str(run_dir))
    # a write killed half-way leaves only its temporary file ...
    (tmp_path / "run" / "checkpoints" / "ckpt_000000080.h5.tmp").write_bytes(b"\x89HDF\r\n" + b"\0" * 100)
    # ... and a damaged file under a final name is skipped as unreadable
    with open(good, "rb") as fh:
        head = fh.read(2048)
    with open(os.path.join(d, "ckpt_000000099.h5"), "wb") as fh:
        fh.write(head)
    assert checkpoint.resolve(str(run_dir), "latest") == good
    summary = _run(run_dir, 100, restart="latest")
    assert summary["status"] == "completed" and summary["steps"] == 100
    assert summary["restarted_from"] == good


def test_restart_repeats_uninterrupted_run_on_one_rank(tmp_path):
    _run(tmp_path / "a", 80)
    _run(tmp_path / "b", 40)
    _run(tmp_path / "b", 80, restart="latest")
    a = _state(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1])
    b = _state(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1])
    for k in a:
        assert np.array_equal(a[k], b[k])


def test_restart_at_or_past_max_steps_takes_no_step_and_does_not_fail(tmp_path):
    _run(tmp_path / "r", 40)
    before = checkpoint.list_checkpoints(str(tmp_path / "r"))
    summary = _run(tmp_path / "r", 30, restart="latest")
    assert summary["status"] == "completed" and summary["steps"] == 40
    assert checkpoint.list_checkpoints(str(tmp_path / "r")) == before


def test_stats_resume_drops_rows_after_the_checkpoint(tmp_path):
    """A restart from step 20 keeps rows <= 20 and continues the wall clock from there."""
    from parsph.io.rundir import StatsWriter

    path = str(tmp_path / "stats.csv")
    cols = ["step", "t", "wall_seconds"]
    w = StatsWriter(path, cols, True)
    for step in (0, 10, 20, 30, 40):
        w.row({"step": step, "t": step * 0.1, "wall_seconds": step * 2.0})
    w.close()
    w = StatsWriter(path, cols, True, resume_step=20)
    assert w.wall_offset == 40.0
    w.row({"step": 30, "t": 3.0, "wall_seconds": 61.0})
    w.close()
    steps = [int(line.split(",")[0]) for line in open(path).read().split()[1:]]
    assert steps == [0, 10, 20, 30]


def test_restart_refuses_a_checkpoint_derived_under_other_rules(tmp_path):
    """The checkpoint's own record of the derived values is compared, not a
    re-derivation of its input: a changed rule (here, a sound speed that the
    checkpoint says was 0.9x) stops the restart with the values named."""
    import yaml
    _run(tmp_path / "a", 40)
    path = checkpoint.list_checkpoints(str(tmp_path / "a"))[-1]
    with h5py.File(path, "r+") as fh:
        stored = yaml.safe_load(fh.attrs["case"])
        stored["derived"]["sound_speed_l"] *= 0.9
        fh.attrs["case"] = yaml.safe_dump(stored)
    with pytest.raises(checkpoint.CheckpointError, match="other derived values.*sound_speed_l"):
        _run(tmp_path / "a", 80, restart="latest")


def test_restart_from_a_checkpoint_copied_into_a_fresh_directory(tmp_path):
    """A branch: only the checkpoint is copied over; the restart makes snapshots/
    rather than failing at its first snapshot inside parallel HDF5."""
    _run(tmp_path / "a", 40)
    good = checkpoint.list_checkpoints(str(tmp_path / "a"))[-1]
    (tmp_path / "b" / "checkpoints").mkdir(parents=True)
    copied = tmp_path / "b" / "checkpoints" / os.path.basename(good)
    copied.write_bytes(open(good, "rb").read())
    case = build_case({**RAW, "time": {**RAW["time"], "max_steps": 60, "output_every": 1e-9},
                       "output": {"dir": str(tmp_path / "b")}})
    summary = run(case, Slabs(MPI.COMM_SELF, case), str(tmp_path / "b"), restart=str(copied))
    assert summary["status"] == "completed" and summary["steps"] == 60
    assert os.listdir(tmp_path / "b" / "snapshots")


def test_restart_refuses_a_cadence_that_would_overwrite_snapshots(tmp_path):
    raw = {**RAW, "time": {**RAW["time"], "max_steps": 30, "output_every": 1e-9},
           "output": {"dir": str(tmp_path / "a")}}
    case = build_case(raw)
    run(case, Slabs(MPI.COMM_SELF, case), str(tmp_path / "a"), overwrite=True)
    longer = build_case({**raw, "time": {**raw["time"], "max_steps": 40, "output_every": 5.0}})
    with pytest.raises(checkpoint.CheckpointError, match="time.output_every changed from 1e-09 to 5"):
        run(longer, Slabs(MPI.COMM_SELF, longer), str(tmp_path / "a"), restart="latest")



def test_restarts_between_neighbour_builds_repeat_the_run_bit_for_bit(tmp_path):
    """The 2D column (L/h = 32, 4 096 particles, 406 steps to t+ 0.1) continued
    twice, each time from a checkpoint written between two neighbour-list builds
    (its travel is past 0: no build at that step), ends as the uninterrupted run,
    bit for bit. The first build after a restart rebuilds the list of the last
    build (from the checkpoint's x_build): a list built from the restart's own
    positions holds other candidates beyond 2h, the per-list flags (the
    one-phase acceleration loop) differ, and the run had ended 1.1e-16 away in v."""
    from parsph.case import load_case

    from ..conftest import CASES

    def column(run_dir, max_steps, restart=None):
        case = load_case(os.path.join(CASES, "rp2d_L64.yaml"),
                         ["resolution.L_over_h=32", "time.end=0.1", "checkpoint.every_steps=100",
                          "checkpoint.every_minutes=null", f"time.max_steps={max_steps}",
                          f"output.dir={run_dir}"])
        return run(case, Slabs(MPI.COMM_SELF, case), str(run_dir), overwrite=restart is None,
                   restart=restart)

    column(tmp_path / "a", 10 ** 6)
    for steps in (133, 250):
        column(tmp_path / "b", steps, restart=None if steps == 133 else "latest")
        with h5py.File(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1]) as fh:
            assert int(fh.attrs["step"]) == steps and float(fh.attrs["travel"]) > 0.0
    summary = column(tmp_path / "b", 10 ** 6, restart="latest")
    assert summary["status"] == "completed" and summary["steps"] == 406
    a = _state(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1])
    b = _state(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1])
    for k in a:
        assert np.array_equal(a[k], b[k]), f"{k}: {np.abs(a[k] - b[k]).max():.3g}"


def test_restart_with_two_sizes_repeats_the_run(tmp_path):
    """Particles of two sizes: the checkpoint carries each particle's level, and a
    restart continues bit for bit."""
    raw = {"scene": "taylor_green", "dim": 2,
           "resolution": {"L_over_h": 16, "h_over_dr": 2.0, "coarse_factor": 2, "fine_zone": "slab"},
           "time": {"end": 1.0, "output_every": 1.0}, "checkpoint": {"every_steps": 20, "keep": 2}}

    _run(tmp_path / "a", 60, raw=raw)
    _run(tmp_path / "b", 20, raw=raw)
    _run(tmp_path / "b", 60, restart="latest", raw=raw)
    a = _state(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1])
    b = _state(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1])
    with h5py.File(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1]) as fh:
        levels = fh["particles/level"][()]
    assert (levels == 1).sum() == 128 and (levels == 0).sum() == 512
    for k in a:
        assert np.array_equal(a[k], b[k])


@pytest.mark.parametrize("child_h", [1.0, 1.75])
def test_restart_with_the_band_following_the_interface_repeats_the_run(tmp_path, monkeypatch, child_h):
    """Splits under way (helpers.ADAPTIVE_DROP with fine_radius 0.17, coarse
    particles ahead of the moving drop split from about step 250): the
    checkpoint carries the next new id and the totals, and the restart ends as
    the uninterrupted run, bit for bit; with the children at the fine h and at
    1.75 h, shrinking (the checkpoint carries h_scale and h_scale_build)."""
    import parsph.adaptive as adaptive

    from ..helpers import ADAPTIVE_DROP
    monkeypatch.setitem(adaptive.CHILD_H_START, 2, child_h)
    raw = {**ADAPTIVE_DROP, "resolution": {**ADAPTIVE_DROP["resolution"], "fine_radius": 0.17},
           "time": {"end": 1.0, "output_every": 1.0}, "checkpoint": {"every_steps": 290, "keep": 2}}

    _run(tmp_path / "a", 340, raw=raw)
    _run(tmp_path / "b", 290, raw=raw)
    with h5py.File(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1]) as fh:
        split_at_restart = int(fh.attrs["refined_split"])
    _run(tmp_path / "b", 340, restart="latest", raw=raw)
    with h5py.File(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1]) as fh:
        split_at_end = int(fh.attrs["refined_split"])
    print(f"split by step 290: {split_at_restart}, by 340: {split_at_end}")
    assert 0 < split_at_restart < split_at_end
    a = _state(checkpoint.list_checkpoints(str(tmp_path / "a"))[-1])
    b = _state(checkpoint.list_checkpoints(str(tmp_path / "b"))[-1])
    for k in a:
        assert np.array_equal(a[k], b[k])
