"""``python -m parsph post RUN_DIR``: figures of a run from its stats and snapshots.

Writes ``RUN_DIR/figures/``:

* ``stats.png``: kinetic energy and the liquid/gas density errors against t+,
  and a third panel where the scene has one (its ``stats_panel`` hook);
* ``particles.png``: the particles (liquid dark) at a row of output times,
  like the paper's Fig. 1/5 (the xy plane; in 3D the liquid seen along z);

then whatever the scene's post module adds (:func:`parsph.scenes.post_hooks`:
its ``analyse``, e.g. the paper's grid analysis of a column, or the analytic
comparison of a validation scene), and for two phases ``liquid_clumping``
(the fraction of liquid particles in clumped pairs, :mod:`parsph.post.clumping`)
and ``phase_mixing`` (gas particles inside the liquid,
:mod:`parsph.post.mixing`; with a break-up, ``breakup_gas_in_liquid_fraction``
at the snapshot before it). Everything goes into ``summary.json``;
:mod:`parsph.post.headline` says what was found on the terminal.
"""
import json
import os

import numpy as np

from ..case import Case
from ..io.rundir import read_stats
from ..io.snapshot import SnapshotReader, list_snapshots, read_snapshot
from ..scenes import post_hooks
from .mixing import fraction_before, phase_mixing


def liquid_clumping(snaps, case):
    """The liquid's clumped pairs over the run (:mod:`parsph.post.clumping`):
    the largest fraction, when, and the closest pair seen, plus the history."""
    from .clumping import clumping_history
    d = case.derived
    hist = clumping_history(snaps, d.L, d.dr)
    k = int(np.argmax(hist["fraction"]))
    return {"max_fraction": hist["fraction"][k], "at_t_plus": hist["t_plus"][k],
            "closest_over_dr": float(np.min(hist["closest_over_dr"])), "history": hist}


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
    case = Case.from_run_dir(run_dir)
    hooks = post_hooks(case.scene)
    if not reader.is_root:
        snaps = list_snapshots(run_dir)
        share = getattr(hooks, "grids_share", None)
        if snaps and share is not None:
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
    panel = getattr(hooks, "stats_panel", None)
    fig, axes = plt.subplots(1, 2 if panel is None else 3, figsize=(9 if panel is None else 13, 3.6))
    axes[0].semilogy(t, st["kinetic_energy"])
    axes[0].set(xlabel="t+", ylabel="kinetic energy")
    axes[1].plot(t, 100 * st["max_density_error_liquid"], label="liquid")
    axes[1].plot(t, 100 * st["max_density_error_gas"], label="gas")
    axes[1].set(xlabel="t+", ylabel="max |rho/rho0 - 1| (%)")
    axes[1].legend()
    if panel is not None:
        results.update(panel(axes[2], st, case))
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
        if hooks is not None:
            results.update(hooks.analyse(run_dir=run_dir, snaps=snaps, case=case, fig_dir=fig_dir,
                                         plt=plt, reader=reader, references=references,
                                         grid_refine=grid_refine))
        if case.derived.two_phase:
            results["liquid_clumping"] = liquid_clumping(snaps, case)
            mixing = phase_mixing(snaps)
            if mixing is not None:
                results["phase_mixing"] = mixing
                if "breakup_time_plus" in results:
                    results["breakup_gas_in_liquid_fraction"] = fraction_before(
                        mixing["history"], results["breakup_time_plus"])
    path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else {}
    summary.update(results)
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2)
    return results
