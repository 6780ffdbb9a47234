"""Growth rate of the first Fourier mode of a 3D column run against linear theory.

    python scripts/linear_growth.py RUN_DIR [--from T0] [--to T1]

Prints the fitted w t_c (the linear solution from A(0) = 0 with the relation's
other root -(w + b), parsph/scenes/rayleigh_plateau/linear_growth.py), the
theory's and their relative difference, the same fit as c sinh(w t) (the
relation's viscous root left out; it reads w low), and the amplitudes per
snapshot.
"""
import argparse
import json

from parsph.case import Case
from parsph.scenes.rayleigh_plateau.linear_growth import (
    fit_growth,
    fit_misfit,
    growth_history,
    theory_for,
    viscous_term_for,
)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--from", dest="t0", type=float, default=0.6)
    ap.add_argument("--to", dest="t1", type=float, default=3.0)
    a = ap.parse_args()
    t, amp = growth_history(a.run_dir)
    case = Case.from_run_dir(a.run_dir)
    sel = (t >= a.t0 - 1e-9) & (t <= a.t1 + 1e-9)
    b = viscous_term_for(case)
    w, c = fit_growth(t[sel], amp[sel], viscous=b)
    w_sinh, c_sinh = fit_growth(t[sel], amp[sel])
    theory = theory_for(case)
    print(json.dumps({"fit_t_plus": [a.t0, a.t1], "omega_tc_fit": w, "omega_tc_theory": theory,
                      "relative_difference": w / theory - 1.0, "c": c, "viscous_term": b,
                      "misfit": fit_misfit(t[sel], amp[sel], w, c, viscous=b),
                      "omega_tc_fit_sinh": w_sinh,
                      "misfit_sinh": fit_misfit(t[sel], amp[sel], w_sinh, c_sinh),
                      "t_plus": t.round(4).tolist(), "amplitude_over_r0": amp.round(6).tolist()},
                     indent=1))


if __name__ == "__main__":
    main()
