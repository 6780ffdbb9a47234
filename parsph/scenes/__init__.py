"""Initial conditions and their analysis as plug-ins, one package per scene.

A scene package ``parsph/scenes/<name>/`` brings everything the rest of the
code asks of it; nothing outside ``parsph/scenes`` names a scene. Its
``__init__`` holds what the solver needs:

* ``NAME``, ``DIMS`` (the dimensions it supports), ``BLOCK`` (its own case
  block, a dict of :class:`parsph.schema.Key`) and ``FLOW_KEYS`` (the ``flow``
  keys it takes; :class:`parsph.case.Flow` holds only these);
* ``scales(dim, h, dr, n_side, flow, params)``: its dimensional scales
  (sigma, mu_l, t_c, velocity scale, the largest capillary pressure it
  resolves, the transient rate of its start, whether it has a gas, the
  lattice offset and the initial liquid volume), which ``case.derive`` turns
  into the ``derived`` block;
* ``check(dim, h, flow, params)``: a CaseError message for a combination its keys
  cannot express, or None;
* ``build(case, x_lo, x_hi)``: this rank's particles (x in [x_lo, x_hi)) as a
  dict of arrays ``x, v, phase, id``. Particles sit on the lattice
  (i + 1/2) dr filling the whole periodic box (eq. 2.11 needs it filled);
  ``id`` is the lattice index, global and the same on any number of ranks;
* ``STATS_COLUMNS`` and ``stats(case, x, phase, reduce_max)``: its extra
  stats.csv columns, from this rank's owned particles and a global maximum;

and, as functions that import on demand (so the solver never loads post):

* ``post_hooks()``: its post module, with ``analyse(run_dir, snaps, case, fig_dir,
  plt, reader, references, grid_refine)`` (results for summary.json) and
  optionally ``grids_share`` (a non-root rank's share of a parallel post),
  ``stats_panel(ax, st, case)`` (its panel of stats.png) and ``headline(summary)``
  (its lines of the terminal report);
* ``study_hook()`` (optional): what a study report measures
  (:mod:`parsph.post.study_report`; without one, the analytic comparison);
* ``interface_measure(dim, L, params)`` (optional): the initial interface
  length or area, for the stability map's energy bound;
* ``interface_distance(dim, L, params, x)`` (optional): the signed distance of
  points x from the initial interface, negative in the liquid, for the start's
  band of ``resolution.fine_zone: interface``.

:func:`hook` reads an optional one. Adding a scene is one package here and
nothing else: every sub-package of this folder is a scene (``SCENE_MODULES``).
"""
import importlib
import pkgutil

# the paper's scene first (the README's key table follows this order), then
# every other package of this folder: a new scene is a new folder
FIRST = "rayleigh_plateau"
_names = sorted((m.name for m in pkgutil.iter_modules(__path__) if m.ispkg),
                key=lambda n: (n != FIRST, n))
SCENE_MODULES = {}
for _name in _names:
    _module = importlib.import_module(f"{__name__}.{_name}")
    SCENE_MODULES[_module.NAME] = _module


def scene_module(name):
    return SCENE_MODULES[name]


def hook(name, what):
    """Scene ``name``'s optional hook ``what`` (a function of its package), or None."""
    return getattr(SCENE_MODULES[name], what, None)


def post_hooks(name):
    """Scene ``name``'s post module, or None."""
    f = hook(name, "post_hooks")
    return None if f is None else f()


def build_particles(case, x_lo=0.0, x_hi=None):
    """This rank's initial particles for ``case`` (x in [x_lo, x_hi))."""
    return SCENE_MODULES[case.scene].build(case, x_lo, case.derived.L if x_hi is None else x_hi)
