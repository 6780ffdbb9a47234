"""The fault-injection suite (``make test-faults``): real ``mpirun`` jobs of the
command line on issue 32's case (2D column, L/h = 32, t+ 0.4, 1 633 steps, a
checkpoint every 150 steps), killed, failed and restarted.

Each test prints its row of the table in docs/validation.md (Reliability):
run with ``-s`` to see them (lines ``FAULT-TABLE {...}``). The kill moments
are random; ``PARSPH_FAULT_SEED`` repeats a sequence, ``PARSPH_FAULT_KILLS``
sets how many (default 5).
"""
import os
import random
import time

import h5py
import pytest

from parsph.io.checkpoint import list_checkpoints, readable

from .harness import Job, final_state, max_difference, report, summary, wait_for_file

KILLS = int(os.environ.get("PARSPH_FAULT_KILLS", 5))
SEED = int(os.environ.get("PARSPH_FAULT_SEED", time.time_ns() % 100_000))
EXIT_SECONDS = 10.0


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """The uninterrupted run on 2 ranks: its final (step, state) and its steps per second."""
    run_dir = tmp_path_factory.mktemp("straight") / "run"
    job = Job(2, run_dir, args=["--overwrite"])
    assert job.wait(600) == 0, job.output[-3000:]
    step, state = final_state(run_dir)
    return step, state, step / (job.ended - job.first("time step"))


def _continue(ranks, run_dir, **kw):
    """--restart auto to the end; the job."""
    job = Job(ranks, run_dir, args=["--restart", "auto"], **kw)
    assert job.wait(600) == 0, job.output[-3000:]
    return job


def _restart_step(job):
    """The step a --restart auto job continued from (0: it started afresh)."""
    line = next((t for _, t in job.lines if " restart from " in t), None)
    return int(line.split(" at step ")[1].split()[0]) if line else 0


def test_whole_job_sigkilled_at_random_moments_ends_bit_for_bit(tmp_path, straight):
    """(1) SIGKILL of every process of the job at random moments, KILLS times,
    each continued with --restart auto (on 2 or 3 ranks, by turns): the run ends
    at the uninterrupted run's x and v bit for bit."""
    step0, ref, rate = straight
    rng = random.Random(SEED)
    run_dir = tmp_path / "run"
    restarts, moments = [], []
    for k in range(KILLS):
        job = Job(2 + k % 2, run_dir, args=["--restart", "auto"])
        assert job.wait_for("time step", 120) is not None, job.output[-3000:]
        start = _restart_step(job)
        # a random moment within what is left of the run, at the pace of the
        # uninterrupted run; up to 0.55 of it, as the shared host's pace varies
        delay = rng.uniform(0.1, 0.55) * (step0 - start) / rate
        time.sleep(delay)
        assert job.proc.poll() is None, (f"the run ended before the kill {delay:.1f} s in "
                                         f"(the host ran faster than the uninterrupted run)")
        job.kill()
        assert not job.survivors()
        restarts.append(start)
        moments.append(round(delay, 2))
    job = _continue(2, run_dir)
    restarts.append(_restart_step(job))
    step, got = final_state(run_dir)
    diff = max_difference(ref, got)
    report({"fault": "SIGKILL of the whole job at random moments", "injected": KILLS,
            "seed": SEED, "kill_seconds_after_start": moments, "continued_from_steps": restarts,
            "final_step": step, "max_abs_difference_x_v": diff})
    assert step == step0 and diff == 0.0, (restarts, diff)
    assert summary(run_dir)["status"] == "completed"
    # the kills landed between checkpoints, not only at the start
    assert len({r for r in restarts if r > 0}) >= 2, restarts


@pytest.mark.parametrize("ranks", [2, 3])
def test_sigkill_of_one_rank_ends_the_job_within_10_s(tmp_path, straight, ranks):
    """(2) One rank SIGKILLed mid-run: mpirun ends the job within 10 s, and
    --restart auto continues from the last checkpoint to the same end state."""
    run_dir = tmp_path / "run"
    job = Job(ranks, run_dir, args=["--overwrite"])
    assert wait_for_file(os.path.join(run_dir, "checkpoints", "ckpt_000000150.h5"), 120, job)
    victim = job.rank_pids()[ranks - 1]
    t_kill = time.monotonic() - job.t0
    os.kill(victim, 9)
    rc = job.wait(60)
    took = job.ended - t_kill
    assert rc != 0 and not job.survivors()
    _continue(2, run_dir)
    diff = max_difference(straight[1], final_state(run_dir)[1])
    report({"fault": f"SIGKILL of rank {ranks - 1} of {ranks}", "injected": 1, "exit_seconds": took,
            "exit_status": rc, "max_abs_difference_x_v": diff})
    assert took < EXIT_SECONDS, job.output[-3000:]
    assert diff == 0.0


@pytest.mark.parametrize("ranks, rank", [(2, 1), (3, 1), (3, 0)])
def test_exception_on_one_rank_ends_every_rank_within_10_s_naming_it(tmp_path, ranks, rank):
    """(3) An exception on one rank only (the test hook): every rank exits within
    10 s of it, the failing rank is named in the output and summary.json, and it
    wrote its own fields."""
    run_dir = tmp_path / "run"
    job = Job(ranks, run_dir, args=["--overwrite"], fault=f"raise:rank={rank}:step=30")
    rc = job.wait(120)
    t_fail = job.first("test hook: injecting")
    assert t_fail is not None, job.output[-3000:]
    took = job.ended - t_fail
    report({"fault": f"exception on rank {rank} of {ranks} at step 30", "injected": 1,
            "exit_seconds": took, "exit_status": rc})
    assert rc != 0 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    assert f"parsph: rank {rank} failed: injected fault" in job.output
    assert "aborting all ranks (at step 30 " in job.output
    assert "did not join the failure path" in job.output
    s = summary(run_dir)
    assert s["status"].startswith(f"failed: rank {rank} failed at step 30")
    assert s["failed_ranks"] == [rank]
    with h5py.File(os.path.join(run_dir, s["diagnostic"])) as fh:
        assert int(fh.attrs["rank"]) == rank and fh["particles/x"].shape[0] > 0


