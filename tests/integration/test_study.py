"""The study command: validation, Richardson extrapolation, a real two-case study."""
import json
import os
import subprocess
import sys

import pytest
import yaml

from parsph.post.study_report import richardson
from parsph.study import StudyError, load_study

from ..conftest import CASES


def test_richardson_recovers_a_first_order_limit():
    h = [1 / 32, 1 / 64, 1 / 128]
    t = [1.7 - 3.0 * x for x in h]                 # t(h) = 1.7 - 3 h exactly
    ext, order, _ = richardson(t, 2.0)
    assert ext == pytest.approx(1.7, rel=1e-12)
    assert order == pytest.approx(1.0, rel=1e-9)
    t2 = [1.7 - 3.0 * x * x for x in h]            # second order
    ext, order, _ = richardson(t2, 2.0)
    assert ext == pytest.approx(1.7, rel=1e-12) and order == pytest.approx(2.0, rel=1e-9)
    ext, order, method = richardson([1.0, 1.2, 1.1], 2.0)
    assert ext is None and "not monotone" in method


def _write(tmp_path, **study):
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(study))
    return str(path)


def test_study_file_errors_name_key_and_value(tmp_path):
    base = os.path.join(CASES, "taylor_green2d.yaml")
    with pytest.raises(StudyError, match="'ranks'.*0"):
        load_study(_write(tmp_path, base=base, dir=str(tmp_path / "s"), ranks=0,
                          vary={"key": "resolution.L_over_h", "values": [16, 24]}))
    with pytest.raises(StudyError, match="unknown"):
        load_study(_write(tmp_path, base=base, dir="d", vary={"key": "x", "values": [1, 2]}, rank=2))
    # a bad value of the varied key is caught before anything runs, with the case's message
    with pytest.raises(StudyError, match="L_over_h.*4"):
        load_study(_write(tmp_path, base=base, dir="d",
                          vary={"key": "resolution.L_over_h", "values": [16, 4]}))


def test_taylor_green_study_end_to_end_and_resumable(tmp_path):
    """Two Taylor-Green resolutions: table with the analytic error beside the wall time."""
    study_dir = tmp_path / "tg"
    path = _write(tmp_path, base=os.path.join(CASES, "taylor_green2d.yaml"), dir=str(study_dir),
                  vary={"key": "resolution.L_over_h", "values": [16, 24]},
                  set=["time.end=0.06", "time.output_every=0.03"])
    cmd = [sys.executable, "-m", "parsph", "study", path]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    rep = json.load(open(study_dir / "study.json"))
    assert rep["key"] == "resolution.L_over_h"
    assert [r["value"] for r in rep["rows"]] == [16, 24]
    for r in rep["rows"]:
        assert r["wall_seconds"] > 0 and r["particle_steps"] > 0
        assert 0 <= r["error"] < 0.2        # decay rate against exp(-4 nu k^2 t)
    assert (study_dir / "error_vs_runtime.png").stat().st_size > 0
    assert "kinetic-energy decay rate" in (study_dir / "study.md").read_text()
    stamp = os.path.getmtime(study_dir / "L_over_h_16" / "summary.json")
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and "completed earlier, kept" in out.stderr
    assert os.path.getmtime(study_dir / "L_over_h_16" / "summary.json") == stamp
    # a raised end time continues the completed runs from their last checkpoints
    path = _write(tmp_path, base=os.path.join(CASES, "taylor_green2d.yaml"), dir=str(study_dir),
                  vary={"key": "resolution.L_over_h", "values": [16, 24]},
                  set=["time.end=0.09", "time.output_every=0.03"])
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0 and out.stderr.count("continuing from its last checkpoint") == 2, \
        out.stderr[-2000:]
    for L in (16, 24):
        s = json.load(open(study_dir / f"L_over_h_{L}" / "summary.json"))
        assert s["status"] == "completed" and abs(s["t_end_plus"] - 0.09) < 1e-9
        assert "restarted_from" in s and "analytic" in s        # and post ran again
