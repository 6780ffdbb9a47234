"""The report of a resolution study: table, error against run time, figures.

For the Rayleigh-Plateau scene the measured quantities are the break-up
time and the disturbance-growth curve (eq. 3.6). Their errors are taken
against a reference that the report names:

* break-up time: a Richardson extrapolation from the three finest runs,
  t_ext = t_3 + (t_3 - t_2) / (r^p - 1) with the observed order
  p = ln((t_1 - t_2) / (t_2 - t_3)) / ln r (r the refinement ratio of h), when
  the three are monotone and p > 0; with two runs, order 1 is assumed; in
  any other case (or with ``reference: finest``) the finest run;
* growth curve: the RMS difference from the finest run's curve over the
  times before the earliest break-up, relative to the finest curve's range.

For the validation scenes (drop, taylor_green) the error is against the
analytic answer (:mod:`parsph.post.analytic`). Each error stands beside the
run's wall time and particle-steps. Writes, in the study directory:
``study.json``, ``study.md`` (the table), ``error_vs_runtime.png`` and, for
Rayleigh-Plateau, ``breakup_vs_resolution.png`` (paper Fig. 7) and
``growth_all.png`` (Fig. 8).
"""
import json
import math
import os

import numpy as np

from . import paper


def _load(run_dir):
    with open(os.path.join(run_dir, "summary.json")) as fh:
        return json.load(fh)


def richardson(values, ratio):
    """(extrapolated value, observed order or None, method text) from coarse->fine values.

    ``values`` are the quantity on successively finer runs, ``ratio`` the
    refinement ratio of h between neighbours. None when it does not apply.
    """
    if len(values) >= 3:
        t1, t2, t3 = values[-3:]
        if (t1 - t2) * (t2 - t3) > 0:
            p = math.log((t1 - t2) / (t2 - t3)) / math.log(ratio)
            if p > 0:
                return t3 + (t3 - t2) / (ratio ** p - 1), p, \
                    f"Richardson extrapolation of the three finest runs (observed order {p:.2f})"
        return None, None, "the three finest runs are not monotone: no Richardson extrapolation"
    if len(values) == 2:
        t1, t2 = values
        return t2 + (t2 - t1) / (ratio - 1), 1.0, \
            "Richardson extrapolation of the two runs, order 1 assumed"
    return None, None, "one run only"


def _growth_error(curves, t_stop):
    """RMS difference of each growth curve from the last (finest), t+ <= t_stop."""
    t_ref, g_ref = (np.asarray(a) for a in curves[-1])
    sel = t_ref <= t_stop
    if sel.sum() < 2:
        return [None] * len(curves)
    span = np.ptp(g_ref[sel]) or 1.0
    out = []
    for t, g in curves:
        gi = np.interp(t_ref[sel], np.asarray(t), np.asarray(g))
        out.append(float(np.sqrt(np.mean((gi - g_ref[sel]) ** 2)) / span))
    return out


def write_report(study):
    """Table, JSON and figures of a finished study; returns the rows."""
    cases = sorted(study["cases"], key=lambda c: c["n_particles"])
    rows = []
    for c in cases:
        s = _load(c["run_dir"])
        rows.append({"name": c["name"], "value": c["value"], "run_dir": c["run_dir"],
                     "n_particles": s["n_particles"], "n_ranks": s["n_ranks"], "steps": s["steps"],
                     "wall_seconds": s["wall_seconds"],
                     "particle_steps": s["n_particles"] * s["steps"],
                     "particle_steps_per_second": s["particle_steps_per_second"],
                     "summary": s})
    dim = cases[0]["dim"]
    # refinement ratio of h between the two finest runs (Richardson assumes it constant)
    h_ratio = (rows[-1]["n_particles"] / rows[-2]["n_particles"]) ** (1.0 / dim)
    report = {"key": study["key"], "scene": cases[0]["scene"], "dim": dim, "rows": rows}
    if cases[0]["scene"] == "rayleigh_plateau":
        _rayleigh_plateau(study, rows, report, h_ratio)
    else:
        for r in rows:
            a = r["summary"].get("analytic") or {}
            r["measured"] = a.get("measured")
            r["exact"] = a.get("exact")
            r["error"] = a.get("error")
        report["quantity"] = (rows[0]["summary"].get("analytic") or {}).get("quantity")
        report["reference"] = "analytic"
    for r in rows:
        r.pop("summary")
    with open(os.path.join(study["dir"], "study.json"), "w") as fh:
        json.dump(report, fh, indent=2)
    with open(os.path.join(study["dir"], "study.md"), "w") as fh:
        fh.write(_table(report))
    _figures(study, report)
    return report


