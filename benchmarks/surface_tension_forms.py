"""The paper's CSF (eq. 2.19) against the density-weighted delta (Adami et al. 2010), side by side.

    python benchmarks/surface_tension_forms.py [--drop-L 32] [--rp-L 32] [--ranks 2]
        [--skip-drop] [--skip-rp] [--figure docs/figures/spurious_currents.png]

Static drop (cases/drop2d.yaml at the defaults, in-process, one rank): the
Laplace jump over the second half of the run with the inner and outer regions
taken outside a 4h band about the interface, the spurious capillary number of
each phase (mu |u|max / sigma over the second half), the largest density
errors, steps, neighbour builds and wall time.

Rayleigh-Plateau (cases/rp2d_L64.yaml at the given L/h, defaults, to t+ = 1.3,
snapshots every 0.05 t+, under mpirun, then ``post``): the largest gas and
liquid speeds in units of u0 (stats.csv), builds per step, gas particles in
the thread (smoothed colour > 0.5, and > 0.9) at the snapshot nearest t+ = 0.5, the
break-up time and the droplet radii.

Three variants run back to back: the paper's form, the density-weighted
form, and the density-weighted form with a background pressure equal to the
derived capillary pressure (``derived.capillary_pressure``), which it needs
against the tensile instability of the liquid's edge rows. They run back
to back in one invocation; a JSON record goes to benchmarks/runs/
(``_out.py``) and a table to stdout. The figure shows the drop's velocity
field near the interface at the end of each run.
"""
import argparse
import glob
import os
import sys
import time

import h5py
import numpy as np

# (label, form, background pressure in units of the derived capillary pressure)
VARIANTS = (("paper", "paper", 0.0), ("density_weighted", "density_weighted", 0.0),
            ("density_weighted, p_b = p_cap", "density_weighted", 1.0))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))


def laplace_jump(x, p, L, R, band):
    """Mean p inside r < R - band minus mean p in R + band < r < 0.45 L."""
    r = np.sqrt(((x - 0.5 * L) ** 2).sum(axis=1))
    return p[r < R - band].mean() - p[(r > R + band) & (r < 0.45 * L)].mean()


def _overrides(path, form, pb, extra):
    """The --set list of a variant (its form, its background pressure pb * p_cap) and p_b."""
    from parsph.case import load_case

    sets = [f"flow.surface_tension_form={form}"] + extra
    p_b = 0.0
    if pb:
        p_b = pb * load_case(path, sets).derived.capillary_pressure
        # the background pressure of eq. 2.12 these variants compare
        sets += ["flow.background_pressure_acts=momentum", f"flow.background_pressure={p_b!r}"]
    return sets, p_b


def run_drop(label, form, pb, L_over_h):
    from mpi4py import MPI

    from parsph.case import load_case
    from parsph.decomposition.slabs import Slabs
    from parsph.simulation import Simulation

    path = os.path.join(ROOT, "cases", "drop2d.yaml")
    case = load_case(path, _overrides(path, form, pb, [f"resolution.L_over_h={L_over_h}"])[0])
    d, R = case.derived, case.params["radius"]
    sim = Simulation(case, Slabs(MPI.COMM_SELF, case))
    t_end = case.time.end * d.t_c
    w0 = time.perf_counter()
    sim.forces()
    jumps, v_g, v_l = [], 0.0, 0.0
    while sim.t < t_end:
        dt, _ = sim.global_dt()
        sim.advance(dt)
        if sim.t > 0.5 * t_end and sim.step % 20 == 0:
            p = sim.parts
            n = p.n_owned
            jumps.append(laplace_jump(p.x[:n], p.p[:n], d.L, R, 4 * d.h))
            speed = np.sqrt((p.v[:n] ** 2).sum(axis=1))
            gas = p.phase[:n] == 0
            v_g, v_l = max(v_g, speed[gas].max()), max(v_l, speed[~gas].max())
    wall = time.perf_counter() - w0
    p, n = sim.parts, sim.parts.n_owned
    exact = d.sigma / R
    err_g, err_l = sim.max_density_error
    return {"form": label, "background_pressure": case.flow.background_pressure,
            "L_over_h": L_over_h, "jump_error": float(np.mean(jumps) / exact - 1),
            "ca_gas": float(d.mu_g * v_g / d.sigma), "ca_liquid": float(d.mu_l * v_l / d.sigma),
            "max_density_error_liquid": float(err_l), "max_density_error_gas": float(err_g),
            "steps": sim.step, "builds": sim.n_builds, "wall_seconds": wall,
            "field": {"x": p.x[:n].copy(), "v": p.v[:n].copy(), "phase": p.phase[:n].copy(),
                      "L": d.L, "R": R, "h": d.h}}


