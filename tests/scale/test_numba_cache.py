"""Eight ranks starting together on an empty Numba cache: rank 0 compiles, the
others load, and the run completes (numba issues 4807, 10434: a race on the
cache's index otherwise)."""
import json
import subprocess
import sys

from ..helpers import MPI_ENV


def test_eight_ranks_on_an_empty_cache(tmp_path):
    cache = tmp_path / "numba_cache"
    case = tmp_path / "case.yaml"
    case.write_text(f"scene: rayleigh_plateau\ndim: 2\nresolution: {{L_over_h: 24}}\n"
                    f"time: {{end: 1.0, output_every: 1.0, max_steps: 20}}\n"
                    f"output: {{dir: {tmp_path}/run}}\n")
    r = subprocess.run(["mpirun", "--oversubscribe", "-n", "8", sys.executable, "-m", "parsph", str(case)],
                       env={**MPI_ENV, "NUMBA_CACHE_DIR": str(cache)}, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "kernels compiled or loaded on rank 0" in r.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["n_ranks"] == 8 and summary["steps"] == 20 and summary["status"] == "completed"
    assert any(cache.rglob("*.nbi"))
