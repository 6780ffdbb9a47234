"""Where a run's particles are, against where the resolution is needed
(``resolution.fine_zone: interface``; docs/performance.md, "What the paper's
resolutions need"):

    python benchmarks/band_census.py CKPT [RADIUS_OVER_H ...]

Reads one checkpoint (a band run's or a uniform one's) and prints its
particles by level and phase, then for each radius (in units of the finest h;
default the case's band, the band with the merge margin, and half the band)
the share of the gas volume within that distance of a liquid particle and the
particles a band of exactly that width would hold (the liquid and that gas
fine, the rest of the gas coarse, k^D fine volumes each; for a uniform run
k = 2), and the share of the liquid within that distance of the gas (what
stays fine of a liquid whose interior coarsens). For a band run it
also prints the fine gas beyond the merge reach (``adaptive.InterfaceRefinement``:
``fine_radius`` + 2 k dr) and how many of those a merge would take now (whole
groups of k^D in one coarse cell): the fine particles the band keeps that no
rule of it asks for. One process, no time stepping.
"""
import sys

import h5py
import numpy as np

from parsph.adaptive import LIQUID, InterfaceRefinement
from parsph.case import Case
from parsph.kernels.proximity import any_within
from parsph.physics.refinement import coarse_cells, merge_groups


def census(path, radii_over_h=()):
    with h5py.File(path, "r") as f:
        g = f["particles"]
        x, phase, level, ids = g["x"][:], g["phase"][:], g["level"][:], g["id"][:]
        case = Case.from_stored(f.attrs["case"])
        t_plus = float(f.attrs["t_plus"])
    d, r, dim = case.derived, case.resolution, case.dim
    two = d.coarse_factor > 1
    k = d.coarse_factor if two else 2       # a uniform run: the band it could be
    box = (np.zeros(dim), np.full(dim, d.L), np.ones(dim, np.bool_))
    print(f"{path}: t+ {t_plus:.3f}, {dim}D, finest L/h {r.L_over_h:g}, h {d.h:.5g}, k {k}, "
          f"{len(x)} particles")
    for lev in np.unique(level):
        for ph in np.unique(phase):
            n = int(((level == lev) & (phase == ph)).sum())
            print(f"  level {lev} {'liquid' if ph == LIQUID else 'gas'}: {n}")
    liquid, gas = x[phase == LIQUID], phase != LIQUID
    volume = np.where(level == 1, float(k ** dim), 1.0) if two else np.ones(len(x))
    fine_volumes = volume[gas].sum()
    n_liquid = int((~gas).sum())
    if not radii_over_h:
        band = r.fine_radius / d.h if two else 4.0
        radii_over_h = (band, band + 2.0 * k * d.dr / d.h, 0.5 * band)
    for q in radii_over_h:
        near = any_within(x[gas], q * d.h, liquid, *box)
        share = volume[gas][near].sum() / fine_volumes
        sharp = n_liquid + share * fine_volumes + (1.0 - share) * fine_volumes / k ** dim
        wet = any_within(liquid, q * d.h, x[gas], *box).mean()
        print(f"  within {q:.2f} h of the liquid: {100 * share:.1f} % of the gas volume; "
              f"a band of that width holds {sharp:.0f} particles (the liquid within {q:.2f} h "
              f"of the gas: {100 * wet:.1f} %)")
    if two and r.fine_zone == "interface":
        refinement = InterfaceRefinement(case)      # its merge reach, cells and group size
        reach = refinement.merge_beyond
        rows = np.flatnonzero(gas & (level == 0))
        beyond = rows[~any_within(x[rows], reach, liquid, *box)]
        cells = coarse_cells(x[beyond], d.L, refinement.dr_coarse, refinement.offset)
        order, _ = merge_groups(cells, phase[beyond], ids[beyond], refinement.size)
        print(f"  fine gas beyond the merge reach ({reach / d.h:.2f} h): {len(beyond)} "
              f"({100 * len(beyond) / len(rows):.1f} % of the fine gas), {len(order)} of them "
              f"in whole groups a merge takes")

if __name__ == "__main__":
    census(sys.argv[1], tuple(float(a) for a in sys.argv[2:]))
