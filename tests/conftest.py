import os
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = os.path.join(ROOT, "cases")
SHARED = os.path.join(os.path.dirname(ROOT), "shared")


@pytest.fixture
def python():
    return sys.executable