def _rayleigh_plateau(study, rows, report, h_ratio):
    tb = [r["summary"].get("breakup_time_plus") for r in rows]
    for r, t in zip(rows, tb):
        r["breakup_time_plus"] = t
        r["breakup_time_resolution_plus"] = r["summary"].get("breakup_time_resolution_plus")
        if report["dim"] == 3:
            r["breakup_time_plus_axis"] = r["summary"].get("breakup_time_plus_axis")
        r["droplets_radius_over_r0"] = [d["radius_over_r0"] for d in r["summary"].get("droplets", [])]
        r["breakup_time_plus_axis_anywhere"] = r["summary"].get("breakup_time_plus_axis_anywhere")
        neck = r["summary"].get("min_neck_over_r0") or {}
        # the particles' own pinch: the first logged step with no liquid across the neck
        r["particle_pinch_time_plus"] = neck.get("t_plus") if neck.get("value") == 0.0 else None
    known = [t for t in tb if t is not None]
    ref, order, method = (None, None, "reference: finest run")
    if study["reference"] == "richardson" and len(known) == len(tb):
        ref, order, method = richardson(known, h_ratio)
    if ref is None:
        ref = tb[-1]
        method = (method + "; " if study["reference"] == "richardson" else "") + \
            "break-up reference: the finest run"
    report.update({"breakup_reference_plus": ref, "breakup_reference_method": method,
                   "observed_order": order, "refinement_ratio_h": h_ratio})
    for r, t in zip(rows, tb):
        r["breakup_error"] = abs(t - ref) / ref if (t is not None and ref) else None
    curves = [(r["summary"]["disturbance_growth"]["t_plus"], r["summary"]["disturbance_growth"]["value"])
              for r in rows]
    t_stop = min(known) if known else min(c[0][-1] for c in curves)
    for r, e in zip(rows, _growth_error(curves, t_stop)):
        r["growth_error"] = e
    report["growth_reference"] = f"finest run, t+ <= {t_stop:.3g} (before the earliest break-up)"
    report["curves"] = curves


def _fmt(v, spec):
    return "-" if v is None else format(v, spec)


