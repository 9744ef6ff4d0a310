# Two commands on a fresh machine: `make demo` and `make test`. Both create .venv if missing.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test test-slow bench kernel clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[all]'
	$(BIN)/python -m compileall -q src > /dev/null
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/flexdyn run examples/book_arm.yaml --out out/demo

test: $(STAMP)
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -n 2 --durations=20

test-slow: $(STAMP)
	MPLBACKEND=Agg OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -q -n 2 -m slow

bench: $(STAMP)
	OPENBLAS_NUM_THREADS=1 $(BIN)/python bench/run_all.py

# compile the opt-in count kernel once (about 3 CPU minutes; cached on disk), then use it
# with FLEXDYN_KERNEL=numba (or auto)
kernel: $(STAMP)
	@echo "compiling the count kernel (about 3 CPU minutes, once) ..."
	FLEXDYN_KERNEL=numba $(BIN)/python -c "from flexdyn.model import Beam, Chain; \
	from flexdyn.analysis.frequencies import natural_frequencies as nf; \
	r = nf(Chain([Beam(length=0.5, EI=1.0, mass_per_length=1.0)] * 2, left='pinned', right='free'), count=2); \
	print('kernel ready:', r.omega)"

clean:
	rm -rf $(VENV) out build src/*.egg-info .pytest_cache
