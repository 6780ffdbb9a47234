"""Slurm templates are valid bash, carry the settings a cluster needs, and their
rank counts fit their cases (checked with `parsph plan`)."""
import os
import re
import subprocess
import sys

import pytest

from parsph.case import load_case
from parsph.tools.plan import plan, recommend, report, thread_factor

from ..conftest import ROOT

JOBS = os.path.join(ROOT, "jobs")
TEMPLATES = ["rp2d.slurm", "rp3d.slurm", "run.slurm"]


def _sbatch(text, key):
    m = re.search(rf"^#SBATCH --{key}=(\S+)", text, re.M)
    return m.group(1) if m else None


@pytest.mark.parametrize("name", TEMPLATES + ["study.slurm", "parsph_run.sh", "chain.sh"])
def test_valid_bash(name):
    assert subprocess.run(["bash", "-n", os.path.join(JOBS, name)]).returncode == 0


def test_shared_body_has_the_cluster_settings():
    body = open(os.path.join(JOBS, "parsph_run.sh")).read()
    for needle in ("--kill-on-bad-exit=1", "SRUN_CPUS_PER_TASK", '-c "$SRUN_CPUS_PER_TASK"',
                   "HDF5_USE_FILE_LOCKING=FALSE", "module load", "--restart auto",
                   "python -m parsph compile", "NUMBA_CACHE_DIR", "NUMBA_NUM_THREADS"):
        assert needle in body, needle
    chain = open(os.path.join(JOBS, "chain.sh")).read()
    assert "--dependency=afterany" in chain


def test_study_template_signals_before_the_limit_and_kills_on_a_bad_exit():
    """A study job killed at its limit keeps its running case's work (SIGTERM to the
    job steps, two minutes before, parsph checkpoints and stops), and one failing
    rank ends its srun step at once (SLURM_KILL_BAD_EXIT, srun's --kill-on-bad-exit)."""
    text = open(os.path.join(JOBS, "study.slurm")).read()
    signal = _sbatch(text, "signal")
    assert signal is not None and re.fullmatch(r"TERM@(\d+)", signal), signal
    # not B: (the batch shell only): the case's ranks must receive it
    assert 60 <= int(signal.split("@")[1]) <= 600
    assert re.search(r"^export SLURM_KILL_BAD_EXIT=1$", text, re.M)
    assert 'launcher: "srun --kill-on-bad-exit=1 -n {ranks}"' in text
    # the directives come before the first command, where sbatch reads them
    first_command = re.search(r"^[^#\n]", text, re.M).start()
    assert text.index("#SBATCH --signal=") < first_command


