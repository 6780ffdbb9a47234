"""The paper's grid analysis of a Rayleigh-Plateau run (the scene's post hook).

The colour of every snapshot on the periodic grid (:mod:`parsph.post.grid`),
then: the disturbance growth of eq. 3.6, the break-up time
(:mod:`parsph.post.breakup`: 2D, the colour on the axis at the neck reaching
0.5; 3D, DS2005's ligament radius 0.05 r0 at sub-cell precision), the
droplets of the last snapshot (:mod:`parsph.post.droplets`) against the
lattice's initial liquid volume, the figures (interface, isosurface, growth,
break-up profile) and the colour grids as XDMF/HDF5 for ParaView.
"""
import os

import numpy as np

from ...io.grid_xdmf import GridWriter
from ...io.rundir import read_stats
from ...post import breakup, droplets, grid, isosurface
from ...post.mixing import GAS_IN_LIQUID_LIMIT


def colour_grids(snaps, case, reader, grid_refine=1):
    """(t+, colour grid) of each snapshot; every rank of ``reader`` takes part. The
    grid's cell is dr / grid_refine (the colour is the same SPH interpolation
    with the run's h, the finest with two sizes; a finer grid samples it more
    finely)."""
    d = case.derived
    dim, L, h = case.dim, d.L, d.h
    dr = d.dr / grid_refine
    masses = np.array([d.mass_g, d.mass_l])
    sizes = d.coarse_factor > 1         # two sizes: each particle's mass from its h
    for path in snaps:
        f, a = reader.read(path, ["x", "phase", "rho"] + (["h"] if sizes else []))
        m = masses[f["phase"]] * ((f["h"] / h) ** dim if sizes else 1.0)
        vol = m / f["rho"]
        c = grid.colour_grid(f["x"], f["phase"].astype(float), vol, dim, L, dr, h)
        yield float(a["t_plus"]), reader.sum(c)


def analyse(run_dir, snaps, case, fig_dir, plt, reader, references=None, grid_refine=1):
    """The paper's grid analysis (module doc); returns the results for summary.json.
    ``grid_refine``: the grid's cell is dr / grid_refine (``post --grid-refine``)."""
    compare = references
    d = case.derived
    dim, L = case.dim, d.L
    dr = d.dr / grid_refine      # the grid's cell
    r0 = case.params["r0"]
    rows = []
    grids = []
    pick = np.unique(np.linspace(0, len(snaps) - 1, 6).round().astype(int))
    surfaces = {}
    c_last = None
    grid_out = GridWriter(fig_dir, dr)
    for k, (t_plus, c) in enumerate(colour_grids(snaps, case, reader, grid_refine)):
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
    out = {"disturbance_growth": {"t_plus": t.tolist(), "value": growth.tolist()},
           "post_grid_cell_over_dr": 1.0 / grid_refine}
    anywhere = np.array([r[4] for r in rows])
    lig_sub = np.array([r[5] for r in rows])
    lig_r0 = lig_sub / r0
    spacing = float(np.median(np.diff(t))) if len(t) > 1 else None   # the snapshots'
    out["ligament_radius_over_r0"] = {"t_plus": t.tolist(), "value": lig_r0.tolist(),
                                      "precision_over_r0": dr / 8 / r0,
                                      "colour_smoothing_h_over_r0": d.h / r0}
    if dim == 2:
        tb = breakup.first_crossing(t, axis, 0.5)
    else:
        # DS2005: the ligament radius reaches 0.05 r0, read at sub-cell precision
        tb = breakup.first_crossing(t, lig_sub, 0.05 * r0)
        out["breakup_time_plus_cells"] = breakup.first_crossing(t, lig, 0.05 * r0)
        out["breakup_time_plus_axis"] = breakup.first_crossing(t, axis, 0.5)
        # below one particle spacing the pinch is a few particles' motion, not
        # the capillary flow: say when the thread got there and what it did next
        ohnesorge = d.mu_l / np.sqrt(d.rho_l * d.sigma * r0)
        scale = breakup.thread_at_particle_scale(
            t, lig_r0, d.dr / r0, 0.05,
            remainder=breakup.pinch_remainder(d.dr / r0, ohnesorge), spacing=spacing or 0.0)
        scale["dr_over_r0"] = d.dr / r0
        # thinner than h the thread is narrower than the kernel's support: from
        # there the thinning itself departs with the sound speed
        scale["h_over_r0"] = d.h / r0
        scale["kernel_scale_t_plus"] = breakup.first_crossing(t, lig_r0, d.h / r0)
        out["ligament_at_particle_scale"] = scale
    # the paper's literal criterion (colour 0.5 anywhere on the axis), for comparison
    out["breakup_time_plus_axis_anywhere"] = breakup.first_crossing(t, anywhere, 0.5)
    out["breakup_time_plus"] = tb
    # how honest the colour's break is: the thread it broke, and the particles' own pinch
    r_h, reading = breakup.thread_before_break(t, lig_sub, tb, d.h)
    out["breakup_thread_radius_over_h"] = r_h
    out["breakup_reading"] = reading
    st = read_stats(run_dir)
    out["particles_pinch_time_plus"] = (breakup.particles_pinch(st["t_plus"], st["neck_over_r0"])
                                        if "neck_over_r0" in st else None)
    out["breakup_time_resolution_plus"] = spacing
    out["breakup_time_method"] = ("linear interpolation between snapshots (spacing %.3g t+)" % spacing
                                  if spacing else "single snapshot")
    out["droplets"] = droplets.find_droplets(c_last, dr, L, r0)
    # mass check: the liquid of the c >= 0.5 regions against the lattice's
    # initial liquid volume
    initial = d.liquid_volume
    out["droplet_volume_over_initial"] = float(sum(drop["volume"] for drop in out["droplets"]) / initial)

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