def _table(rep):
    key = rep["key"].split(".")[-1]
    if rep["scene"] == "rayleigh_plateau":
        head = [key, "particles", "steps", "wall [s]", "particle-steps/s", "break-up t+",
                "error", "growth error", "axis anywhere t+", "particle pinch t+", "droplets r/r0"]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in rep["rows"]:
            lines.append("| " + " | ".join([
                str(r["value"]), str(r["n_particles"]), str(r["steps"]),
                f"{r['wall_seconds']:.0f}", f"{r['particle_steps_per_second']:.3g}",
                _fmt(r["breakup_time_plus"], ".3f") + (
                    f" ± {r['breakup_time_resolution_plus']:.2f}"
                    if r.get("breakup_time_resolution_plus") else ""),
                _fmt(r["breakup_error"], ".1%"), _fmt(r["growth_error"], ".1%"),
                _fmt(r.get("breakup_time_plus_axis_anywhere"), ".3f"),
                _fmt(r.get("particle_pinch_time_plus"), ".3f"),
                ", ".join(f"{x:.2f}" for x in r["droplets_radius_over_r0"]) or "-"]) + " |")
        foot = ["Break-up t+: the colour on the axis at the neck reaching 0.5 (post/breakup.py); "
                "'axis anywhere': the literal criterion; 'particle pinch': no liquid particle "
                "across the neck (stats.csv).",
                f"Break-up reference t+ = {_fmt(rep['breakup_reference_plus'], '.3f')}: "
                f"{rep['breakup_reference_method']}.",
                f"Growth error: RMS against the {rep['growth_reference']}."]
        paper_ref = paper.BREAKUP_2D if rep["dim"] == 2 else paper.BREAKUP_3D
        foot.append("Paper: " + ", ".join(f"t+ = {v} at L/h = {k}" for k, v in paper_ref.items())
                    + ("" if rep["dim"] == 2 else f"; DS2005: {paper.BREAKUP_3D_DS2005}") + ".")
    else:
        head = [key, "particles", "steps", "wall [s]", "particle-steps/s", "measured", "exact", "error"]
        lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in rep["rows"]:
            lines.append("| " + " | ".join([
                str(r["value"]), str(r["n_particles"]), str(r["steps"]),
                f"{r['wall_seconds']:.0f}", f"{r['particle_steps_per_second']:.3g}",
                _fmt(r["measured"], ".5g"), _fmt(r["exact"], ".5g"), _fmt(r["error"], ".2%")]) + " |")
        foot = [f"{rep['quantity']} against its analytic value."]
    return "\n".join(lines) + "\n\n" + "\n".join(foot) + "\n"


def _figures(study, rep):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, key = rep["rows"], rep["key"].split(".")[-1]
    fig, ax = plt.subplots(figsize=(5, 3.8))
    series = ([("breakup_error", "break-up time"), ("growth_error", "growth curve")]
              if rep["scene"] == "rayleigh_plateau" else [("error", rep.get("quantity") or "error")])
    for col, label in series:
        pts = [(r["wall_seconds"], r[col], r["value"]) for r in rows
               if r.get(col) is not None and r[col] > 0]
        if pts:
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", label=label)
            for w, e, v in pts:
                ax.annotate(f"{key}={v}", (w, e), fontsize=7, textcoords="offset points", xytext=(3, 3))
    ax.set(xlabel="wall time [s]", ylabel="relative error", title="error against run time")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(study["dir"], "error_vs_runtime.png"), dpi=110)
    plt.close(fig)
    if rep["scene"] != "rayleigh_plateau":
        return
    fig, ax = plt.subplots(figsize=(5, 3.8))
    xs = [r["value"] for r in rows]
    ax.errorbar(xs, [r["breakup_time_plus"] if r["breakup_time_plus"] is not None else np.nan
                     for r in rows],
                yerr=[r.get("breakup_time_resolution_plus") or 0 for r in rows], fmt="o-",
                capsize=3, label="parsph")
    ref = paper.BREAKUP_2D if rep["dim"] == 2 else paper.BREAKUP_3D
    ax.plot(list(ref), list(ref.values()), "s", color="k", label="paper")
    if rep["dim"] == 3:
        ax.axhline(paper.BREAKUP_3D_DS2005, color="gray", ls="--", label="DS2005")
    if rep.get("breakup_reference_plus"):
        ax.axhline(rep["breakup_reference_plus"], color="r", lw=0.8, ls=":", label="reference")
    ax.set_xscale("log", base=2)
    ax.set(xlabel=key, ylabel="break-up t+", title="break-up time against resolution (Fig. 7)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(study["dir"], "breakup_vs_resolution.png"), dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for r, (t, g) in zip(rows, rep["curves"]):
        ax.plot(t, g, label=f"{key} = {r['value']}")
    ax.set(xlabel="t+", ylabel="(r_max - r0) / r0  (eq. 3.6)", title="disturbance growth (Fig. 8)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(study["dir"], "growth_all.png"), dpi=110)
    plt.close(fig)
