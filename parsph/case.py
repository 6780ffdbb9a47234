"""Case files: YAML -> frozen, validated dataclasses, plus derived quantities.

A case is validated completely before any computation. Every problem raises
:class:`CaseError` with one message naming the key, the value and what is
allowed; the CLI prints it and exits with status 2.

Units (DESIGN.md): L = 1, rho_l = 1, and the scene's velocity scale 1, so
for ``rayleigh_plateau`` r0 = 0.1, sigma = rho_l r0 u0^2 / We (eq. 3.3) and
mu_l = rho_l u0 r0 / Re (eq. 3.4). Times in the case file are in units of
the scene's t_c: eq. 3.5, t_c = sqrt(rho_l r0^D / sigma), for
``rayleigh_plateau`` (for D = 2 the paper's convention); sqrt(rho_l R^D / sigma)
for ``drop``; L / U for ``taylor_green``.
"""
from __future__ import annotations

import copy
import difflib
import math
from dataclasses import dataclass, field, fields
from typing import Any

import yaml

from .kernels.wendland import lattice_number_density
from .physics.eos import gas_sound_speed, sound_speed_rule

SCENES = ("rayleigh_plateau", "drop", "taylor_green")
OUTPUT_FIELDS = ("x", "v", "rho", "p", "phase", "id", "color")
REQUIRED = object()
# Verlet skin of the neighbour lists in units of h. 0.3 h adds ~33 % (2D) /
# ~48 % (3D) candidates, which only the neighbour build and the density pass
# visit (the other stages use the support list). Fast gas particles (spurious
# currents of ~10 u0) trigger the rebuilds: from a 3D L/h = 32 checkpoint at
# t+ = 2.65, 60 steps took 21 builds and 37 s at 0.15 h, 11 builds and 28 s at 0.3 h,
# 8 builds and 27 s at 0.45 h (2 ranks); 2D gains 4-6 %.
SKIN_OVER_H = 0.3


class CaseError(ValueError):
    """A case file problem: the message names the key, the value and what is allowed."""


# --------------------------------------------------------------------------- schema
@dataclass(frozen=True)
class Key:
    kind: str                      # int | float | str | bool | floats | strs
    default: Any
    check: Any = None              # callable(value) -> bool
    allowed: str = ""              # human text of what is allowed
    nullable: bool = False
    choices: tuple = ()


def _pos(v):
    return v > 0


def _nonneg(v):
    return v >= 0


