# Two commands on a fresh machine (Python 3.10+ with pip and venv):
#   make demo   set up .venv, solve every spec in problems/, write results/ (+ summary.md)
#   make test   set up .venv, run the whole test suite
# Not part of CI (slow): make mutation [MUTATION_ARGS='--sample 40 -m optitraj/verify.py']
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test setup clean mutation

MUTATION_ARGS ?= --sample 40

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/optitraj solve problems -o results
	$(BIN)/optitraj bench benchmarks/suite.yaml -o results/bench --quick
	@echo "optitraj is installed in $(BIN)/, not on PATH: run $(BIN)/optitraj, or first: source $(BIN)/activate"

# Why on several workers: a fresh clone compiles numba's kernels (~3 min of CPU) and the suite
# then needs ~6 min of CPU; tests/_precompile.py splits the compiling between the workers
test: $(STAMP)
	$(BIN)/python -m pytest tests -n auto --maxprocesses 4 --dist loadfile

# the benchmark suite, and docs/benchmarks.md regenerated from it (make bench BENCH_ARGS=--quick)
bench: $(STAMP)
	$(BIN)/optitraj bench benchmarks/suite.yaml -o results/bench --overwrite --doc docs/benchmarks.md $(BENCH_ARGS)

mutation: $(STAMP)
	$(BIN)/python scripts/mutation.py $(MUTATION_ARGS)

clean:
	rm -rf $(VENV) results
