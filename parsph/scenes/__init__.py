"""Initial conditions, one module per scene.

A scene module exposes ``build(case, x_lo, x_hi)`` returning this rank's
particles (those with x in [x_lo, x_hi)) as a dict of arrays ``x, v, phase,
id``, and ``stage_flags(case)``-relevant facts through the case itself.
Particles sit on the lattice (i + 1/2) dr filling the whole periodic box
(eq. 2.11 needs the whole domain filled); ``id`` is the lattice index, so it
is global and the same on any number of ranks.
"""
from . import drop, rayleigh_plateau, taylor_green

SCENE_MODULES = {
    "rayleigh_plateau": rayleigh_plateau,
    "drop": drop,
    "taylor_green": taylor_green,
}


def build_particles(case, x_lo=0.0, x_hi=None):
    """This rank's initial particles for ``case`` (x in [x_lo, x_hi))."""
    return SCENE_MODULES[case.scene].build(case, x_lo, case.derived.L if x_hi is None else x_hi)