SCHEMA: dict[str, Any] = {
    "scene": Key("str", REQUIRED, choices=SCENES),
    "dim": Key("int", 2, choices=(2, 3)),
    "resolution": {
        "L_over_h": Key("int", 64, lambda v: v >= 8, "an integer >= 8"),
        "h_over_dr": Key("float", 2.0, lambda v: 1.0 <= v <= 4.0, "a number in [1, 4]"),
    },
    "flow": {
        "We": Key("float", 1.4, _pos, "> 0"),
        "Re": Key("float", 18.0, _pos, "> 0"),
        "sigma": Key("float", 1.0, _nonneg, ">= 0"),
        "mu_l": Key("float", 0.1, _nonneg, ">= 0"),
        "density_ratio": Key("float", 1000.0, lambda v: v >= 1, ">= 1 (rho_l / rho_g)"),
        "viscosity_ratio": Key("float", 100.0, _pos, "> 0 (mu_l / mu_g)"),
        "epsilon": Key("float", 0.0, _nonneg, ">= 0 (0 switches eq. 2.20 off)"),
        "gamma_l": Key("float", 7.0, lambda v: v >= 1, ">= 1"),
        "gamma_g": Key("float", 1.4, lambda v: v >= 1, ">= 1"),
        "sound_speed_l": Key("float", None, _pos, "> 0, or null for the rule", nullable=True),
        "background_pressure": Key("float", 0.0, _nonneg, ">= 0"),
        "csf_zero_net_force": Key("bool", True),
    },
    "time": {
        "end": Key("float", 2.0, _pos, "> 0 (units of t_c)"),
        "output_every": Key("float", 0.1, _pos, "> 0 (units of t_c)"),
        "max_steps": Key("int", None, _pos, "a positive integer or null", nullable=True),
        "cfl": Key("float", 0.25, lambda v: 0 < v <= 1, "in (0, 1]"),
        "viscous_number": Key("float", 0.125, lambda v: 0 < v <= 0.5, "in (0, 0.5]"),
        "capillary_number": Key("float", 0.25, lambda v: 0 < v <= 1, "in (0, 1]"),
        "force_number": Key("float", 0.25, lambda v: 0 < v <= 1, "in (0, 1]"),
        "stats_every": Key("int", 20, _pos, "a positive integer (steps)"),
        "progress_seconds": Key("float", 5.0, _pos, "> 0 (seconds)"),
    },
    "output": {
        "dir": Key("str", "runs/out"),
        "fields": Key("strs", list(OUTPUT_FIELDS),
                      lambda v: set(v) <= set(OUTPUT_FIELDS) and len(v) > 0,
                      f"a non-empty list from {list(OUTPUT_FIELDS)}"),
        "snapshots": Key("bool", True),
        "compression": Key("int", None, lambda v: 1 <= v <= 9, "a gzip level 1-9, or null",
                           nullable=True),
    },
    "checkpoint": {
        "every_steps": Key("int", None, _pos, "a positive integer or null", nullable=True),
        "every_minutes": Key("float", 30.0, _pos, "> 0 (wall-clock minutes), or null", nullable=True),
        "keep": Key("int", 2, _pos, "a positive integer"),
        "at_end": Key("bool", True),
    },
    "rayleigh_plateau": {
        "r0": Key("float", 0.1, lambda v: 0 < v < 0.5, "0 < r0 < L/2 = 0.5"),
        "u0": Key("float", 1.0, _pos, "> 0"),
    },
    "drop": {
        "radius": Key("float", 0.2, lambda v: 0 < v < 0.5, "0 < radius < L/2 = 0.5"),
        "mode": Key("int", 0, _nonneg, "an integer >= 0 (0: no deformation)"),
        "amplitude": Key("float", 0.0, lambda v: -0.5 < v < 0.5, "-0.5 < amplitude < 0.5"),
        "velocity": Key("floats", None, None, "a list of dim numbers, or null", nullable=True),
    },
    "taylor_green": {
        "U": Key("float", 1.0, _pos, "> 0"),
        "wavenumber": Key("int", 1, _pos, "a positive integer (periods per L)"),
    },
}

# flow keys a scene accepts (the others are derived or meaningless for it)
FLOW_KEYS = {
    "rayleigh_plateau": {"We", "Re", "density_ratio", "viscosity_ratio", "epsilon",
                         "gamma_l", "gamma_g", "sound_speed_l", "background_pressure",
                         "csf_zero_net_force"},
    "drop": {"sigma", "mu_l", "density_ratio", "viscosity_ratio", "epsilon", "gamma_l",
             "gamma_g", "sound_speed_l", "background_pressure", "csf_zero_net_force"},
    "taylor_green": {"Re", "gamma_l", "sound_speed_l", "background_pressure"},
}


def _fmt(v):
    return repr(v) if isinstance(v, str) else yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()