@pytest.mark.parametrize("ranks", [2, 3])
@pytest.mark.parametrize("when", ["step 0", "step 41"])
def test_failing_check_exits_1_within_10_s_with_the_diagnosis(tmp_path, ranks, when):
    """(4) A failing per-step check, at step 0 (the liquid sound speed 0.3: a
    particle past half of it at once, issue 32's hang) and at a later step (a
    NaN velocity planted on the last rank at step 40, the hook): exit status 1
    within 10 s, the diagnosis on rank 0's log and in summary.json, the
    diagnostic snapshot of every rank's particles."""
    run_dir = tmp_path / "run"
    if when == "step 0":
        job = Job(ranks, run_dir, sets=("resolution.L_over_h=32", "time.cfl=1",
                                         "flow.sound_speed_l=0.3"), args=["--overwrite"])
        needle, step, start = "0.5 x its sound speed", 0, "first force evaluation"
    else:
        job = Job(ranks, run_dir, args=["--overwrite"], fault=f"nan:rank={ranks - 1}:step=40")
        needle, step, start = "non-finite velocity", 41, "test hook: injecting"
    rc = job.wait(120)
    # from the step's forces (the check follows them) or the planted NaN
    t_fail = job.first(start)
    assert t_fail is not None, job.output[-3000:]
    took = job.ended - t_fail
    report({"fault": f"failing check at {when} on {ranks} ranks", "injected": 1,
            "diagnosis_on_rank_0_and_in_summary": True,
            "exit_seconds": took, "exit_status": rc})
    assert rc == 1 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    rank0 = [t for _, t in job.lines if " E run failed:" in t]
    assert len(rank0) == 1 and "[rank" not in rank0[0] and needle in rank0[0]
    assert f"at step {step} " in rank0[0] and "worst particle" in rank0[0]
    assert job.output.count("parsph: run failed:") == 1
    s = summary(run_dir)
    assert s["status"].startswith("failed: ") and needle in s["status"] and s["steps"] == step
    with h5py.File(os.path.join(run_dir, "diagnostics", f"failed_step_{step:09d}.h5")) as fh:
        assert fh["particles/x"].shape[0] == 64 * 64


def test_kill_during_a_checkpoint_write_continues_from_the_previous_one(tmp_path, straight):
    """(5) Rank 0 SIGKILLed inside the write of the checkpoint of step 300 (its
    datasets written, the file still .tmp): the job ends, the checkpoint of step
    150 is the latest, --restart auto continues from it and ends bit for bit."""
    run_dir = tmp_path / "run"
    job = Job(2, run_dir, args=["--overwrite"], fault="kill:rank=0:step=300")
    rc = job.wait(120)
    took = job.ended - job.first("test hook: injecting")
    assert rc != 0 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    names = sorted(os.listdir(os.path.join(run_dir, "checkpoints")))
    assert "ckpt_000000300.h5" not in names and "ckpt_000000150.h5" in names, names
    job = _continue(2, run_dir)
    assert f"restart from {run_dir}/checkpoints/ckpt_000000150.h5 at step 150" in job.output
    diff = max_difference(straight[1], final_state(run_dir)[1])
    report({"fault": "SIGKILL of rank 0 during the checkpoint write at step 300", "injected": 1,
            "exit_seconds": took, "continued_from_step": 150, "max_abs_difference_x_v": diff,
            "exit_status": rc, "left_behind": [n for n in names if n.endswith(".tmp")]})
    assert diff == 0.0


@pytest.mark.parametrize("ranks", [2, 3])
def test_write_error_during_a_snapshot_names_the_file_and_keeps_the_checkpoint(tmp_path, straight,
                                                                                ranks):
    """(6) A full disk during the snapshot after step 200 (ENOSPC on every rank,
    the hook): exit status 1 within 10 s, one clear error naming the file, the
    partial file removed, the last checkpoint (step 300) intact: the restart
    from it ends bit for bit."""
    run_dir = tmp_path / "run"
    job = Job(ranks, run_dir, args=["--overwrite"], fault="enospc:step=200")
    rc = job.wait(120)
    t_fail = job.first("test hook: injecting")
    assert t_fail is not None, job.output[-3000:]
    took = job.ended - t_fail
    snap = os.path.join(run_dir, "snapshots", "snap_000001.h5")
    assert rc == 1 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    err = [t for _, t in job.lines if t.startswith("parsph: run failed:")]
    assert len(err) == 1 and f"writing the snapshot {snap} failed: No space left on device" in err[0]
    assert not os.path.exists(snap) and not os.path.exists(snap + ".tmp")
    assert summary(run_dir)["status"].startswith("failed: WriteError")
    last = list_checkpoints(str(run_dir))[-1]
    assert last.endswith("ckpt_000000300.h5") and readable(last)
    _continue(ranks, run_dir)
    diff = max_difference(straight[1], final_state(run_dir)[1])
    report({"fault": f"disk full (ENOSPC) during a snapshot on {ranks} ranks", "injected": 1,
            "exit_seconds": took, "exit_status": rc, "continued_from_step": 300,
            "max_abs_difference_x_v": diff})
    assert diff == 0.0
