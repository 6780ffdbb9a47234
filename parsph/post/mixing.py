"""Phase mixing: particles on the wrong side of the smoothed interface.

The smoothed colour of eq. 2.17, c~_a = sum_b c_b W_ab / theta_b, is 1 deep
in the liquid and 0 deep in the gas, and crosses 0.5 at the interface. A gas
particle with c~ > 0.5 sits inside the liquid: the phases have
interpenetrated, which the interface term of eq. 2.20 is there to prevent
(the paper's section 2.4, after Szewc, Pozorski & Minier 2013, Int. J.
Multiphase Flow 50, 98-105). Each such particle takes a particle's volume out of the
liquid seen by the colour grid, so the droplet volumes of ``post`` fall with
it. Liquid particles with c~ < 0.5 are counted too, but they also arise
without mixing: a ligament one or two rows thick has c~ < 0.5 throughout.
Counts are per liquid particle, so runs of different L/h compare.
"""
import numpy as np

# the share of the liquid's particle count above which the gas inside the
# liquid takes a visible bite out of a thread a few particles across: the
# colour can break there with liquid particles still spanning the neck
GAS_IN_LIQUID_LIMIT = 0.005


def mixed_counts(phase, color):
    """(gas particles with c~ > 0.5, liquid particles with c~ < 0.5, liquid particles)."""
    liquid = phase == 1
    return (int(np.count_nonzero(~liquid & (color > 0.5))),
            int(np.count_nonzero(liquid & (color < 0.5))), int(np.count_nonzero(liquid)))


def mixing_history(snaps, read=None):
    """``{t_plus, gas_in_liquid, liquid_in_gas, n_liquid}`` over the snapshots
    (:func:`mixed_counts` of each); ``read(path, names)`` reads a snapshot's rows
    (default: :func:`parsph.io.snapshot.read_snapshot_rows`). None when the
    snapshots hold no ``color`` field."""
    if read is None:
        from ..io.snapshot import read_snapshot_rows
        read = read_snapshot_rows
    out = {"t_plus": [], "gas_in_liquid": [], "liquid_in_gas": [], "n_liquid": []}
    for path in snaps:
        try:
            f, a = read(path, ["phase", "color"])
        except KeyError:
            return None
        g, lq, n = mixed_counts(f["phase"], f["color"])
        out["t_plus"].append(float(a["t_plus"]))
        out["gas_in_liquid"].append(g)
        out["liquid_in_gas"].append(lq)
        out["n_liquid"].append(n)
    return out


def phase_mixing(snaps, read=None):
    """The largest number of gas particles inside the liquid over the run, as a
    fraction of the liquid particles, and when; with the history. None without
    a ``color`` field."""
    hist = mixing_history(snaps, read)
    if hist is None or not hist["t_plus"]:
        return None
    frac = [g / max(n, 1) for g, n in zip(hist["gas_in_liquid"], hist["n_liquid"])]
    k = int(np.argmax(frac))
    first = next((t for t, g in zip(hist["t_plus"], hist["gas_in_liquid"]) if g > 0), None)
    return {"max_gas_in_liquid": hist["gas_in_liquid"][k], "max_gas_in_liquid_fraction": frac[k],
            "n_liquid": hist["n_liquid"][k], "at_t_plus": hist["t_plus"][k],
            "first_t_plus": first, "history": hist}


def fraction_before(hist, t_plus):
    """Gas particles inside the liquid, per liquid particle, at the last snapshot
    of ``hist`` (:func:`mixing_history`) before ``t_plus``; None without one.

    Read at a colour break-up (``breakup_time_plus``): above
    :data:`GAS_IN_LIQUID_LIMIT` the thread the colour broke held gas, and the
    break may be that gas rather than a pinch of the liquid."""
    if t_plus is None:
        return None
    before = [k for k, t in enumerate(hist["t_plus"]) if t < t_plus]
    if not before:
        return None
    k = before[-1]
    return hist["gas_in_liquid"][k] / max(hist["n_liquid"][k], 1)
