"""scripts/branch_run.py: a run continued from its checkpoint with other flow keys."""
import json
import os
import subprocess
import sys

import yaml

from ..conftest import ROOT
from ..helpers import MPI_ENV

SCRIPT = os.path.join(ROOT, "scripts", "branch_run.py")


def _run(*args):
    return subprocess.run([sys.executable, *args], capture_output=True, text=True, env=MPI_ENV, cwd=ROOT)


def test_branch_changes_only_the_flow_keys_given_and_continues(tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text(f"""
scene: rayleigh_plateau
dim: 2
resolution: {{L_over_h: 24, h_over_dr: 1.5}}
flow: {{epsilon: 0.5}}
time: {{end: 1.0, output_every: 1.0, max_steps: 6}}
output: {{dir: {tmp_path}/src}}
""")
    r = _run("-m", "parsph", str(case))
    assert r.returncode == 0, r.stderr[-2000:]
    src, dst = tmp_path / "src", tmp_path / "dst"
    r = _run(SCRIPT, str(src), str(dst), "--set", "flow.epsilon=0")
    assert r.returncode == 0, r.stderr[-2000:]
    old = yaml.safe_load((src / "case.yaml").read_text())
    new = yaml.safe_load((dst / "case.yaml").read_text())
    assert new["flow"]["epsilon"] == 0.0 and old["flow"]["epsilon"] == 0.5
    # the sound speeds are pinned, so the time step and B are the source's
    for k in ("sound_speed_l", "sound_speed_g", "B", "t_c", "dr"):
        assert new["derived"][k] == old["derived"][k], k
    r = _run("-m", "parsph", str(dst / "case.yaml"), "--restart", "latest", "--set", "time.max_steps=10")
    assert r.returncode == 0, r.stderr[-2000:]
    summary = json.loads((dst / "summary.json").read_text())
    assert summary["steps"] == 10, summary["steps"]
    assert "epsilon=0.5" not in summary["stages"], summary["stages"]
    # only flow keys, and never over an existing directory
    r = _run(SCRIPT, str(src), str(tmp_path / "other"), "--set", "time.end=3")
    assert r.returncode != 0 and "only flow.* keys" in r.stderr
    r = _run(SCRIPT, str(src), str(dst), "--set", "flow.epsilon=0.25")
    assert r.returncode != 0 and "exists" in r.stderr