def _coerce(path, key: Key, value):
    if value is None:
        if key.nullable:
            return None
        raise CaseError(f"case key '{path}': value null is not allowed; expected {_kind_text(key)}")
    k = key.kind
    ok = True
    if k == "int":
        ok = isinstance(value, int) and not isinstance(value, bool)
        if not ok and isinstance(value, float) and value.is_integer():
            value, ok = int(value), True
    elif k == "float":
        ok = isinstance(value, (int, float)) and not isinstance(value, bool)
        value = float(value) if ok else value
        if ok and not math.isfinite(value):
            raise CaseError(f"case key '{path}': value {value} is not finite; expected {_kind_text(key)}")
    elif k == "str":
        ok = isinstance(value, str)
    elif k == "bool":
        ok = isinstance(value, bool)
    elif k == "floats":
        ok = isinstance(value, (list, tuple)) and all(
            isinstance(e, (int, float)) and not isinstance(e, bool) for e in value)
        value = [float(e) for e in value] if ok else value
    elif k == "strs":
        ok = isinstance(value, (list, tuple)) and all(isinstance(e, str) for e in value)
        value = list(value) if ok else value
    if not ok:
        raise CaseError(f"case key '{path}': value {_fmt(value)} has the wrong type; "
                        f"expected {_kind_text(key)}")
    if key.choices and value not in key.choices:
        raise CaseError(f"case key '{path}': value {_fmt(value)} is not allowed; "
                        f"choose one of {', '.join(map(str, key.choices))}")
    if key.check is not None and not key.check(value):
        raise CaseError(f"case key '{path}': value {_fmt(value)} is out of range; allowed: {key.allowed}")
    return value


def _kind_text(key):
    text = {"int": "an integer", "float": "a number", "str": "a string", "bool": "true or false",
            "floats": "a list of numbers", "strs": "a list of strings"}[key.kind]
    if key.allowed:
        text += f" ({key.allowed})"
    if key.choices:
        text = "one of " + ", ".join(map(str, key.choices))
    return text


def _suggest(path, name, valid):
    lower = {v.lower(): v for v in valid}
    close = [lower[c] for c in difflib.get_close_matches(name.lower(), list(lower), n=1, cutoff=0.5)]
    if not close:   # 'Reynolds' -> 'Re': a valid key that starts the given one
        close = [v for v in sorted(valid, key=len, reverse=True) if name.lower().startswith(v.lower())]
    hint = f"; did you mean '{path}{close[0]}'?" if close else ""
    return (f"unknown case key '{path}{name}'{hint} allowed keys"
            f"{' under ' + path.rstrip('.') if path else ''}: {', '.join(sorted(valid))}")


def _validate_block(raw, schema, path=""):
    if not isinstance(raw, dict):
        raise CaseError(f"case key '{path.rstrip('.') or '<top>'}': value {_fmt(raw)} "
                        "must be a mapping of keys")
    out = {}
    for name in raw:
        if not isinstance(name, str) or name not in schema:
            raise CaseError(_suggest(path, str(name), schema))
    for name, spec in schema.items():
        full = path + name
        if isinstance(spec, dict):
            out[name] = _validate_block(raw.get(name) or {}, spec, full + ".")
        elif name in raw:
            out[name] = _coerce(full, spec, raw[name])
        elif spec.default is REQUIRED:
            raise CaseError(f"case key '{full}' is required; expected {_kind_text(spec)}")
        else:
            out[name] = copy.deepcopy(spec.default)
    return out


# --------------------------------------------------------------------------- dataclasses
@dataclass(frozen=True)
class Resolution:
    L_over_h: int
    h_over_dr: float


@dataclass(frozen=True)
class Flow:
    We: float
    Re: float
    sigma: float
    mu_l: float
    density_ratio: float
    viscosity_ratio: float
    epsilon: float
    gamma_l: float
    gamma_g: float
    sound_speed_l: float | None
    background_pressure: float
    csf_zero_net_force: bool


@dataclass(frozen=True)
class Time:
    end: float
    output_every: float
    max_steps: int | None
    cfl: float
    viscous_number: float
    capillary_number: float
    force_number: float
    stats_every: int
    progress_seconds: float


@dataclass(frozen=True)
class Output:
    dir: str
    fields: tuple
    snapshots: bool
    compression: int | None


@dataclass(frozen=True)
class Checkpoint:
    every_steps: int | None
    every_minutes: float | None
    keep: int
    at_end: bool


@dataclass(frozen=True)
class Derived:
    """Every dimensional value a run uses (written to the resolved case.yaml)."""
    L: float
    h: float
    dr: float
    n_side: int
    n_particles: int
    rho_l: float
    rho_g: float
    mu_l: float
    mu_g: float
    sigma: float
    sound_speed_l: float
    sound_speed_g: float
    B: float
    theta0: float
    mass_l: float
    mass_g: float
    t_c: float
    velocity_scale: float
    two_phase: bool
    skin: float