def gas_in_thread(run_dir, t_plus=0.5):
    """At the snapshot nearest t_plus: (t+, gas particles with smoothed colour > 0.5,
    > 0.9 (inside the liquid rather than in a rough interface row))."""
    best = None
    for path in sorted(glob.glob(os.path.join(run_dir, "snapshots", "snap_*.h5"))):
        with h5py.File(path, "r") as f:
            t = float(f.attrs["t_plus"])
            if best is None or abs(t - t_plus) < abs(best[0] - t_plus):
                ph, c = f["particles/phase"][:], f["particles/color"][:]
                best = (t, int(((ph == 0) & (c > 0.5)).sum()), int(((ph == 0) & (c > 0.9)).sum()))
    return best


def run_rp(label, form, pb, L_over_h, ranks, out_root):
    from _runs import run_and_post

    from parsph.io.rundir import read_stats

    run_dir = os.path.join(out_root, f"rp2d_L{L_over_h}_{form}_pb{pb:g}")
    base = os.path.join(ROOT, "cases", "rp2d_L64.yaml")
    sets, p_b = _overrides(base, form, pb, [f"resolution.L_over_h={L_over_h}", "time.end=1.3",
                                            "time.output_every=0.05"])
    s = run_and_post(base, sets, run_dir, ranks)
    st = read_stats(run_dir)
    v_g, v_l = st["max_speed_gas"], st["max_speed_liquid"]      # u0 = 1
    t_gas, n_gas, n_gas_deep = gas_in_thread(run_dir)
    drops = sorted((d["radius_over_r0"] for d in s.get("droplets", [])), reverse=True)
    return {"form": label, "background_pressure": p_b,
            "L_over_h": L_over_h, "ranks": ranks,
            "max_gas_speed": float(v_g.max()), "median_gas_speed": float(np.median(v_g)),
            "max_liquid_speed": float(v_l.max()),
            "builds_per_step": s["neighbour_builds"] / max(s["steps"], 1), "steps": s["steps"],
            "gas_in_thread": n_gas, "gas_deep_in_thread": n_gas_deep, "gas_in_thread_t_plus": t_gas,
            "breakup_time_plus": s.get("breakup_time_plus"),
            "droplets_r_over_r0": drops[:3],
            "max_density_error_liquid": s["max_density_error_liquid"],
            "max_density_error_gas": s["max_density_error_gas"],
            "within_target": s["within_target"], "wall_seconds": s["wall_seconds"],
            "run_dir": os.path.relpath(run_dir, ROOT)}


