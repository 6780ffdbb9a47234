"""Case validation: clear errors (key, value, allowed), derived values, overrides."""
import glob
import json
import math
import os
import subprocess
import sys

import pytest

from parsph.case import CaseError, build_case, load_case

from ..conftest import CASES, DATA

RP = {"scene": "rayleigh_plateau", "dim": 2}


def _err(raw):
    with pytest.raises(CaseError) as e:
        build_case(raw)
    return str(e.value)


def test_unknown_key_suggests_closest():
    msg = _err({**RP, "flow": {"Reynolds": 18}})
    assert "flow.Reynolds" in msg and "did you mean 'flow.Re'" in msg
    msg = _err({**RP, "resolutoin": {"L_over_h": 64}})
    assert "did you mean 'resolution'" in msg


@pytest.mark.parametrize("raw,key,allowed", [
    ({"scene": "drop", "flow": {"mu_l": -1.0}}, "flow.mu_l", ">= 0"),
    ({**RP, "resolution": {"h_over_dr": 0.5}}, "resolution.h_over_dr", "[1, 4]"),
    ({**RP, "rayleigh_plateau": {"r0": 0.5}}, "rayleigh_plateau.r0", "L/2"),
    ({**RP, "flow": {"Re": "high"}}, "flow.Re", "a number"),
    ({**RP, "dim": 4}, "dim", "2, 3"),
    ({"scene": "bubble"}, "scene", "rayleigh_plateau"),
])
def test_bad_values_name_key_value_and_allowed(raw, key, allowed):
    msg = _err(raw)
    assert f"'{key}'" in msg and allowed in msg


def test_flow_key_foreign_to_scene():
    assert "does not apply to scene 'rayleigh_plateau'" in _err({**RP, "flow": {"sigma": 1.0}})


def test_derived_values_follow_the_paper():
    c = build_case({**RP, "resolution": {"L_over_h": 64, "h_over_dr": 2.0}})
    d = c.derived
    assert d.sigma == pytest.approx(0.1 / 1.4)               # eq. 3.3, rho_l = u0 = 1
    assert d.mu_l == pytest.approx(0.1 / 18)                 # eq. 3.4
    assert d.mu_g == pytest.approx(d.mu_l / 100) and d.rho_g == pytest.approx(1e-3)
    assert d.t_c == pytest.approx(math.sqrt(0.1 ** 2 / d.sigma))   # eq. 3.5, D = 2
    # the same B in both phases (docs/method.md)
    assert d.sound_speed_l ** 2 * d.rho_l / 7 == pytest.approx(d.sound_speed_g ** 2 * d.rho_g / 1.4)
    assert d.n_particles == 128 ** 2


def test_overrides_and_resolved_case_round_trip(tmp_path):
    c = load_case(os.path.join(CASES, "rp2d_L64.yaml"), ["resolution.L_over_h=32", "flow.epsilon=0.5"])
    assert c.resolution.L_over_h == 32 and c.flow.epsilon == 0.5
    p = tmp_path / "resolved.yaml"
    p.write_text(c.to_yaml())
    again = load_case(str(p))
    assert again.derived == c.derived


def test_exponent_floats_are_numbers_in_files_and_overrides(tmp_path):
    """YAML 1.1 (PyYAML's default) reads 1e-6 as a string; a case file and --set
    read it as the number a user means, while a quoted "1e-6" stays a string."""
    p = tmp_path / "c.yaml"
    p.write_text("scene: rayleigh_plateau\nrayleigh_plateau: {velocity_noise: 1e-6}\n"
                 "flow: {sound_speed_l: 3E1}\n")
    case = load_case(str(p), ["time.end=5e-1"])
    assert case.params["velocity_noise"] == 1e-6 and case.time.end == 0.5
    assert case.derived.sound_speed_l == 30.0
    with pytest.raises(CaseError, match="velocity_noise"):
        load_case(str(p), ['rayleigh_plateau.velocity_noise="1e-6"'])


def test_all_shipped_cases_load():
    files = sorted(glob.glob(os.path.join(CASES, "*.yaml")))
    names = {os.path.basename(f) for f in files}
    for n in ("rp2d_L64", "rp2d_L128", "rp2d_L256", "rp2d_L384", "rp2d_L512", "rp3d_L64",
              "rp3d_L128", "drop2d", "drop3d", "taylor_green2d"):
        assert n + ".yaml" in names
    for f in files:
        load_case(f)


def test_3d_particle_counts_match_reference():
    from parsph.scenes.lattice import lattice
    from parsph.scenes.rayleigh_plateau import liquid_mask
    ref = json.load(open(os.path.join(DATA, "reference.json")))["rayleigh_plateau"]["3d"]["particles"]
    c = load_case(os.path.join(CASES, "rp3d_L64.yaml"))
    x, _ = lattice(3, c.derived.n_side, c.derived.dr, 0.0, 1.0)
    assert len(x) == ref["L_over_h_64"]["total"]
    assert liquid_mask(x, 3, 1.0, 0.1).sum() == ref["L_over_h_64"]["liquid"]


def test_cli_bad_case_exits_2_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("scene: drop\nflow: {mu_l: -0.1}\n")
    r = subprocess.run([sys.executable, "-m", "parsph", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2
    assert "flow.mu_l" in r.stderr and "-0.1" in r.stderr and "Traceback" not in r.stderr