@dataclass(frozen=True)
class Case:
    scene: str
    dim: int
    resolution: Resolution
    flow: Flow
    time: Time
    output: Output
    checkpoint: Checkpoint
    params: dict            # the scene's own block, validated
    derived: Derived
    raw: dict = field(repr=False, default_factory=dict)   # the validated input tree

    def to_dict(self):
        """The resolved case: every default filled in, plus the ``derived`` block."""
        d = copy.deepcopy(self.raw)
        d["derived"] = {f.name: getattr(self.derived, f.name) for f in fields(self.derived)}
        return d

    def to_yaml(self):
        return yaml.safe_dump(self.to_dict(), sort_keys=False)


# --------------------------------------------------------------------------- loading
def apply_overrides(raw, overrides):
    """Apply ``--set a.b=value`` strings (value parsed as YAML) to a raw tree."""
    raw = copy.deepcopy(raw)
    for item in overrides or ():
        if "=" not in item:
            raise CaseError(f"--set {item!r}: expected key.path=value")
        path, text = item.split("=", 1)
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise CaseError(f"--set {item!r}: value is not valid YAML ({exc})") from None
        node = raw
        parts = path.strip().split(".")
        for p in parts[:-1]:
            if not isinstance(node.get(p, {}), dict):
                raise CaseError(f"--set {item!r}: '{p}' is not a block")
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return raw


def read_yaml(path, what="case", error=CaseError):
    """The YAML tree of a ``what`` file; ``error`` (one message) if missing or invalid."""
    try:
        with open(path) as fh:
            return yaml.safe_load(fh) or {}
    except FileNotFoundError:
        raise error(f"{what} file {str(path)!r} not found") from None
    except yaml.YAMLError as exc:
        raise error(f"{what} file {str(path)!r} is not valid YAML: {exc}") from None


def load_case(path, overrides=()):
    """Read a YAML case file, apply overrides, validate, derive."""
    return build_case(apply_overrides(read_yaml(path), overrides))


def build_case(raw):
    """Validate a raw case tree (a dict) and return a :class:`Case`."""
    if not isinstance(raw, dict):
        raise CaseError("a case file must be a mapping of keys")
    raw = {k: v for k, v in raw.items() if k != "derived"}   # a resolved case re-reads
    tree = _validate_block(raw, SCHEMA)
    scene = tree["scene"]
    allowed = FLOW_KEYS[scene]
    for k in (raw.get("flow") or {}):
        if k not in allowed:
            raise CaseError(f"case key 'flow.{k}' does not apply to scene '{scene}'; "
                            f"allowed flow keys: {', '.join(sorted(allowed))}")
    for other in SCENES:
        if other != scene and other in raw:
            raise CaseError(f"case block '{other}' given but scene is '{scene}'; "
                            f"use a '{scene}' block or remove it")
    # keep only the scene's own block and the flow keys it uses
    tree["flow"] = {k: v for k, v in tree["flow"].items() if k in allowed}
    for other in SCENES:
        if other != scene:
            tree.pop(other, None)
    flow_full = {k: SCHEMA["flow"][k].default for k in SCHEMA["flow"]}
    flow_full.update(tree["flow"])
    params = tree[scene]
    dim = tree["dim"]
    if scene == "taylor_green" and dim != 2:
        raise CaseError(f"case key 'dim': value {dim} is not allowed for scene 'taylor_green'; allowed: 2")
    if scene == "drop" and params["velocity"] is not None and len(params["velocity"]) != dim:
        raise CaseError(f"case key 'drop.velocity': value {_fmt(params['velocity'])} must have "
                        f"dim = {dim} components")
    tm = tree["time"]
    if tm["output_every"] > tm["end"]:
        raise CaseError(f"case key 'time.output_every': value {tm['output_every']} is out of range; "
                        f"allowed: <= time.end = {tm['end']}")
    derived = derive(scene, dim, tree["resolution"], flow_full, params)
    return Case(scene=scene, dim=dim, resolution=Resolution(**tree["resolution"]),
                flow=Flow(**flow_full), time=Time(**tm),
                output=Output(dir=tree["output"]["dir"], fields=tuple(tree["output"]["fields"]),
                              snapshots=tree["output"]["snapshots"],
                              compression=tree["output"]["compression"]),
                checkpoint=Checkpoint(**tree["checkpoint"]),
                params=params, derived=derived, raw=tree)


