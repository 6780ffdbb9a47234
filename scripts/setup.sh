#!/usr/bin/env bash
# Idempotent set-up for parsph: Debian's Open MPI + parallel HDF5, a .venv,
# h5py built against MPI-HDF5, and parsph installed editable.
# Each step checks first and is skipped when already done (seconds).
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
PY="$VENV/bin/python"
log() { printf '[setup] %s\n' "$*"; }

# 1. System packages (Debian). On a cluster, load the site's MPI and parallel
#    HDF5 modules instead and set PARSPH_SKIP_APT=1.
need_apt=0
command -v mpicc >/dev/null 2>&1 || need_apt=1
command -v mpirun >/dev/null 2>&1 || need_apt=1
command -v pkg-config >/dev/null 2>&1 || need_apt=1
if [ $need_apt = 0 ] && ! pkg-config --exists hdf5-openmpi 2>/dev/null; then need_apt=1; fi
if [ $need_apt = 1 ] && [ -z "${PARSPH_SKIP_APT:-}" ]; then
  log "installing Debian packages: openmpi-bin libopenmpi-dev libhdf5-openmpi-dev pkg-config"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq openmpi-bin libopenmpi-dev libhdf5-openmpi-dev pkg-config >/dev/null
fi

# 1b. For the tests (PARSPH_WITH_PARAVIEW=1, set by `make test`): Debian's
#     ParaView, whose pvpython reads our XDMF in tests/integration/test_paraview.py.
if [ -n "${PARSPH_WITH_PARAVIEW:-}" ] && ! command -v pvpython >/dev/null 2>&1 \
   && [ -z "${PARSPH_SKIP_APT:-}" ]; then
  log "installing Debian's paraview (pvpython, for the XDMF reader tests; once)"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends paraview python3-paraview >/dev/null
fi

# 2. Virtual environment and Python packages.
if [ ! -x "$PY" ]; then
  log "creating $VENV"
  python3 -m venv "$VENV"
fi
if ! "$PY" -c "import numpy, numba, mpi4py, yaml, pytest, pytest_mpi, matplotlib, scipy, ruff" 2>/dev/null; then
  log "installing Python packages into $VENV"
  "$PY" -m pip install -q -U pip
  "$PY" -m pip install -q -U "setuptools>=70" wheel cython pkgconfig
  "$PY" -m pip install -q "numpy>=1.24" "numba>=0.59" "mpi4py>=3.1" "pyyaml>=6" \
      "pytest>=7" "pytest-mpi>=0.6" "matplotlib>=3.7" "scipy>=1.10" "ruff>=0.5"
fi

# 3. h5py against MPI-parallel HDF5 (PyPI's wheel has no MPI).
if ! "$PY" -c "import h5py, sys; sys.exit(0 if h5py.get_config().mpi else 1)" 2>/dev/null; then
  log "building h5py against parallel HDF5 (about 3 minutes, once)"
  "$PY" -m pip uninstall -q -y h5py 2>/dev/null || true
  CC=mpicc HDF5_MPI=ON HDF5_PKGCONFIG_NAME=${HDF5_PKGCONFIG_NAME:-hdf5-openmpi} \
    "$PY" -m pip install -q --no-binary=h5py --no-build-isolation "h5py>=3.8"
fi

# 4. parsph itself, editable.
if ! "$PY" -c "import parsph" 2>/dev/null || [ pyproject.toml -nt "$VENV/.parsph-installed" ]; then
  log "installing parsph (editable)"
  "$PY" -m pip install -q --no-deps --no-build-isolation -e .
  touch "$VENV/.parsph-installed"
fi
log "ready: $("$PY" -c 'import numba, h5py, mpi4py; print("numba", numba.__version__, "| h5py", h5py.__version__, "mpi", h5py.get_config().mpi, "| mpi4py", mpi4py.__version__)')"
