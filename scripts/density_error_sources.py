"""Where a phase's density error sits in a run's snapshots: its worst particles'
distance to the other phase, speed and radial velocity.

    python scripts/density_error_sources.py RUN_DIR [--phase gas|liquid] [--worst N] [--every K]

For each K-th snapshot prints the phase's largest |rho / rho0 - 1|, how many
particles exceed the run's ``flow.density_error_target``, and for its N worst
particles the median (10th / 90th percentiles) of the distance to the nearest
particle of the other phase in h, of the speed in units of the scene's velocity
scale, and of the radial velocity about the box's axis (the Rayleigh-Plateau
column's axis, x in 2D and 3D); then the other phase's largest speed.
A density error carried by fast particles beside the interface is a spurious
current; one spread over the phase is the sound speed's.
"""
import argparse
import glob
import os

import h5py
import numpy as np

from parsph.case import Case


def _nearest(x_from, x_to, length):
    """Distance from each row of ``x_from`` to the nearest of ``x_to`` (periodic box)."""
    best = np.full(len(x_from), np.inf)
    for k in range(0, len(x_to), 4096):
        d = x_from[:, None, :] - x_to[None, k:k + 4096, :]
        d -= np.round(d / length) * length
        best = np.minimum(best, np.sqrt((d * d).sum(-1)).min(1))
    return best


def _radial_velocity(x, v, length):
    """Velocity away from the column's axis, the line y = z = L/2 (3D) or y = L/2
    (2D) along x; 0 on the axis."""
    radial = x[:, 1:] - 0.5 * length
    r = np.linalg.norm(radial, axis=1)
    return (v[:, 1:] * radial).sum(1) / np.where(r > 0, r, 1.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--phase", choices=("gas", "liquid"), default="gas")
    ap.add_argument("--worst", type=int, default=100)
    ap.add_argument("--every", type=int, default=1)
    a = ap.parse_args()
    case = Case.from_run_dir(a.run_dir)
    d = case.derived
    want = 0 if a.phase == "gas" else 1
    rho0 = d.rho_g if want == 0 else d.rho_l
    u = d.velocity_scale
    pct = (10, 50, 90)
    for fn in sorted(glob.glob(os.path.join(a.run_dir, "snapshots", "snap_*.h5")))[::a.every]:
        with h5py.File(fn, "r") as f:
            part = f["particles"]
            phase, rho, x, v = part["phase"][:], part["rho"][:], part["x"][:], part["v"][:]
            t_plus = float(f.attrs["t_plus"])
        mine, other = np.flatnonzero(phase == want), np.flatnonzero(phase != want)
        if not len(mine) or not len(other):
            continue
        err = np.abs(rho[mine] / rho0 - 1.0)
        worst = mine[np.argsort(-err)[:a.worst]]
        dist = _nearest(x[worst], x[other], d.L) / d.h
        speed = np.linalg.norm(v[worst], axis=1) / u
        v_r = _radial_velocity(x[worst], v[worst], d.L) / u
        print(f"t+ {t_plus:.2f}: {a.phase} max error {100 * err.max():.2f} %, "
              f"{int((err > d.density_error_target).sum())} over {100 * d.density_error_target:g} %; "
              f"worst {len(worst)}: to the other phase {np.percentile(dist, pct).round(2)} h, "
              f"speed {np.percentile(speed, pct).round(2)}, radial velocity "
              f"{np.percentile(v_r, pct).round(2)}; the other phase's largest speed "
              f"{np.linalg.norm(v[other], axis=1).max() / u:.2f}")


if __name__ == "__main__":
    main()
