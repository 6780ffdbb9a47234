"""The paper's 2D case (We 1.4, Re 18, ratios 1000/100) at the defaults: within the density target."""
import csv
import os

import pytest

from parsph.case import load_case
from parsph.decomposition.slabs import Slabs
from parsph.run import run

from ..conftest import CASES


def _run(tmp_path, L_over_h, extra=()):
    from mpi4py import MPI
    case = load_case(os.path.join(CASES, "rp2d_L64.yaml"),
                     [f"resolution.L_over_h={L_over_h}", f"output.dir={tmp_path}/rp",
                      "time.output_every=0.5", *extra])
    summary = run(case, Slabs(MPI.COMM_SELF, case), case.output.dir)
    rows = list(csv.DictReader(open(os.path.join(case.output.dir, "stats.csv"))))
    return case, summary, rows


def _check(case, summary, rows, t_end):
    """Completed to t_end; both phases within the density-error target while the
    neck is resolved (its half-width above the support radius 2h that the
    sound-speed rule covers, physics/eos.py); the neck thinned."""
    assert summary["status"] == "completed"
    assert float(rows[-1]["t_plus"]) == pytest.approx(t_end, abs=1e-9)
    d, r0 = case.derived, case.params["r0"]
    neck = [float(r["neck_over_r0"]) * r0 for r in rows]
    k = next(i for i, n in enumerate(neck) if n < 2 * d.h)
    assert k > 20
    err_l = max(float(r["max_density_error_liquid"]) for r in rows[:k])
    err_g = max(float(r["max_density_error_gas"]) for r in rows[:k])
    print(f"sound speed {d.sound_speed_l:.3g} ({d.sound_speed_rule}); while the neck > 2h "
          f"(to t+ {float(rows[k]['t_plus']):.2f}): density error liquid {100 * err_l:.2f} %, gas "
          f"{100 * err_g:.2f} %; whole run: {100 * summary['max_density_error_liquid']:.2f} / "
          f"{100 * summary['max_density_error_gas']:.2f} %")
    assert err_l <= d.density_error_target and err_g <= d.density_error_target
    assert neck[-1] < 0.6 * neck[0]


@pytest.fixture(scope="module")
def coarse_defaults(tmp_path_factory):
    """L/h = 32 at the shipped defaults to t+ = 1.3, snapshots every 0.05 t+."""
    return _run(tmp_path_factory.mktemp("defaults"), 32, ["time.end=1.3", "time.output_every=0.05"])


def test_rp2d_coarse_at_the_defaults(coarse_defaults):
    """L/h = 32 at the shipped defaults (projected start, sound speed derived
    from the 1 % target): through break-up (t+ ~ 1) to t+ = 1.3."""
    case, summary, rows = coarse_defaults
    assert case.params["initial_velocity"] == "projected" and case.flow.sound_speed_l is None
    _check(case, summary, rows, 1.3)


def test_rp2d_coarse_breakup_does_not_move_with_the_sound_speed(coarse_defaults, tmp_path):
    """A 1.5x stiffer liquid breaks up within one snapshot spacing (0.05 t+) of
    the derived sound speed's run. (With p_b in eq. 2.12, a floor from the
    explicit s_l, 2.25x larger, moved the break-up from 0.964 to 1.035,
    docs/validation.md; in the transport velocity p_b follows s_max.)"""
    from parsph.post.report import post_run
    case, _, _ = coarse_defaults
    s_l = 1.5 * case.derived.sound_speed_l
    stiff, summary, _ = _run(tmp_path, 32, ["time.end=1.3", "time.output_every=0.05",
                                            f"flow.sound_speed_l={s_l!r}"])
    assert summary["status"] == "completed"
    # the transport velocity's p_b follows the sound speed that sets dt (physics/transport.py)
    s_max = max(stiff.derived.sound_speed_l, stiff.derived.sound_speed_g)
    assert stiff.derived.background_pressure == pytest.approx(4 * s_max, rel=1e-14)
    tb = post_run(case.output.dir)["breakup_time_plus"]
    tb_stiff = post_run(stiff.output.dir)["breakup_time_plus"]
    print(f"break-up t+ {tb:.3f} at s_l = {case.derived.sound_speed_l:.3g}, {tb_stiff:.3f} at {s_l:.3g}")
    assert abs(tb_stiff - tb) <= 0.05


def test_rp2d_coarse_resolved_neck_does_not_move_with_the_background_pressure(coarse_defaults,
                                                                            tmp_path):
    """Four times the transport velocity's p_b: while the neck is resolved (its
    half-width above 2h, to t+ ~ 0.33) the particles' neck follows the
    defaults' within 2 % (measured 1.3 %, docs/validation.md, "The background
    pressure, 2D L/h = 32"); the kernel-scale break-up later is the expected
    failure below."""
    import numpy as np
    case, _, rows = coarse_defaults
    d, r0 = case.derived, case.params["r0"]
    strong, summary, rows4 = _run(tmp_path, 32, ["time.end=0.4", "time.output_every=0.4",
                                                 f"flow.background_pressure={4 * d.background_pressure!r}"])
    assert summary["status"] == "completed"
    t1 = np.array([float(r["t_plus"]) for r in rows])
    n1 = np.array([float(r["neck_over_r0"]) for r in rows])
    t4 = np.array([float(r["t_plus"]) for r in rows4])
    n4 = np.array([float(r["neck_over_r0"]) for r in rows4])
    k = int(np.argmax(n1 * r0 < 2 * d.h))
    assert t1[k] > 0.25 and t1[k] < t4[-1]
    rel = np.abs(np.interp(t1[:k], t4, n4) / n1[:k] - 1.0)
    print(f"the neck while above 2h (to t+ {t1[k]:.2f}): at 4x p_b at most {100 * rel.max():.2f} % "
          f"off the defaults' (t+ {t1[:k][rel.argmax()]:.2f})")
    assert rel.max() <= 0.02


