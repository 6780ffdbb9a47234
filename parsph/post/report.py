"""``python -m parsph post RUN_DIR``: figures of a run from its stats and snapshots.

Writes ``RUN_DIR/figures/``:

* ``stats.png``: kinetic energy, liquid/gas density errors and, for the
  Rayleigh-Plateau scene, the column's neck and bulge (eq. 3.6) against t+;
* ``particles.png``: the particles (liquid dark) at a row of output times,
  like the paper's Fig. 1/5 (the xy plane; in 3D the liquid seen along z).

and, for the Rayleigh-Plateau scene, the paper's grid-based analysis
(:mod:`parsph.post.grid`, :mod:`parsph.post.breakup`, :mod:`parsph.post.droplets`):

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
``min_neck_over_r0`` and, in 3D, ``breakup_time_plus_axis``; for the
validation scenes (drop, taylor_green) ``analytic``: the measured quantity
against its analytic value (:mod:`parsph.post.analytic`).
"""
import json
import os

import numpy as np
import yaml

from ..io.grid_xdmf import GridWriter
from ..io.rundir import read_stats
from ..io.snapshot import SnapshotReader, list_snapshots, read_snapshot, read_snapshot_rows
from . import analytic, breakup, droplets, grid, isosurface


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


def post_run(run_dir, n_panels=6, reader=None, compare=None):
    """Figures and results of a finished run (module doc); returns the results.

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
            if case.get("scene") == "rayleigh_plateau":
                for _ in colour_grids(snaps, case, reader):
                    pass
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
        if case.get("scene") == "rayleigh_plateau":
            results.update(_rayleigh_plateau(snaps, case, fig_dir, plt, reader, references))
        else:
            metrics = analytic.run_metrics(run_dir)
            if metrics is not None:
                results["analytic"] = metrics
    path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(path)) if os.path.exists(path) else {}
    summary.update(results)
    with open(path, "w") as fh:
        json.dump(summary, fh, indent=2)
    return results


def colour_grids(snaps, case, reader):
    """(t+, colour grid) of each snapshot; every rank of ``reader`` takes part."""
    d = case["derived"]
    dim, L, dr, h = case["dim"], d["L"], d["dr"], d["h"]
    masses = np.array([d["mass_g"], d["mass_l"]])
    for path in snaps:
        f, a = reader.read(path, ["x", "phase", "rho"])
        vol = masses[f["phase"]] / f["rho"]
        c = grid.colour_grid(f["x"], f["phase"].astype(float), vol, dim, L, dr, h)
        yield float(a["t_plus"]), reader.sum(c)


def _rayleigh_plateau(snaps, case, fig_dir, plt, reader, compare=None):
    """The paper's grid analysis of a Rayleigh-Plateau run (see module doc)."""
    d = case["derived"]
    dim, L, dr = case["dim"], d["L"], d["dr"]
    r0 = case["rayleigh_plateau"]["r0"]
    rows = []
    grids = []
    pick = np.unique(np.linspace(0, len(snaps) - 1, 6).round().astype(int))
    surfaces = {}
    c_last = None
    grid_out = GridWriter(fig_dir, dr)
    for k, (t_plus, c) in enumerate(colour_grids(snaps, case, reader)):
        grid_out.append(t_plus, c)
        rows.append((t_plus, breakup.neck_axis_colour(c), breakup.ligament_radius(c, dr),
                     breakup.r_max(c, dr, L), breakup.axis_colour_min(c),
                     breakup.ligament_radius_subcell(c, dr)))
        grids.append(c if dim == 2 else c[:, :, c.shape[2] // 2])
        if dim == 3 and k in pick:
            surfaces[k] = isosurface.triangles(c, dr)
        c_last = c
    t = np.array([r[0] for r in rows])
    axis = np.array([r[1] for r in rows])
    lig = np.array([r[2] for r in rows])
    growth = (np.array([r[3] for r in rows]) - r0) / r0
    out = {"disturbance_growth": {"t_plus": t.tolist(), "value": growth.tolist()}}
    anywhere = np.array([r[4] for r in rows])
    lig_sub = np.array([r[5] for r in rows])
    out["ligament_radius_over_r0"] = {"t_plus": t.tolist(), "value": (lig_sub / r0).tolist(),
                                      "precision_over_r0": dr / 8 / r0,
                                      "colour_smoothing_h_over_r0": d["h"] / r0}
    if dim == 2:
        tb = breakup.first_crossing(t, axis, 0.5)
    else:
        # DS2005: the ligament radius reaches 0.05 r0, read at sub-cell precision
        tb = breakup.first_crossing(t, lig_sub, 0.05 * r0)
        out["breakup_time_plus_cells"] = breakup.first_crossing(t, lig, 0.05 * r0)
        out["breakup_time_plus_axis"] = breakup.first_crossing(t, axis, 0.5)
    # the paper's literal criterion (colour 0.5 anywhere on the axis), for comparison
    out["breakup_time_plus_axis_anywhere"] = breakup.first_crossing(t, anywhere, 0.5)
    out["breakup_time_plus"] = tb
    spacing = float(np.median(np.diff(t))) if len(t) > 1 else None
    out["breakup_time_resolution_plus"] = spacing
    out["breakup_time_method"] = ("linear interpolation between snapshots (spacing %.3g t+)" % spacing
                                  if spacing else "single snapshot")
    out["droplets"] = droplets.find_droplets(c_last, dr, L, r0)
    # mass check: the liquid of the c >= 0.5 regions against the lattice's
    # initial liquid volume (older runs without it: the nominal column)
    initial = d.get("liquid_volume") or (2 * r0 * L if dim == 2 else np.pi * r0 ** 2 * L)
    out["droplet_volume_over_initial"] = float(sum(d["volume"] for d in out["droplets"]) / initial)

    n = grids[0].shape[0]
    ax_c = grid.grid_axes(n, dr)
    if dim == 3:
        fig = plt.figure(figsize=(2.8 * len(pick), 3.0))
        for i, k in enumerate(pick):
            ax = fig.add_subplot(1, len(pick), i + 1, projection="3d")
            isosurface.render(ax, surfaces[k], L, title=f"t+ = {t[k]:.2f}", span=0.6)
        fig.suptitle("isosurface c = 0.5 (marching tetrahedra)")
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "isosurface.png"), dpi=120)
        plt.close(fig)
    fig, axes = plt.subplots(1, len(pick), figsize=(2.6 * len(pick), 2.9), squeeze=False)
    for ax, k in zip(axes[0], pick):
        ax.contour(ax_c, ax_c, grids[k].T, levels=[0.5], colors="k", linewidths=1)
        ax.set_aspect("equal")
        ax.set(xlim=(0, L), ylim=(0, L), xticks=[], yticks=[], title=f"t+ = {t[k]:.2f}")
    fig.suptitle("interface c = 0.5" + ("" if dim == 2 else " (central xy slice)"))
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "interface.png"), dpi=130)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(5, 3.6))
    ax.plot(t, growth, "o-", ms=3, label="this run")
    for name, ref in (compare or {}).items():
        ax.plot(ref["t_plus"], ref["value"], "-", lw=1, label=name)
    ax.set(xlabel="t+", ylabel="(r_max - r0) / r0  (eq. 3.6)")
    if tb is not None:
        ax.axvline(tb, color="r", lw=0.8, label=f"break-up t+ = {tb:.3f}")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(fig_dir, "growth.png"), dpi=110)
    plt.close(fig)

    if tb is not None:
        k = int(np.searchsorted(t, tb))
        k = min(k, len(grids) - 1)
        g = grids[k]
        line = breakup.axis_line(g)
        fig, axs = plt.subplots(1, 2, figsize=(9, 3.4))
        axs[0].contour(ax_c, ax_c, g.T, levels=[0.5], colors="k")
        axs[0].set_aspect("equal")
        axs[0].set(title=f"interface at t+ = {t[k]:.3f}")
        axs[1].plot(ax_c, line)
        axs[1].axhline(0.5, color="r", lw=0.8)
        axs[1].set(xlabel="x / L", ylabel="colour on the axis", ylim=(0, 1.05))
        fig.tight_layout()
        fig.savefig(os.path.join(fig_dir, "breakup_profile.png"), dpi=110)
        plt.close(fig)
    out["min_neck_over_r0_grid"] = float(lig.min() / r0)
    return out
