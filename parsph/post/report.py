"""``python -m parsph post RUN_DIR``: figures of a run from its stats and snapshots.

Writes ``RUN_DIR/figures/``:

* ``stats.png``: kinetic energy, liquid/gas density errors and, for the
  Rayleigh-Plateau scene, the column's neck and bulge (eq. 3.6) against t+;
* ``particles.png``: the particles (liquid dark) at a row of output times,
  like the paper's Fig. 1/5 (the xy plane; in 3D the liquid seen along z).

and adds ``min_neck_over_r0`` (with its t+) to ``summary.json``. The paper's
grid-based interface, break-up time and droplets are the post-processing
issue's work.
"""
import csv
import json
import os

import numpy as np

from ..io.snapshot import list_snapshots, read_snapshot


def _stats(run_dir):
    with open(os.path.join(run_dir, "stats.csv")) as fh:
        rows = list(csv.DictReader(fh))
    cols = {}
    for k in rows[0]:
        try:
            cols[k] = np.array([float(r[k]) for r in rows])
        except ValueError:
            cols[k] = [r[k] for r in rows]
    return cols


def post_run(run_dir, n_panels=6):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = os.path.join(run_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    st = _stats(run_dir)
    t = st["t_plus"]
    results = {}
    has_column = "neck_over_r0" in st
    fig, axes = plt.subplots(1, 3 if has_column else 2, figsize=(13 if has_column else 9, 3.6))
    axes[0].semilogy(t, st["kinetic_energy"])
    axes[0].set(xlabel="t+", ylabel="kinetic energy")
    axes[1].plot(t, 100 * st["max_density_error_liquid"], label="liquid")
    axes[1].plot(t, 100 * st["max_density_error_gas"], label="gas")
    axes[1].set(xlabel="t+", ylabel="max |rho/rho0 - 1| (%)")
    axes[1].legend()
    if has_column:
        axes[2].plot(t, st["neck_over_r0"], label="neck half-width / r0")
        axes[2].plot(t, st["rmax_over_r0"], label="(r_max - r0)/r0 (eq. 3.6)")
        axes[2].set(xlabel="t+")
        axes[2].legend()
        k = int(np.argmin(st["neck_over_r0"]))
        results["min_neck_over_r0"] = {"value": float(st["neck_over_r0"][k]), "t_plus": float(t[k])}
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "stats.png"), dpi=110)
    plt.close(fig)

    snaps = list_snapshots(run_dir)
    if snaps:
        pick = [snaps[i] for i in np.unique(np.linspace(0, len(snaps) - 1, n_panels).round().astype(int))]
        fig, axes = plt.subplots(1, len(pick), figsize=(2.6 * len(pick), 2.9), squeeze=False)
        for ax, path in zip(axes[0], pick):
            fields, attrs = read_snapshot(path)
            x, ph = fields["x"], fields["phase"]
            if attrs["dim"] == 3:
                sel = ph == 1
                ax.scatter(x[sel, 0], x[sel, 1], s=0.2, c="k", lw=0)
            else:
                ax.scatter(x[ph == 0, 0], x[ph == 0, 1], s=0.3, c="#9ecae1", lw=0)
                ax.scatter(x[ph == 1, 0], x[ph == 1, 1], s=0.3, c="#08306b", lw=0)
            ax.set_aspect("equal")
            ax.set(xlim=(0, 1), ylim=(0, 1), xticks=[], yticks=[], title=f"t+ = {attrs['t_plus']:.2f}")
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "particles.png"), dpi=130)
        plt.close(fig)
    path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else {}
    summary.update(results)
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2)
    return results