def figure(drops, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(drops), figsize=(5.0 * len(drops), 4.8))
    for ax, rec in zip(np.atleast_1d(axes), drops):
        f = rec["field"]
        rel = f["x"] - 0.5 * f["L"]
        r = np.sqrt((rel ** 2).sum(axis=1))
        near = np.abs(r - f["R"]) < 4 * f["h"]
        speed = np.sqrt((f["v"] ** 2).sum(axis=1))
        sc = ax.scatter(rel[near, 0], rel[near, 1], c=speed[near], s=4, cmap="viridis")
        q = near & (f["phase"] == 0)
        ax.quiver(rel[q, 0], rel[q, 1], f["v"][q, 0], f["v"][q, 1], color="w", width=0.002)
        ax.set_aspect("equal")
        ax.set_title(f"{rec['form']}\n|u| within 4h of the interface; gas Ca = "
                     f"{rec['ca_gas']:.1e}, jump {100 * rec['jump_error']:+.2f} %", fontsize=9)
        fig.colorbar(sc, ax=ax, label="|u|")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def figure_rp(recs, path, t_plus=0.5):
    """Speed of every particle (log colour) in the snapshot nearest t_plus, one panel a variant."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm

    fig, axes = plt.subplots(len(recs), 1, figsize=(7.2, 2.5 * len(recs)), squeeze=False)
    for ax, rec in zip(axes[:, 0], recs):
        best = None
        for snap in sorted(glob.glob(os.path.join(ROOT, rec["run_dir"], "snapshots", "snap_*.h5"))):
            with h5py.File(snap, "r") as f:
                if best is None or abs(f.attrs["t_plus"] - t_plus) < abs(best[0] - t_plus):
                    best = (float(f.attrs["t_plus"]), f["particles/x"][:], f["particles/v"][:])
        t, x, v = best
        speed = np.sqrt((v ** 2).sum(axis=1))
        sc = ax.scatter(x[:, 0], x[:, 1], c=np.maximum(speed, 1e-3), s=1.5, cmap="magma",
                        norm=LogNorm(1e-2, 20))
        ax.set_xlim(0, 1)
        ax.set_ylim(0.25, 0.75)
        ax.set_aspect("equal")
        ax.set_title(f"{rec['form']}: |u| / u0 at t+ = {t:.2f}; gas max over the run "
                     f"{rec['max_gas_speed']:.1f} u0", fontsize=9)
        fig.colorbar(sc, ax=ax, label="|u| / u0")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--drop-L", type=int, default=32)
    ap.add_argument("--rp-L", type=int, default=32)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--skip-drop", action="store_true")
    ap.add_argument("--skip-rp", action="store_true")
    ap.add_argument("--figure", default=None, help="where to write the drop's velocity figure")
    ap.add_argument("--figure-rp", default=None, help="where to write the Rayleigh-Plateau speed figure")
    ap.add_argument("--runs", default=os.path.join(ROOT, "runs", "surface_tension_forms"))
    a = ap.parse_args()
    from _out import write_record

    record = {"drop": [], "rayleigh_plateau": []}
    if not a.skip_drop:
        drops = [run_drop(*v, a.drop_L) for v in VARIANTS]
        if a.figure:
            figure(drops, a.figure)
        print(f"static drop L/h = {a.drop_L}: form | Laplace jump (4h band) | gas Ca | liquid Ca | "
              "density error l / g | steps | builds | wall")
        for r in drops:
            r.pop("field")
            print(f"  {r['form']:30s} {100 * r['jump_error']:+.2f} %  {r['ca_gas']:.2e}  "
                  f"{r['ca_liquid']:.2e}  {100 * r['max_density_error_liquid']:.2f} / "
                  f"{100 * r['max_density_error_gas']:.2f} %  {r['steps']}  {r['builds']}  "
                  f"{r['wall_seconds']:.0f} s")
        record["drop"] = drops
    if not a.skip_rp:
        rps = [run_rp(*v, a.rp_L, a.ranks, a.runs) for v in VARIANTS]
        print(f"Rayleigh-Plateau 2D L/h = {a.rp_L}, {a.ranks} ranks: form | gas speed max / median "
              "[u0] | liquid max | builds/step | gas in thread c~ > 0.5 / 0.9 | break-up t+ | drops r/r0 | "
              "density error l / g | steps | wall")
        for r in rps:
            drops_txt = ", ".join(f"{x:.2f}" for x in r["droplets_r_over_r0"])
            bt = r["breakup_time_plus"]
            print(f"  {r['form']:30s} {r['max_gas_speed']:.2f} / {r['median_gas_speed']:.2f}  "
                  f"{r['max_liquid_speed']:.2f}  {r['builds_per_step']:.3f}  {r['gas_in_thread']} / "
                  f"{r['gas_deep_in_thread']} (t+ {r['gas_in_thread_t_plus']:.2f})  "
                  f"{bt if bt is None else round(bt, 3)}  "
                  f"{drops_txt}  {100 * r['max_density_error_liquid']:.2f} / "
                  f"{100 * r['max_density_error_gas']:.2f} %  {r['steps']}  {r['wall_seconds']:.0f} s")
        record["rayleigh_plateau"] = rps
        if a.figure_rp:
            figure_rp(rps, a.figure_rp)
    write_record("surface_tension_forms", record)


if __name__ == "__main__":
    main()
