"""The paper's 2D case (We 1.4, Re 18, ratios 1000/100) runs to t+ = 2 without blowing up."""
import csv
import os

import pytest

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.simulation import run

from ..conftest import CASES


def _run(tmp_path, L_over_h, extra=()):
    from mpi4py import MPI
    case = load_case(os.path.join(CASES, "rp2d_L64.yaml"),
                     [f"resolution.L_over_h={L_over_h}", f"output.dir={tmp_path}/rp",
                      "time.output_every=0.5", *extra])
    summary = run(case, Slabs(MPI.COMM_SELF, case), case.output.dir)
    rows = list(csv.DictReader(open(os.path.join(case.output.dir, "stats.csv"))))
    return case, summary, rows


def acoustic_bound(case):
    """Density response to the paper's non-solenoidal start (eq. 3.2).

    div u0 = 2 pi u0 / L in the liquid is relieved by sideways flow across the
    column's half-width r0 at the liquid's sound speed, so the liquid density
    departs by about |div u0| r0 / s_l = 2 pi u0 r0 / (L s_l): linear in
    u0 / s_l, not the (u0/s_l)^2 of a steady flow (measured at L/h = 64 to
    t+ = 0.3: 5.0 % at s_l = 10, 2.5 % at s_l = 20).
    """
    d, p = case.derived, case.params
    return 2 * 3.141592653589793 * p["u0"] * p["r0"] / (d.L * d.sound_speed_l)


def _check(summary, rows, density_bound, before_breakup_only=False):
    """Completed to t+ = 2 (the run's own blow-up check: NaN or density error > 50 %),
    liquid density error below ``density_bound`` (over the whole run, or until the
    neck first pinches when ``before_breakup_only``), and the neck thinned."""
    assert summary["status"] == "completed"
    assert float(rows[-1]["t_plus"]) == pytest.approx(2.0, abs=1e-9)
    span = rows
    if before_breakup_only:
        k = next((i for i, r in enumerate(rows) if float(r["neck_over_r0"]) == 0.0), len(rows))
        span = rows[:k]
        assert len(span) > 50
    err = max(float(r["max_density_error_liquid"]) for r in span)
    necks = [(float(r["t_plus"]), float(r["neck_over_r0"])) for r in rows]
    print(f"max liquid density error {100 * err:.2f} %; neck/r0: " +
          ", ".join(f"t+={t:.2f}: {n:.3f}" for t, n in necks[:: max(1, len(necks) // 8)]))
    assert err < density_bound
    # the neck visibly thins: at t+ = 2 well below its initial half-width
    assert necks[-1][1] < 0.6 * necks[0][1]


def test_rp2d_coarse_runs_to_t2(tmp_path):
    """L/h = 32 with the default sound speed (s_l = 10 u0).

    Until the first pinch-off the liquid density follows the acoustic estimate
    of the non-solenoidal start; after it, the retracting threads add their own
    fluctuations (6.4 % measured late in the run), checked only by the solver's
    blow-up guard.
    """
    case, summary, rows = _run(tmp_path, 32)
    _check(summary, rows, density_bound=acoustic_bound(case), before_breakup_only=True)


@pytest.mark.slow
def test_rp2d_L64_runs_to_t2_below_one_percent(tmp_path):
    """L/h = 64, the paper's case, with s_l = 60 u0: liquid density error below 1 %."""
    case, summary, rows = _run(tmp_path, 64, ["flow.sound_speed_l=60"])
    _check(summary, rows, density_bound=0.01)
