"""The package layout's contracts: imports run one way, MPI stays in its two packages."""
import ast
import os
import subprocess
import sys

from ..conftest import ROOT

PKG = os.path.join(ROOT, "parsph")


def _imports(path):
    """Absolute module names a file of parsph imports (relative ones resolved)."""
    rel = os.path.relpath(path, ROOT)[:-3].replace(os.sep, ".")
    package = rel.rsplit(".", 1)[0] if not rel.endswith("__init__") else rel.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(open(path).read())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")
                parts = parts[:len(parts) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            out.add(base)
            out |= {f"{base}.{a.name}" for a in node.names}
    return out


def _files(sub):
    d = os.path.join(PKG, sub)
    return [os.path.join(d, f) for f in os.listdir(d) if f.endswith(".py")]


def test_physics_is_a_leaf_and_kernels_do_not_import_stages():
    for f in _files("physics"):
        bad = {m for m in _imports(f) if m.startswith("parsph.") and not m.startswith("parsph.physics")}
        assert not bad, f"{f} imports {bad}"
    for f in _files("kernels"):
        bad = {m for m in _imports(f) if m.startswith(("parsph.stages", "parsph.simulation",
                                                       "parsph.case", "parsph.decomposition"))}
        assert not bad, f"{f} imports {bad}"


def test_only_decomposition_and_io_import_mpi4py():
    allowed = ("decomposition", "io")
    for dirpath, _, names in os.walk(PKG):
        for n in names:
            if not n.endswith(".py") or n == "__main__.py":
                continue
            path = os.path.join(dirpath, n)
            sub = os.path.relpath(dirpath, PKG).split(os.sep)[0]
            if any(m.startswith("mpi4py") for m in _imports(path)):
                assert sub in allowed, f"{path} imports mpi4py"


def test_serial_post_imports_without_mpi4py():
    code = ("import sys; import parsph.post.report, parsph.post.study_report, parsph.case; "
            "sys.exit(1 if 'mpi4py' in sys.modules else 0)")
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0
