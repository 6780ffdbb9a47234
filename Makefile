# parsph: the two commands a new user needs are `make demo` and `make test`.
# Each first runs scripts/setup.sh, which installs whatever is missing
# (Debian's Open MPI and parallel HDF5, .venv, h5py against MPI-HDF5, parsph)
# and takes seconds when everything is already there.
SHELL := /bin/bash
PY := .venv/bin/python
export OMPI_ALLOW_RUN_AS_ROOT := 1
export OMPI_ALLOW_RUN_AS_ROOT_CONFIRM := 1
export OMPI_MCA_rmaps_base_oversubscribe := 1
NP ?= 2
DEMO_DIR ?= runs/demo_rp2d_L64

.PHONY: setup setup-test demo test test-slow test-scale test-faults check bench clean

setup:
	@bash scripts/setup.sh

# the tests also need Debian's ParaView (pvpython reads our XDMF)
setup-test:
	@PARSPH_WITH_PARAVIEW=1 bash scripts/setup.sh

# the demo runs NP ranks (default 2), one Numba thread each
MPIRUN := mpirun --oversubscribe -x NUMBA_NUM_THREADS=1
demo: setup
	$(MPIRUN) -n $(NP) $(PY) -m parsph cases/rp2d_L64.yaml --set output.dir=$(DEMO_DIR) --overwrite
	$(PY) -m parsph post $(DEMO_DIR)
	@echo "demo: figures in $(DEMO_DIR)/figures, numbers in $(DEMO_DIR)/summary.json"

test: setup-test
	$(PY) -m pytest -q tests/unit tests/integration tests/validation -m "not slow"
	$(MPIRUN) -n 2 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi -m "not slow"
	$(MPIRUN) -n 3 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi -m "not slow"

check: setup
	.venv/bin/ruff check .

# more ranks than make test: the MPI tests on 4, 8, 13 and 16 oversubscribed ranks
# (the test cases grow to fit the rank count; 3D up to 8 ranks, and on 5), then
# tests/scale: the restart matrix (written on 1, 4, 7 ranks, read on 1, 3, 8, 13)
# and 8 ranks on an empty Numba cache
test-scale: setup
	$(MPIRUN) -n 4 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi
	$(MPIRUN) -n 5 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi/test_contract.py -k 3d
	$(MPIRUN) -n 8 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi
	$(MPIRUN) -n 13 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi
	$(MPIRUN) -n 16 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi
	$(PY) -m pytest -q tests/scale

# the fault-injection suite on real mpirun jobs (docs/validation.md, Reliability):
# the whole job SIGKILLed 5 times at random moments and continued bit for bit, one
# rank SIGKILLed, an exception on one rank, failing checks at step 0 and later on 2
# and 3 ranks, a kill inside a checkpoint write, a full disk during a snapshot; about
# 5 minutes. -s prints the table's rows (FAULT-TABLE); make test runs its short form
# (tests/integration/test_faults_short.py)
test-faults: setup
	$(PY) -m pytest -q -s -p no:cacheprovider tests/faults

test-slow: setup
	$(PY) -m pytest -q tests/validation -m slow
	$(MPIRUN) -n 2 $(PY) -m pytest -q -p no:cacheprovider --with-mpi tests/mpi -m slow

bench: setup
	$(PY) benchmarks/compile_time.py
	$(PY) benchmarks/throughput.py
	$(MPIRUN) -n 2 $(PY) benchmarks/throughput.py --cases 2d_L64,2d_L128,2d_L256,3d_L32
	$(PY) benchmarks/threads.py --case 2d_L128 --steps 60 --rounds 1
	$(PY) benchmarks/plan_check.py
	$(PY) benchmarks/time_to_solution.py --quick --settings default reference weighted

clean:
	rm -rf runs .pytest_cache
