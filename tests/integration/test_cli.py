"""The command line: exit codes, messages, and a run directory per docs/method.md."""
import json
import os
import subprocess
import sys

import h5py
import pytest

from ..helpers import MPI_ENV


def _case(tmp_path, text):
    p = tmp_path / "case.yaml"
    p.write_text(text)
    return str(p)


def test_run_writes_the_run_directory(tmp_path):
    case = _case(tmp_path, f"""
scene: drop
dim: 2
resolution: {{L_over_h: 16, h_over_dr: 2.0}}
time: {{end: 0.05, output_every: 0.025}}
output: {{dir: {tmp_path}/run}}
drop: {{radius: 0.25}}
""")
    r = subprocess.run([sys.executable, "-m", "parsph", case], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    run = tmp_path / "run"
    summary = json.loads((run / "summary.json").read_text())
    for key in ("scene", "dim", "n_particles", "n_ranks", "steps", "t_end_plus", "wall_seconds",
                "particle_steps_per_second", "status"):
        assert key in summary
    assert summary["status"] == "completed" and summary["t_end_plus"] == pytest.approx(0.05)
    # where the throughput was measured: one node holding the one rank, its processor named
    (node,) = summary["nodes"]
    assert node["ranks"] == [0] and node["cores"] == os.cpu_count()
    assert set(node["cpu"]) == {"model_name", "family_model", "widest_simd"}
    assert "derived" in (run / "case.yaml").read_text()
    header = (run / "stats.csv").read_text().splitlines()[0].split(",")
    for col in ("step", "t", "t_plus", "dt", "kinetic_energy", "max_density_error_liquid",
                "max_density_error_gas", "wall_seconds"):
        assert col in header
    snaps = sorted(os.listdir(run / "snapshots"))
    assert snaps == ["snap_000000.h5", "snap_000001.h5", "snap_000002.h5"]
    with h5py.File(run / "snapshots" / snaps[-1]) as fh:
        assert fh["particles/x"].shape == (32 * 32, 2)
        for k in ("v", "rho", "p", "phase", "id", "color"):
            assert len(fh["particles"][k]) == 32 * 32
        for a in ("time", "t_plus", "step", "dim", "n_ranks", "case", "version"):
            assert a in fh.attrs
    # a second run into the same directory is refused without --overwrite
    r = subprocess.run([sys.executable, "-m", "parsph", case], capture_output=True, text=True)
    assert r.returncode == 2 and "--overwrite" in r.stderr


def test_too_many_ranks_names_the_largest_that_works(tmp_path):
    case = _case(tmp_path, f"""
scene: drop
resolution: {{L_over_h: 8, h_over_dr: 2.0}}
output: {{dir: {tmp_path}/run}}
drop: {{radius: 0.3}}
""")
    r = subprocess.run(["mpirun", "-n", "4", "--oversubscribe", sys.executable, "-m", "parsph", case],
                       capture_output=True, text=True, env=MPI_ENV, timeout=300)
    assert r.returncode != 0
    assert "at most 3 ranks" in r.stderr
    assert r.stderr.count("at most 3 ranks") == 1          # printed once, by rank 0
    assert not (tmp_path / "run").exists()


def test_blown_up_run_fails_cleanly_with_status(tmp_path):
    """A stiff case with far too low a sound speed trips the blow-up guard."""
    case = _case(tmp_path, f"""
scene: drop
dim: 2
resolution: {{L_over_h: 16, h_over_dr: 2.0}}
flow: {{sound_speed_l: 0.05}}
time: {{end: 5.0, output_every: 1.0, stats_every: 1}}
output: {{dir: {tmp_path}/run}}
drop: {{radius: 0.25, mode: 2, amplitude: 0.3}}
""")
    r = subprocess.run([sys.executable, "-m", "parsph", case], capture_output=True, text=True,
                       env={**os.environ, "NUMBA_NUM_THREADS": "1"}, timeout=300)
    assert r.returncode == 1, r.stderr[-2000:]
    assert "run failed" in r.stderr and "Traceback" not in r.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["status"].startswith("failed:")


def test_one_failing_rank_aborts_the_whole_job(tmp_path):
    """An exception on rank 1 only (injected from outside the package) ends both ranks
    promptly with that rank's message, instead of rank 0 waiting in a collective."""
    case = _case(tmp_path, f"""
scene: drop
resolution: {{L_over_h: 16, h_over_dr: 2.0}}
time: {{end: 1.0, output_every: 0.5}}
output: {{dir: {tmp_path}/run}}
drop: {{radius: 0.2}}
""")
    script = tmp_path / "inject.py"
    script.write_text(f"""
import sys
from mpi4py import MPI
import parsph.simulation as sim
from parsph.__main__ import main

real = sim.Simulation.advance

def advance(self, dt):
    if MPI.COMM_WORLD.Get_rank() == 1 and self.step == 5:
        raise MemoryError("injected failure on rank 1")
    return real(self, dt)

sim.Simulation.advance = advance
sys.exit(main([{case!r}]))
""")
    r = subprocess.run(["mpirun", "-n", "2", "--oversubscribe", sys.executable, str(script)],
                       capture_output=True, text=True, env=MPI_ENV, timeout=90)  # a hang fails here
    assert r.returncode != 0
    assert "rank 1 failed: injected failure on rank 1; aborting all ranks" in r.stderr


def _signal_when_stepping(tmp_path, launcher, sig):
    """(run dir, summary, stderr, exit status) of an endless 2D drop run by ``launcher`` + parsph,
    sent ``sig`` once its stats show it stepping; the checkpoint is at the summary's
    step, a decision step."""
    import time
    run = tmp_path / "run"
    case = _case(tmp_path, f"""
scene: drop
dim: 2
resolution: {{L_over_h: 16, h_over_dr: 2.0}}
time: {{end: 1000.0, output_every: 500.0, stats_every: 10}}
output: {{dir: {run}}}
drop: {{radius: 0.25}}
""")
    proc = subprocess.Popen(launcher + [sys.executable, "-m", "parsph", case], env=MPI_ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    stats = run / "stats.csv"
    deadline = time.time() + 300
    while time.time() < deadline and proc.poll() is None:
        if stats.exists() and len(stats.read_text().splitlines()) >= 4:     # stepping
            break
        time.sleep(0.2)
    assert proc.poll() is None, proc.communicate()
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    summary = json.loads((run / "summary.json").read_text())
    with h5py.File(sorted((run / "checkpoints").glob("ckpt_*.h5"))[-1]) as fh:
        assert int(fh.attrs["step"]) == summary["steps"] and summary["steps"] % 10 == 0
    return run, summary, err, proc.returncode


def test_sigusr1_to_mpirun_ends_a_parallel_run_with_a_checkpoint(tmp_path):
    """mpirun forwards SIGUSR1 to the ranks (a SIGTERM to mpirun kills them a second
    later): both ranks stop at one decision step with a checkpoint and the summary."""
    import signal
    _, summary, err, _ = _signal_when_stepping(tmp_path, ["mpirun", "-n", "2", "--oversubscribe"],
                                               signal.SIGUSR1)
    assert summary["status"].startswith("interrupted by SIGUSR1"), (summary["status"], err)


def test_sigterm_ends_the_run_with_a_checkpoint_and_summary(tmp_path):
    """A Slurm time limit (SIGTERM) loses nothing: checkpoint, summary, and a restart goes on."""
    import signal
    run, summary, err, code = _signal_when_stepping(tmp_path, [], signal.SIGTERM)
    case = str(tmp_path / "case.yaml")
    assert code == 1, err
    assert summary["status"].startswith("interrupted by SIGTERM"), summary["status"]
    assert "--restart latest" in err
    r = subprocess.run([sys.executable, "-m", "parsph", case, "--restart", "latest",
                        "--set", f"time.max_steps={summary['steps'] + 10}"],
                       env=MPI_ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert json.loads((run / "summary.json").read_text())["steps"] == summary["steps"] + 10


def test_post_grid_refine_reads_the_same_column(tmp_path):
    """``post --grid-refine 2`` (cells dr / 2): the 3D column's sub-cell ligament
    radius and eq. 3.6's r_max (what the break-up time and Fig. 3 read) agree with
    the dr grid's to within the sub-cell precision (dr / 8); a bad N names the
    option. (The droplet volume counts whole cells: it moves by up to a half-cell
    shell between grids, not a precision to test here.)"""
    case = _case(tmp_path, f"""
scene: rayleigh_plateau
dim: 3
resolution: {{L_over_h: 24, h_over_dr: 1.5}}
time: {{end: 1.0, output_every: 1.0, max_steps: 2}}
output: {{dir: {tmp_path}/run}}
""")
    run = str(tmp_path / "run")
    r = subprocess.run([sys.executable, "-m", "parsph", case], capture_output=True, text=True, env=MPI_ENV)
    assert r.returncode == 0, r.stderr[-2000:]
    got = {}
    for n in (1, 2):
        r = subprocess.run([sys.executable, "-m", "parsph", "post", run, "--grid-refine", str(n)],
                           capture_output=True, text=True, env=MPI_ENV)
        assert r.returncode == 0, r.stderr[-2000:]
        got[n] = json.loads((tmp_path / "run" / "summary.json").read_text())
        assert got[n]["post_grid_cell_over_dr"] == 1.0 / n
        # two steps in: no break-up, the thread far above the particle scale (dr = r0 / 3.6)
        assert "break-up: none in the snapshots" in r.stdout
        # the headline: the run, its density errors against the target, the drop, the files
        assert "rayleigh_plateau 3D, L/h 24, 46656 particles; 2 steps" in r.stdout
        assert "density error over the run: liquid" in r.stdout and "% target" in r.stdout
        assert "droplets at the last snapshot: 1" in r.stdout and "liquid volume kept" in r.stdout
        assert "ParaView (File > Open):" in r.stdout and "snapshots.xdmf" in r.stdout
        scale = got[n]["ligament_at_particle_scale"]
        assert scale["dr_over_r0"] == pytest.approx(1 / 3.6) and scale["t_plus"] is None
        assert scale["breakup_resolved"] is None and scale["kernel_scale_t_plus"] is None
        assert scale["h_over_r0"] == pytest.approx(1.5 / 3.6)
    precision = got[1]["ligament_radius_over_r0"]["precision_over_r0"]
    lig = [g["ligament_radius_over_r0"]["value"][0] for g in (got[1], got[2])]
    growth = [g["disturbance_growth"]["value"][0] for g in (got[1], got[2])]
    print(f"ligament radius / r0 at t+ 0: {lig[0]:.4f} (dr grid), {lig[1]:.4f} (dr/2); "
          f"r_max - r0: {growth[0]:.4f}, {growth[1]:.4f}")
    assert abs(lig[0] - lig[1]) < precision
    assert abs(growth[0] - growth[1]) < precision
    r = subprocess.run([sys.executable, "-m", "parsph", "post", run, "--grid-refine", "0"],
                       capture_output=True, text=True, env=MPI_ENV)
    assert r.returncode == 2 and "--grid-refine: value '0'" in r.stderr