def derive(scene, dim, res, flow, params):
    """Dimensional values from the dimensionless input (see module doc)."""
    L = 1.0
    h = L / res["L_over_h"]
    n_side_f = res["L_over_h"] * res["h_over_dr"]
    n_side = int(round(n_side_f))
    if abs(n_side - n_side_f) > 1e-9 * n_side_f:
        raise CaseError(
            f"case key 'resolution.h_over_dr': value {res['h_over_dr']} gives "
            f"L/dr = {n_side_f:g} particles per side, not an integer; allowed: values with "
            "L_over_h * h_over_dr integral (e.g. 2.0, or 1.5625 with L_over_h a multiple of 16)")
    dr = L / n_side
    rho_l = 1.0
    two_phase = scene != "taylor_green"
    rho_g = rho_l / flow["density_ratio"] if two_phase else rho_l
    if scene == "rayleigh_plateau":
        r0, u0 = params["r0"], params["u0"]
        if r0 < 2 * h:
            raise CaseError(f"case key 'rayleigh_plateau.r0': value {r0} is out of range; "
                            f"allowed: >= 2h = {2 * h:g} so the column is resolved")
        sigma = rho_l * r0 * u0 ** 2 / flow["We"]          # eq. 3.3
        mu_l = rho_l * u0 * r0 / flow["Re"]                # eq. 3.4
        t_c = math.sqrt(rho_l * r0 ** dim / sigma)          # eq. 3.5
        velocity_scale, p_cap = u0, sigma / r0
    elif scene == "drop":
        R = params["radius"]
        if R < 2 * h:
            raise CaseError(f"case key 'drop.radius': value {R} is out of range; "
                            f"allowed: >= 2h = {2 * h:g} so the drop is resolved")
        sigma, mu_l = flow["sigma"], flow["mu_l"]
        if sigma <= 0:
            raise CaseError("case key 'flow.sigma': value 0 is out of range; allowed: > 0 for a drop")
        t_c = math.sqrt(rho_l * R ** dim / sigma)
        vel = params["velocity"] or [0.0] * dim
        velocity_scale = math.sqrt(sum(c * c for c in vel))
        p_cap = (dim - 1) * sigma / R
    else:  # taylor_green
        U = params["U"]
        sigma, mu_l = 0.0, rho_l * U * L / flow["Re"]
        t_c = L / U
        velocity_scale, p_cap = U, 0.0
    mu_g = mu_l / flow["viscosity_ratio"] if two_phase else mu_l
    s_l = flow["sound_speed_l"] or sound_speed_rule(velocity_scale, p_cap, rho_l)
    s_g = gas_sound_speed(s_l, rho_l, rho_g, flow["gamma_l"], flow["gamma_g"]) if two_phase else s_l
    theta0 = lattice_number_density(dim, h, dr)
    return Derived(L=L, h=h, dr=dr, n_side=n_side, n_particles=n_side ** dim, rho_l=rho_l,
                   rho_g=rho_g, mu_l=mu_l, mu_g=mu_g, sigma=sigma, sound_speed_l=s_l,
                   sound_speed_g=s_g, B=s_l ** 2 * rho_l / flow["gamma_l"], theta0=theta0,
                   mass_l=rho_l / theta0, mass_g=rho_g / theta0, t_c=t_c,
                   velocity_scale=velocity_scale, two_phase=two_phase,
                   skin=SKIN_OVER_H * h)
