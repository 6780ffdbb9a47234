"""The test-only fault hook (parsph/faults.py): off unless its variable is set,
strict about its spelling, and each fault fires once, where it was asked to."""
import numpy as np
import pytest

from parsph import faults


class _Parts:
    n_owned = 3

    def __init__(self):
        self.v = np.zeros((3, 2))


def test_off_unless_the_variable_is_set(monkeypatch):
    monkeypatch.delenv(faults.ENV, raising=False)
    assert faults.active() == []
    faults.reset()
    parts = _Parts()
    for step in range(100):
        faults.at_step(0, step, parts)
        faults.at_write("snapshot", 0, step, "f.h5")
    assert np.all(parts.v == 0.0)


def test_a_misspelt_fault_is_refused():
    with pytest.raises(faults.FaultSpecError, match="unknown fault 'rase'"):
        faults.parse("rase:rank=1")
    with pytest.raises(faults.FaultSpecError, match="allowed: rank=R, step=N"):
        faults.parse("raise:ranks=1")
    assert faults.parse("raise:rank=1:step=30, enospc") == [
        {"action": "raise", "point": "step", "rank": 1, "step": 30, "text": "raise:rank=1:step=30"},
        {"action": "enospc", "point": "snapshot", "rank": None, "step": None, "text": "enospc"}]


def test_each_fault_fires_once_on_its_rank_from_its_step(monkeypatch):
    monkeypatch.setenv(faults.ENV, "raise:rank=1:step=30,nan:step=5,enospc:rank=0:step=10")
    faults.reset()
    parts = _Parts()
    faults.at_step(0, 4, parts)
    assert np.all(parts.v == 0.0)
    faults.at_step(0, 5, parts)                      # nan, any rank, from step 5
    assert np.isnan(parts.v[0, 0]) and np.isfinite(parts.v[1:]).all()
    faults.at_step(0, 40, parts)                     # raise is rank 1's
    with pytest.raises(RuntimeError, match="injected fault .* on rank 1 at step 31"):
        faults.at_step(1, 31, parts)
    faults.at_step(1, 32, parts)                     # once
    faults.at_write("checkpoint", 0, 20, "c.h5")     # enospc is a snapshot's
    with pytest.raises(OSError, match="No space left on device") as e:
        faults.at_write("snapshot", 0, 12, "s.h5")
    assert e.value.filename == "s.h5"
    faults.at_write("snapshot", 0, 13, "s.h5")
    faults.reset()
