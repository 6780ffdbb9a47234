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

from parsph.scenes.rayleigh_plateau.linear_growth import fit_run


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--from", dest="t0", type=float, default=0.6)
    ap.add_argument("--to", dest="t1", type=float, default=3.0)
    a = ap.parse_args()
    f = fit_run(a.run_dir, a.t0, a.t1)
    w, theory = f["w"], f["theory"]
    print(json.dumps({"fit_t_plus": [a.t0, a.t1], "omega_tc_fit": w, "omega_tc_theory": theory,
                      "relative_difference": w / theory - 1.0, "c": f["c"], "viscous_term": f["viscous"],
                      "misfit": f["misfit"], "omega_tc_fit_sinh": f["w_sinh"],
                      "misfit_sinh": f["misfit_sinh"], "t_plus": f["t_plus"].round(4).tolist(),
                      "amplitude_over_r0": f["amplitude"].round(6).tolist()},
                     indent=1))


if __name__ == "__main__":
    main()
