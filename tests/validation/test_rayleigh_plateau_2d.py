"""The paper's 2D case (We 1.4, Re 18, ratios 1000/100) runs to t+ = 2 without blowing up."""
import csv
import os

import pytest

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import run

from ..conftest import CASES


def _run(tmp_path, L_over_h):
    from mpi4py import MPI
    case = load_case(os.path.join(CASES, "rp2d_L64.yaml"),
                     [f"resolution.L_over_h={L_over_h}", f"output.dir={tmp_path}/rp",
                      "time.output_every=0.5"])
    summary = run(case, Slabs(MPI.COMM_SELF, case), case.output.dir)
    rows = list(csv.DictReader(open(os.path.join(case.output.dir, "stats.csv"))))
    return summary, rows


def _check(summary, rows, density_bound):
    assert summary["status"] == "completed"
    assert float(rows[-1]["t_plus"]) == pytest.approx(2.0, abs=1e-9)
    err = max(float(r["max_density_error_liquid"]) for r in rows)
    necks = [(float(r["t_plus"]), float(r["neck_over_r0"])) for r in rows]
    print(f"max liquid density error {100 * err:.2f} %; neck/r0: " +
          ", ".join(f"t+={t:.2f}: {n:.3f}" for t, n in necks[:: max(1, len(necks) // 8)]))
    assert err < density_bound
    # the neck visibly thins: at t+ = 2 well below its initial half-width
    assert necks[-1][1] < 0.6 * necks[0][1]


def test_rp2d_coarse_runs_to_t2(tmp_path):
    """L/h = 32: the same physics at a test size."""
    summary, rows = _run(tmp_path, 32)
    _check(summary, rows, density_bound=0.03)


@pytest.mark.slow
def test_rp2d_L64_runs_to_t2(tmp_path):
    summary, rows = _run(tmp_path, 64)
    _check(summary, rows, density_bound=0.01)