@pytest.mark.parametrize("name", TEMPLATES)
def test_template_rank_count_fits_its_case(name):
    text = open(os.path.join(JOBS, name)).read()
    assert "source jobs/parsph_run.sh" in text and "#SBATCH --signal=TERM@" in text
    case_file = re.search(r"^CASE=\$\{CASE:-(\S+)\}", text, re.M).group(1)
    ranks = int(_sbatch(text, "nodes")) * int(_sbatch(text, "ntasks-per-node"))
    threads = int(_sbatch(text, "cpus-per-task"))
    p = plan(load_case(os.path.join(ROOT, case_file)), ranks, threads, int(_sbatch(text, "nodes")))
    assert ranks <= p["rank_limit"], p["warnings"]
    r = subprocess.run([sys.executable, "-m", "parsph", "plan", os.path.join(ROOT, case_file),
                        "--ranks", str(ranks), "--threads", str(threads)],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and "exceed the limit" not in r.stdout, r.stdout + r.stderr


def test_plan_warns_past_the_rank_limit_and_counts_ghosts():
    case = load_case(os.path.join(ROOT, "cases", "rp3d_L128.yaml"))
    p = plan(case, 64)
    assert p["rank_limit"] == 55 and any("exceed the limit" in w for w in p["warnings"])
    # ghosts: two halos of 2.3 h / dr lattice planes, whatever the rank count
    assert p["ghosts_per_rank"] == round(2 * 2.3 * 1.5625 * 200 ** 2) == plan(case, 8)["ghosts_per_rank"]
    assert plan(case, 25)["plane_imbalance"] == 0 and plan(case, 32)["plane_imbalance"] > 0.1
    assert plan(case, 32)["balanced_rank_counts"][0] in (25, 40)


def test_plan_cores_recommends_the_fastest_feasible_split():
    case = load_case(os.path.join(ROOT, "cases", "rp3d_L128.yaml"))
    best = recommend(case, 256, nodes=4)
    feasible = [plan(case, 256 // t, t, 4) for t in (1, 2, 4, 8, 16, 32, 64)]
    feasible = [p for p in feasible if p["ranks"] <= p["rank_limit"]]
    assert best["ranks"] * best["threads"] == 256 and best["ranks"] <= best["rank_limit"]
    assert best["wall_seconds"] == min(p["wall_seconds"] for p in feasible)
    # 256 single-thread ranks would exceed the 55 slabs L/h = 128 allows
    assert best["threads"] > 1
    # Amdahl: the second thread buys less than a second rank's worth of speed
    assert 0.5 < thread_factor(3, 2) < 0.56 and thread_factor(3, 1) == 1.0
    r = subprocess.run([sys.executable, "-m", "parsph", "plan", os.path.join(ROOT, "cases", "rp3d_L128.yaml"),
                        "--cores", "256", "--nodes", "4"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0 and f"{best['ranks']} ranks x {best['threads']} threads" in r.stdout
    r = subprocess.run([sys.executable, "-m", "parsph", "plan", os.path.join(ROOT, "cases", "rp3d_L128.yaml"),
                        "--cores", "8", "--ranks", "8"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "not both" in r.stderr


def test_plan_measure_times_the_case_here_and_plans_with_that_cost():
    from parsph.tools.calibrate import CAP, capped_copy, lattice_cost
    from parsph.tools.plan import COST

    case = load_case(os.path.join(ROOT, "cases", "rp2d_L64.yaml"), ["resolution.L_over_h=24"])
    cost, timed = lattice_cost(case, steps=2)
    assert timed is case
    # a real timing of the real kernels: within a factor 20 of the built-in 2D cost either way
    assert COST[2] / 20 < cost < 20 * COST[2]
    # on one rank (no communication term) the planned step is linear in the cost
    base, scaled = plan(case, 1, cost=cost), plan(case, 1, cost=2 * cost)
    assert scaled["cost_measured"] and not plan(case, 1)["cost_measured"]
    assert scaled["seconds_per_step"] == pytest.approx(2 * base["seconds_per_step"], rel=1e-12)
    assert base["cost_per_particle_step"] == cost
    # larger cases are timed at the cap, one process holding them
    big = load_case(os.path.join(ROOT, "cases", "rp3d_L128.yaml"))
    assert capped_copy(big).resolution.L_over_h == CAP[3] and capped_copy(big).dim == 3
    r = subprocess.run([sys.executable, "-m", "parsph", "plan", os.path.join(ROOT, "cases", "rp2d_L64.yaml"),
                        "--set", "resolution.L_over_h=24", "--ranks", "2", "--measure", "2"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert "measured on this machine" in r.stdout and "the measured cost" in r.stdout
    r = subprocess.run([sys.executable, "-m", "parsph", "plan", os.path.join(ROOT, "cases", "rp2d_L64.yaml"),
                        "--ranks", "2", "--measure", "0"], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and "--measure 0" in r.stderr


def test_plan_prices_a_two_size_particle_step_at_the_measured_ratio():
    """A two-size case: its own particle count and the finest h's steps, each
    particle-step at plan.MULTIRES times the one-size cost (benchmarks/two_sizes.py)."""
    from parsph.tools.plan import MULTIRES
    one = plan(load_case(os.path.join(ROOT, "cases/rp2d_L64.yaml")), 2)
    two = plan(load_case(os.path.join(ROOT, "cases/rp2d_L64_multires.yaml")), 2)
    assert two["particles"] == 10240 and one["particles"] == 16384
    assert two["steps"] == one["steps"]
    assert two["cost_per_particle_step"] == pytest.approx(MULTIRES[2] * one["cost_per_particle_step"],
                                                          rel=1e-12)


def test_plan_prices_the_band_following_the_interface_at_its_measured_ratio():
    """fine_zone: interface: each particle-step at plan.MULTIRES_INTERFACE times the
    one-size cost (a developed flow's, relaxations included; benchmarks/profile_step.py),
    and the report says so."""
    from parsph.tools.plan import MULTIRES_INTERFACE
    one = plan(load_case(os.path.join(ROOT, "cases/rp2d_L64.yaml")), 2)
    band = plan(load_case(os.path.join(ROOT, "cases/rp2d_L64_interface.yaml")), 2)
    assert band["follows_interface"]
    assert band["cost_per_particle_step"] == pytest.approx(
        MULTIRES_INTERFACE[2] * one["cost_per_particle_step"], rel=1e-12)
    assert any("1.76x the uniform one" in line for line in report(band))