# a known shortfall: make test-slow runs it
@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason="not met at L/h = 32: four times p_b moves this kernel-scale "
                   "break-up by 0.102 t+ on one host (1.068 / 0.966, snapshots every 0.05 t+) and by "
                   "0.049 on another (1.055 / 1.006, the same commit: the host's arithmetic moves the "
                   "reading); at L/h = 64 by 0.009 (docs/validation.md)")
def test_rp2d_coarse_breakup_does_not_move_with_the_background_pressure(coarse_defaults, tmp_path):
    """Four times the transport velocity's p_b: the break-up moves by at most
    0.05 t+, about the scatter of this kernel-scale reading itself (a velocity
    perturbation of 1e-3 u0 moved it by 0.032 t+ at L/h = 32, docs/validation.md,
    "The transport velocity"); with p_b in eq. 2.12 four times the floor moved
    it by 0.088."""
    from parsph.post.report import post_run
    bound = 0.05
    case, _, _ = coarse_defaults
    assert case.derived.background_pressure_acts == "transport"
    p_b = 4 * case.derived.background_pressure
    strong, summary, _ = _run(tmp_path, 32, ["time.end=1.3", "time.output_every=0.05",
                                             f"flow.background_pressure={p_b!r}"])
    assert summary["status"] == "completed"
    tb = post_run(case.output.dir)["breakup_time_plus"]
    tb_strong = post_run(strong.output.dir)["breakup_time_plus"]
    print(f"break-up t+ {tb:.3f} at p_b = {case.derived.background_pressure:.4g}, "
          f"{tb_strong:.3f} at {p_b:.4g}")
    assert abs(tb_strong - tb) <= bound


@pytest.mark.slow
def test_rp2d_L64_at_the_defaults(tmp_path):
    """L/h = 64, the paper's case, at the defaults, to t+ = 2."""
    case, summary, rows = _run(tmp_path, 64, [])
    _check(case, summary, rows, 2.0)


def test_rp2d_coarse_with_the_interface_term(tmp_path):
    """L/h = 32 with eq. 2.20 on (epsilon = 0.5): the sound speed derived with
    the interface term (physics/eos.py) keeps both phases within the target
    while the neck is resolved (its half-width above 2h, to t+ ~ 0.23; without
    the term, s_l = 23.9 gives 1.74 / 1.62 %, docs/validation.md)."""
    case, summary, rows = _run(tmp_path, 32, ["flow.epsilon=0.5", "time.end=0.3",
                                              "time.output_every=0.3"])
    d, r0 = case.derived, case.params["r0"]
    assert d.sound_speed_rule == "interface"
    assert summary["status"] == "completed"
    neck = [float(r["neck_over_r0"]) * r0 for r in rows]
    k = next((i for i, n in enumerate(neck) if n < 2 * d.h), len(rows))
    assert float(rows[k - 1]["t_plus"]) > 0.2
    err_l = max(float(r["max_density_error_liquid"]) for r in rows[:k])
    err_g = max(float(r["max_density_error_gas"]) for r in rows[:k])
    print(f"sound speed {d.sound_speed_l:.3g} ({d.sound_speed_rule}); while the neck > 2h "
          f"(to t+ {float(rows[k - 1]['t_plus']):.2f}): density error liquid {100 * err_l:.2f} %, "
          f"gas {100 * err_g:.2f} %")
    assert err_l <= d.density_error_target and err_g <= d.density_error_target
    # the tensile floor (physics/eos.py) keeps the liquid from clumping
    assert case.flow.background_pressure is None and d.background_pressure > 0
    clumped, closest = _liquid_clumping(case)
    print(f"liquid clumping at t+ 0.3: {100 * clumped:.2f} %, closest pair {closest:.2f} dr")
    assert clumped < 0.005


def _liquid_clumping(case):
    from parsph.io.snapshot import list_snapshots, read_snapshot_rows
    from parsph.post.clumping import close_fraction
    f, _ = read_snapshot_rows(list_snapshots(case.output.dir)[-1], ["x", "phase"])
    d = case.derived
    return close_fraction(f["x"][f["phase"] == 1], d.L, d.dr)


def test_rp2d_coarse_interface_term_clumps_without_the_tensile_floor(tmp_path):
    """The control of the floor: the same run with p_b = 0 (the paper's eq. 2.12)
    clumps, 9.6 % of the liquid within 0.2 dr of a liquid neighbour by t+ 0.2 and
    12.5 % by 0.3 (docs/history/validation-tensile-floor.md, "The tensile floor")."""
    case, summary, _ = _run(tmp_path, 32, ["flow.epsilon=0.5", "flow.background_pressure=0",
                                           "time.end=0.3", "time.output_every=0.3"])
    assert summary["status"] == "completed" and case.derived.background_pressure == 0
    clumped, closest = _liquid_clumping(case)
    print(f"p_b = 0: liquid clumping at t+ 0.3: {100 * clumped:.2f} %, closest pair {closest:.3f} dr")
    assert clumped > 0.05
