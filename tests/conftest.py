import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASES = os.path.join(ROOT, "cases")
DATA = os.path.join(ROOT, "tests", "data")   # reference values the tests use (from reference.json)