def grids_share(snaps, case, reader, grid_refine=1):
    """A non-root rank's part of a parallel post: its share of every colour grid."""
    for _ in colour_grids(snaps, case, reader, grid_refine):
        pass


def neck_resolved_errors(st, case):
    """The largest density errors while the column's neck is resolved (half-width
    above the support radius 2h, the radius the sound-speed rule covers): the
    pinch-off and the retracting threads beyond it are not."""
    h, r0 = case.derived.h, case.params["r0"]
    below = np.nonzero(st["neck_over_r0"] * r0 < 2 * h)[0]
    k = int(below[0]) if len(below) else len(st["t_plus"])
    k = max(k, 1)
    return {"liquid": float(np.max(st["max_density_error_liquid"][:k])),
            "gas": float(np.max(st["max_density_error_gas"][:k])),
            "until_t_plus": float(st["t_plus"][k - 1])}


def stats_panel(ax, st, case):
    """stats.png's third panel: the neck and the bulge (eq. 3.6) from stats.csv;
    returns the neck's minimum and the density errors while it is resolved."""
    t = st["t_plus"]
    ax.plot(t, st["neck_over_r0"], label="neck half-width / r0")
    ax.plot(t, st["rmax_over_r0"], label="(r_max - r0)/r0 (eq. 3.6)")
    ax.set(xlabel="t+")
    ax.legend()
    k = int(np.argmin(st["neck_over_r0"]))
    return {"min_neck_over_r0": {"value": float(st["neck_over_r0"][k]), "t_plus": float(t[k])},
            "density_error_while_neck_resolved": neck_resolved_errors(st, case)}


def headline(summary):
    """The terminal lines of a column's post: the break-up with its reading, the
    particles' pinch, the thread's scales and the drops with the volume kept."""
    out = []
    if "breakup_time_plus" not in summary:
        return out
    tb = summary["breakup_time_plus"]
    if tb is None:
        out.append("break-up: none in the snapshots")
    else:
        res = summary.get("breakup_time_resolution_plus")
        line = f"break-up t+ {tb:.3f}" + (f" (+- {res:.3g}, the snapshot spacing)" if res else "")
        if summary.get("breakup_reading"):
            line += (f"; {summary['breakup_reading'].replace('_', ' ')}: the thread was "
                     f"{summary['breakup_thread_radius_over_h']:.2f} h thick one snapshot before")
        out.append(line)
        gas = summary.get("breakup_gas_in_liquid_fraction")
        if gas is not None and gas > GAS_IN_LIQUID_LIMIT:
            out.append(f"warning: one snapshot before the break-up {100 * gas:.1f} % of the liquid's "
                       f"particle count was gas inside the liquid (above "
                       f"{100 * GAS_IN_LIQUID_LIMIT:g} %): the colour may have broken on that gas, "
                       "not on a pinch of the liquid (docs/validation.md)")
    if "particles_pinch_time_plus" in summary:
        pinch = summary["particles_pinch_time_plus"]
        out.append(f"particles' pinch (no liquid particle across the neck) t+ {pinch:.3f}"
                   if pinch is not None else "particles' pinch: the particles still connect")
    drops = summary.get("droplets") or []
    if drops:
        sizes = ", ".join(f"{d['radius_over_r0']:.2f}" for d in drops[:6] if "radius_over_r0" in d)
        line = f"droplets at the last snapshot: {len(drops)}"
        if sizes:
            line += f" (equivalent radius / r0: {sizes}{', ...' if len(drops) > 6 else ''})"
        vol = summary.get("droplet_volume_over_initial")
        if vol is not None:
            line += f"; liquid volume kept {100 * vol:.1f} %"
        out.append(line)
    scale = summary.get("ligament_at_particle_scale") or {}
    if scale.get("kernel_scale_t_plus") is not None:
        out.append(f"ligament at the smoothing length (h = {scale['h_over_r0']:.3g} r0) "
                   f"from t+ {scale['kernel_scale_t_plus']:.3f}")
    if scale.get("t_plus") is not None:
        out.append(f"ligament at the particle spacing (dr = {scale['dr_over_r0']:.3g} r0) "
                   f"from t+ {scale['t_plus']:.3f}")
    if scale.get("breakup_resolved") is False:
        how = []
        if scale.get("breakup_after_plus") is not None:
            how.append(f"the colour broke {scale['breakup_after_plus']:.2f} t+ after the "
                       f"ligament reached dr, where a continuum thread of radius dr pinches in "
                       f"{scale['continuum_remainder_plus']:.2f}")
        else:
            how.append("the thread stayed unbroken at that scale longer than a continuum "
                       f"thread takes to pinch ({scale['continuum_remainder_plus']:.2f} t+)")
        for key, what in (("rethickened_plus", "it grew back above dr"),
                          ("reconnected_plus", "it spanned the box again")):
            if scale.get(key):
                how.append(f"{what} at t+ " + ", ".join(f"{v:.2f}" for v in scale[key]))
        out.append("warning: the break-up is not resolved: " + "; ".join(how)
                   + ". Below one particle spacing the pinch is set by a few particles, "
                   "not by the flow; a finer L/h resolves it (docs/validation.md)")
    return out

