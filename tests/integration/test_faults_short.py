"""The short form of the fault suite (tests/faults, ``make test-faults``), inside
``make test``: real ``mpirun`` jobs, under a minute together.

A parallel run that fails its first check exits 1 in seconds (issue 32: it
hung); an exception on one rank ends every rank within 10 s, naming it; one
rank SIGKILLed ends the job; a run interrupted by time.max_steps and by a
SIGKILL of the whole job, continued with --restart auto on 3 ranks and then
2, ends bit for bit at the uninterrupted run's state.
"""
import os

import pytest

from ..faults.harness import SHORT, Job, final_state, max_difference, summary, wait_for_file

EXIT_SECONDS = 10.0


def test_a_failing_first_check_on_2_ranks_exits_1_in_seconds(tmp_path):
    job = Job(2, tmp_path / "run", sets=("resolution.L_over_h=32", "time.cfl=1",
                                          "flow.sound_speed_l=0.3"), args=["--overwrite"])
    rc = job.wait(120)
    took = job.ended - job.first("first force evaluation")
    assert rc == 1 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    assert job.output.count("parsph: run failed:") == 1 and "at step 0 " in job.output
    assert "0.5 x its sound speed" in summary(tmp_path / "run")["status"]


def test_an_exception_on_one_rank_ends_every_rank_within_10_s_naming_it(tmp_path):
    job = Job(2, tmp_path / "run", sets=SHORT, args=["--overwrite"],
              fault="raise:rank=1:step=30")
    rc = job.wait(120)
    took = job.ended - job.first("test hook: injecting")
    assert rc != 0 and took < EXIT_SECONDS and not job.survivors(), job.output[-3000:]
    assert "parsph: rank 1 failed: injected fault" in job.output
    assert "aborting all ranks (at step 30 " in job.output
    assert summary(tmp_path / "run")["failed_ranks"] == [1]


def test_one_rank_sigkilled_ends_the_job_within_10_s(tmp_path):
    job = Job(2, tmp_path / "run", sets=SHORT, args=["--overwrite"])
    assert wait_for_file(os.path.join(tmp_path, "run", "checkpoints", "ckpt_000000100.h5"), 120, job)
    # the file is there before its log line is: wait for the line, the clock's start
    t_kill = job.wait_for("checkpoint ckpt_000000100", 30)
    assert t_kill is not None, job.output[-3000:]
    pid = job.rank_pids()[1]
    os.kill(pid, 9)
    rc = job.wait(60)
    assert rc != 0 and not job.survivors()
    assert job.ended - t_kill < EXIT_SECONDS, job.output[-3000:]


@pytest.fixture
def straight(tmp_path):
    job = Job(2, tmp_path / "straight", sets=SHORT, args=["--overwrite"])
    assert job.wait(300) == 0, job.output[-3000:]
    return final_state(tmp_path / "straight")


def test_max_steps_and_sigkill_restarts_on_3_then_2_ranks_are_bit_for_bit(tmp_path, straight):
    run_dir = tmp_path / "run"
    job = Job(2, run_dir, sets=(*SHORT, "time.max_steps=250"), args=["--restart", "auto"])
    assert job.wait(300) == 0, job.output[-3000:]
    job = Job(3, run_dir, sets=SHORT, args=["--restart", "auto"])
    assert wait_for_file(os.path.join(run_dir, "checkpoints", "ckpt_000000300.h5"), 120, job)
    job.kill()
    assert not job.survivors() and "restart from" in job.output and "at step 250" in job.output
    job = Job(2, run_dir, sets=SHORT, args=["--restart", "auto"])
    assert job.wait(300) == 0, job.output[-3000:]
    assert "at step 300" in job.output
    step, got = final_state(run_dir)
    assert step == straight[0] and max_difference(straight[1], got) == 0.0


def test_the_watchdog_aborts_a_collective_that_a_rank_never_joins(tmp_path):
    """The failure path's guard (decomposition.failure.Watchdog): rank 0 waits in
    a barrier that rank 1 reaches only after 30 s; the timer thread aborts the
    job after 1 s, naming the rank and what hung."""
    import subprocess
    import sys
    import time

    from ..helpers import MPI_ENV

    script = tmp_path / "hang.py"
    script.write_text("import time\nfrom mpi4py import MPI\n"
                      "from parsph.decomposition.failure import Watchdog\n"
                      "comm = MPI.COMM_WORLD\n"
                      "if comm.Get_rank() == 0:\n"
                      "    with Watchdog(comm, 1.0, 'the test barrier'):\n"
                      "        comm.Barrier()\n"
                      "else:\n"
                      "    time.sleep(30)\n"
                      "    comm.Barrier()\n")
    t0 = time.monotonic()
    r = subprocess.run(["mpirun", "--oversubscribe", "-n", "2", sys.executable, str(script)],
                       env=MPI_ENV, capture_output=True, text=True, timeout=60)
    took = time.monotonic() - t0
    assert r.returncode != 0 and took < 20, (took, r.stderr[-2000:])
    assert "parsph: rank 0: the test barrier did not finish within 1 s; aborting all ranks" in r.stderr
