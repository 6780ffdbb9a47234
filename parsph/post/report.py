"""``python -m parsph post RUN_DIR``: figures of a run from its stats and snapshots.

Writes ``RUN_DIR/figures/``:

* ``stats.png``: kinetic energy, liquid/gas density errors and, for the
  Rayleigh-Plateau scene, the column's neck and bulge (eq. 3.6) against t+;
* ``particles.png``: the particles (liquid dark) at a row of output times,
  like the paper's Fig. 1/5 (the xy plane; in 3D the liquid seen along z).

and whatever the scene's post hook adds (its ``POST`` in ``parsph/scenes``);
for the Rayleigh-Plateau scene the paper's grid-based analysis
(:mod:`parsph.post.column`):

* ``interface.png``: the c = 0.5 isoline (2D) of the colour grid at a row of
  times (Figs. 2, 4, 5); in 3D the c = 0.5 contour of the central xy slice;
* ``isosurface.png`` (3D): the c = 0.5 isosurface at a row of times
  (:mod:`parsph.post.isosurface`, marching tetrahedra);
* ``growth.png``: the disturbance growth of eq. 3.6 against t+ (Figs. 3, 8),
  with the curves of the runs given by ``compare`` (``post --compare DIR ...``);
* ``breakup_profile.png``: the colour along the axis at the first snapshot
  after break-up (Fig. 6);

and adds to ``summary.json``: ``breakup_time_plus`` (null without break-up),
``breakup_time_resolution_plus`` (the snapshot spacing around it),
``disturbance_growth`` {t_plus, value}, ``droplets`` (at the last snapshot) and
``droplet_volume_over_initial`` (their volume against the initial column's),
``min_neck_over_r0`` and, in 3D, ``breakup_time_plus_axis`` and
``ligament_at_particle_scale``; for two phases ``liquid_clumping`` (the
fraction of liquid particles in clumped pairs, :mod:`parsph.post.clumping`) and
``phase_mixing`` (gas particles inside the liquid, :mod:`parsph.post.mixing`); for the
validation scenes (drop, taylor_green) ``analytic``: the measured quantity
against its analytic value (:mod:`parsph.post.analytic`).
"""
import json
import os

import numpy as np
import yaml

from ..io.rundir import read_stats
from ..io.snapshot import SnapshotReader, list_snapshots, read_snapshot, read_snapshot_rows
from .mixing import phase_mixing


def neck_resolved_errors(run_dir, st):
    """The largest density errors while the column's neck is resolved (half-width
    above the support radius 2h, the radius the sound-speed rule covers): the
    pinch-off and the retracting threads beyond it are not."""
    with open(os.path.join(run_dir, "case.yaml")) as fh:
        case = yaml.safe_load(fh)
    h, r0 = case["derived"]["h"], case["rayleigh_plateau"]["r0"]
    below = np.nonzero(st["neck_over_r0"] * r0 < 2 * h)[0]
    k = int(below[0]) if len(below) else len(st["t_plus"])
    k = max(k, 1)
    return {"liquid": float(np.max(st["max_density_error_liquid"][:k])),
            "gas": float(np.max(st["max_density_error_gas"][:k])),
            "until_t_plus": float(st["t_plus"][k - 1])}


def liquid_clumping(snaps, case):
    """The liquid's clumped pairs over the run (:mod:`parsph.post.clumping`):
    the largest fraction, when, and the closest pair seen, plus the history."""
    from .clumping import clumping_history
    d = case["derived"]
    hist = clumping_history(snaps, d["L"], d["dr"])
    k = int(np.argmax(hist["fraction"]))
    return {"max_fraction": hist["fraction"][k], "at_t_plus": hist["t_plus"][k],
            "closest_over_dr": float(np.min(hist["closest_over_dr"])), "history": hist}


def _hook(case, name):
    """The scene's post hook ``name`` ('module:function' in its scene module), or None."""
    import importlib

    from ..scenes import SCENE_MODULES
    spec = getattr(SCENE_MODULES[case["scene"]], name, None)
    if spec is None:
        return None
    module, func = spec.split(":")
    return getattr(importlib.import_module(module), func)


def _reference_curves(run_dirs):
    """Disturbance-growth curves of other (post-processed) runs, by directory name."""
    out = {}
    for d in run_dirs:
        path = os.path.join(d, "summary.json")
        if not os.path.exists(path):
            raise FileNotFoundError(f"--compare {d!r}: no summary.json there")
        with open(path) as fh:
            g = json.load(fh).get("disturbance_growth")
        if g is None:
            raise FileNotFoundError(f"--compare {d!r}: not post-processed yet (run post on it first)")
        out[os.path.basename(os.path.normpath(d))] = g
    return out


def post_run(run_dir, n_panels=6, reader=None, compare=None, grid_refine=1):
    """Figures and results of a finished run (module doc); returns the results.

    ``grid_refine`` (``post --grid-refine N``): the scene's colour grid has cells
    of dr / N, to check that a grid-read result (the 3D break-up time) does not
    depend on the post grid.

    ``reader`` (:class:`parsph.io.snapshot.SnapshotReader`) spreads the colour
    grids over the ranks of a parallel ``post``: every rank reads and
    interpolates its share of each snapshot's particles, the partial grids are
    summed, and rank 0 does the rest (it alone writes; the others return None).
    """
    reader = reader or SnapshotReader()
    references = _reference_curves(compare or ())   # every rank: all fail alike, none waits
    if not reader.is_root:
        snaps = list_snapshots(run_dir)
        if snaps:
            case = yaml.safe_load(read_snapshot_rows(snaps[0], [])[1]["case"])
            share = _hook(case, "POST_PARALLEL")
            if share is not None:
                share(snaps, case, reader, grid_refine=grid_refine)
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig_dir = os.path.join(run_dir, "figures")
    os.makedirs(fig_dir, exist_ok=True)
    st = read_stats(run_dir)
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
        results["density_error_while_neck_resolved"] = neck_resolved_errors(run_dir, st)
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
    if snaps:
        first = read_snapshot(snaps[0])[1]
        case = yaml.safe_load(first["case"])
        hook = _hook(case, "POST")
        if hook is not None:
            results.update(hook(run_dir=run_dir, snaps=snaps, case=case, fig_dir=fig_dir, plt=plt,
                                reader=reader, references=references, grid_refine=grid_refine))
        if case["derived"].get("two_phase"):
            results["liquid_clumping"] = liquid_clumping(snaps, case)
            mixing = phase_mixing(snaps)
            if mixing is not None:
                results["phase_mixing"] = mixing
    path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else {}
    summary.update(results)
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2)
    return results
