"""Measurements of the validation scenes against their analytic answers (reference.json).

* Static drop: the Laplace pressure jump, p_in - p_out = sigma / R in 2D
  (circle) and 2 sigma / R in 3D (sphere), measured as the mean pressure of
  the particles with r < R - 2h minus that of r > R + 2h (within 0.45 L of
  the centre, away from the periodic images).
* Taylor-Green: the kinetic energy decays as exp(-4 nu k^2 t); the measured
  rate is the least-squares slope of log E(t).

Both take plain arrays; :func:`run_metrics` reads them from a run directory.
"""
import math
import os

import numpy as np
import yaml


def laplace_jump(x, p, L, R, h):
    """Mean pressure inside (r < R - 2h) minus outside (R + 2h < r < 0.45 L)."""
    r = np.sqrt(((x - 0.5 * L) ** 2).sum(axis=1))
    inside = r < R - 2 * h
    outside = (r > R + 2 * h) & (r < 0.45 * L)
    return float(p[inside].mean() - p[outside].mean())


def laplace_exact(dim, sigma, R):
    """sigma / R for a circle, 2 sigma / R for a sphere."""
    return (1.0 if dim == 2 else 2.0) * sigma / R


def decay_rate(t, kinetic_energy):
    """-d log E / dt by least squares."""
    return float(-np.polyfit(np.asarray(t, float), np.log(kinetic_energy), 1)[0])


def taylor_green_exact(nu, wavenumber, L=1.0):
    """4 nu k^2 with k = 2 pi n / L."""
    k = 2 * math.pi * wavenumber / L
    return 4 * nu * k * k


def drop_metrics(run_dir, case):
    """The Laplace jump of a drop run against (D - 1) sigma / R, averaged over the
    snapshots of the second half of the run; None without them."""
    from ..io.snapshot import list_snapshots, read_snapshot

    d, R = case["derived"], case["drop"]["radius"]
    jumps = []
    for path in list_snapshots(run_dir):
        f, a = read_snapshot(path)
        if a["t_plus"] >= 0.5 * case["time"]["end"]:
            jumps.append(laplace_jump(f["x"], f["p"], d["L"], R, d["h"]))
    if not jumps:
        return None
    exact = laplace_exact(case["dim"], d["sigma"], R)
    measured = float(np.mean(jumps))
    return {"quantity": "Laplace pressure jump", "measured": measured, "exact": exact,
            "error": abs(measured / exact - 1)}


def taylor_green_metrics(run_dir, case):
    """The kinetic-energy decay rate of a Taylor-Green run against 4 nu k^2."""
    from ..io.rundir import read_stats

    d = case["derived"]
    st = read_stats(run_dir)
    rate = decay_rate(st["t"], st["kinetic_energy"])
    exact = taylor_green_exact(d["mu_l"] / d["rho_l"], case["taylor_green"]["wavenumber"], d["L"])
    return {"quantity": "kinetic-energy decay rate", "measured": rate, "exact": exact,
            "error": abs(rate / exact - 1)}


def run_metrics(run_dir):
    """The analytic comparison of a finished validation run (its scene's
    ``ANALYTIC`` hook), or None: {"quantity", "measured", "exact", "error"}."""
    from ..scenes import SCENE_MODULES

    with open(os.path.join(run_dir, "case.yaml")) as fh:
        case = yaml.safe_load(fh)
    func = getattr(SCENE_MODULES[case["scene"]], "ANALYTIC", None)
    return None if func is None else globals()[func](run_dir, case)


def post_hook(run_dir, case, **_):
    """The validation scenes' post hook: {'analytic': ...} when there is a comparison."""
    metrics = run_metrics(run_dir)
    return {} if metrics is None else {"analytic": metrics}
