"""The linear Rayleigh-Plateau instability in 3D at the shipped defaults
(cases/rp3d_linear.yaml: k r0 = 0.628, a tenth of the paper's start, epsilon
0.1 as in the 3D cases): the
first Fourier mode of the slice radii grows at the viscous linear-theory rate
(parsph/scenes/rayleigh_plateau/linear_growth.py: w t_c = 0.301) within 5 %, the goal. Two
ranks, about 10 minutes: make test-slow."""
import os
import subprocess
import sys

import pytest

from parsph.case import Case, load_case
from parsph.scenes.rayleigh_plateau.linear_growth import fit_growth, fit_misfit, growth_history, theory_for

from ..conftest import CASES
from ..helpers import MPI_ENV


@pytest.mark.slow
def test_small_amplitude_column_grows_at_the_linear_rate(tmp_path):
    out = tmp_path / "lin"
    cmd = ["mpirun", "--oversubscribe", "-n", "2", sys.executable, "-m", "parsph",
           os.path.join(CASES, "rp3d_linear.yaml"), "--set", f"output.dir={out}"]
    subprocess.run(cmd, check=True, env=MPI_ENV, timeout=3600)
    case = Case.from_run_dir(str(out))                  # theory_for reads a Case
    assert case.derived.background_pressure_acts == "transport"
    # the interface term the 3D cases ship: the goal holds for whatever epsilon ships
    assert case.flow["epsilon"] == load_case(os.path.join(CASES, "rp3d_L32.yaml")).flow["epsilon"]
    t, amp = growth_history(str(out))
    sel = (t >= 0.6 - 1e-9) & (t <= 3.0 + 1e-9)
    w, c = fit_growth(t[sel], amp[sel])
    misfit = fit_misfit(t[sel], amp[sel], w, c)
    theory = theory_for(case)
    print(f"w t_c fitted over t+ 0.6-3.0: {w:.4f}, theory {theory:.4f} ({100 * (w / theory - 1):+.1f} %); "
          f"misfit {100 * misfit:.2f} %; A(3) = {amp[-1]:.4f} r0")
    assert theory == pytest.approx(0.301, abs=0.001)
    assert misfit < 0.005                        # it follows c sinh(w t)
    assert abs(w / theory - 1.0) <= 0.05
    assert amp[-1] > 2.0 * amp[sel][0]           # it grew: not a decaying or neutral mode
