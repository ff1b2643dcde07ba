# Two commands do all the set-up on a fresh machine with Python 3.11, git and make:
#   make run    creates .venv, installs omnibench, runs `omnibench run configs/sunny.yaml`
#   make test   creates .venv with the dev extras, runs the test suite (slow suites with OMNIBENCH_SLOW_TESTS=1)
#   make run-check  proves the run path in a throw-away base-install venv (CI runs it before the tests)
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
PIP := $(BIN)/python -m pip
STAMP_RUN := $(VENV)/.installed-run
STAMP_DEV := $(VENV)/.installed-dev
CONFIG ?= configs/sunny.yaml
PYTEST_ARGS ?=

.PHONY: run run-check test test-all bench bench-stages install dev lint typecheck lock clean

$(BIN)/python:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (set PYTHON=/path/to/python3.11)" >&2; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PIP) install --quiet --upgrade "pip>=24"

$(STAMP_RUN): $(BIN)/python pyproject.toml constraints.txt
	$(PIP) install --quiet -c constraints.txt -e .
	@touch $@

# trackeval is installed without its dependencies: its metadata pulls opencv-python,
# which would overwrite the contrib wheel's cv2 (see README.md, Packaging notes). It is only
# used by the parity tests.
$(STAMP_DEV): $(BIN)/python pyproject.toml constraints.txt
	$(PIP) install --quiet -c constraints.txt -e ".[dev,dask]"
	$(PIP) install --quiet --no-deps -c constraints.txt trackeval pycocotools
	@touch $@ $(STAMP_RUN)

install: $(STAMP_RUN)
dev: $(STAMP_DEV)

run: $(STAMP_RUN)
	$(BIN)/omnibench run $(CONFIG)

# The README's run path, proven on a short clip: a throw-away venv installed exactly as `make run` installs
# (no extras), then `omnibench validate` of the main config and `omnibench run configs/quick.yaml` into a
# temporary run directory and cache. CI runs it before the tests: the dev extras bring packages the base
# install lacks, so a green test suite alone says nothing about `make run`.
run-check:
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (set PYTHON=/path/to/python3.11)" >&2; exit 2; }
	@set -e; tmp=$$(mktemp -d); trap 'rm -rf "$$tmp"' EXIT; \
	$(MAKE) --no-print-directory install VENV="$$tmp/venv"; \
	export OMNIBENCH_CACHE="$$tmp/cache"; \
	"$$tmp/venv/bin/omnibench" validate $(CONFIG); \
	"$$tmp/venv/bin/omnibench" run configs/quick.yaml --run-dir "$$tmp/run"; \
	test -s "$$tmp/run/report.html"; \
	echo "run-check: the base install ran configs/quick.yaml"

# The README's test command. It leaves out the tests marked slow (SIGKILL-and-resume, the gate, the real-clip
# accuracy runs: about 16 of the suite's 24 minutes on 2 cores) unless OMNIBENCH_SLOW_TESTS=1, which .ci/run
# sets, so CI runs every test. `make test-all` runs them all locally.
test: $(STAMP_DEV)
	$(BIN)/python -m pytest $(if $(filter 1,$(OMNIBENCH_SLOW_TESTS)),,-m "not slow") $(PYTEST_ARGS)

test-all: $(STAMP_DEV)
	$(BIN)/python -m pytest $(PYTEST_ARGS)

# Every benchmark; BENCH= picks some (a file or node id under benchmarks/, e.g. BENCH=benchmarks/test_bench_stages.py).
# The terminal summary ends with the lines the benchmarks report, among them each stage's cost per frame and the
# main job's phase split (benchmarks/test_bench_stages.py; `make bench-stages` runs only that one).
BENCH ?= benchmarks
bench: $(STAMP_DEV)
	$(BIN)/python -m pytest $(BENCH) --benchmark-enable --benchmark-only $(PYTEST_ARGS)

bench-stages: $(STAMP_DEV)
	$(BIN)/python -m pytest benchmarks/test_bench_stages.py --benchmark-enable --benchmark-only $(PYTEST_ARGS)

lint: $(STAMP_DEV)
	$(BIN)/ruff check omnibench tests benchmarks

# mypy, strict on the packages of the strict list of pyproject.toml's [tool.mypy] (others: read for their types).
TYPED := omnibench/evaluation omnibench/cli omnibench/paper omnibench/rundir omnibench/gate omnibench/manifest.py \
	omnibench/runner/executors.py
typecheck: $(STAMP_DEV)
	$(BIN)/mypy $(TYPED)

# Regenerate constraints.txt from a fresh resolution (needs network to the package index).
lock:
	rm -rf .venv-lock && $(PYTHON) -m venv .venv-lock
	.venv-lock/bin/pip install --quiet -e ".[dev,dask]" && .venv-lock/bin/pip install --quiet --no-deps trackeval pycocotools
	.venv-lock/bin/pip freeze --exclude-editable | grep -v '^-e' > constraints.txt
	rm -rf .venv-lock

clean:
	rm -rf $(VENV) .pytest_cache .benchmarks .mypy_cache
