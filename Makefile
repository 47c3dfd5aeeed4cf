# Front end for the two commands and the developer targets.
#   make demo   set up the machine, build, run the main job (writes out/demo/)
#   make test   set up the machine, build with sanitizers, run every test and static check
SHELL := /bin/bash
.ONESHELL:
.SHELLFLAGS := -euo pipefail -c
ROOT   := $(CURDIR)
VENV   := $(ROOT)/.venv
PY     := $(VENV)/bin/python
BUILD  := $(ROOT)/build
TBUILD := $(ROOT)/build-test
JOBS   ?= $(shell nproc)
export PATH := $(VENV)/bin:$(PATH)

.PHONY: all setup build build-test test test-unit test-python test-static test-can test-install test-cross test-reliability demo bench fuzz fault-matrix clean

all: build

setup:
	bash tools/setup.sh

build: setup
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DCRANE_PYTHON=$(PY) >/dev/null
	cmake --build $(BUILD) -j $(JOBS)

build-test: setup
	cmake -S . -B $(TBUILD) -DCMAKE_BUILD_TYPE=Debug -DCRANE_SANITIZE=ON -DCRANE_PYTHON=$(PY) >/dev/null
	cmake --build $(TBUILD) -j $(JOBS)

test-unit: build-test
	ctest --test-dir $(TBUILD) --output-on-failure -j $(JOBS)

test-python: build
	CRANE_BUILD=$(BUILD) $(PY) -m pytest -q tests/python

test-install: build
	bash tests/install/test_install.sh $(BUILD)

test-cross: setup
	bash tools/run_cross_tests.sh

# Coverage (lib/ enforced at 90 % lines / 80 % branches; can/ and runtime/ measured and reported
# until their tests reach it, docs/RELIABILITY.md), gcc -fanalyzer, and the bounded fuzz runs of
# the configuration parser and crane-plan's arguments alongside.
test-reliability: setup
	bash tools/run_fuzz_all.sh bounded > $(ROOT)/build-fuzz-all.log 2>&1 & fz=$$!
	rc=0
	CRANE_COV_ENFORCE=lib bash tools/coverage.sh | tail -n 12 || rc=1
	bash tools/analyzer.sh | tail -n 3 || rc=1
	wait $$fz || rc=1
	grep run_fuzz_all $(ROOT)/build-fuzz-all.log
	exit $$rc

test-static: setup
	bash tools/static_checks.sh

test-can: build
	@if [ -x tools/run_can_tests.sh ]; then bash tools/run_can_tests.sh; else echo "no CAN tests"; fi

test: test-unit test-python test-install test-static test-cross test-reliability test-can
	@echo "make test: all suites passed"

demo: build
	$(PY) tools/demo.py --build $(BUILD) --out out/demo

bench: build
	$(PY) bench/bench_planner.py --build $(BUILD)

# Control methods x plant cases, closed loop over vcan (docs/BENCHMARKS.md)
bench-control: build
	$(PY) bench/bench_control.py --build $(BUILD) --out out/bench_control

# Fault-injection matrix (issue 7): host rows + one vcan boot, rewrites its table in docs/RELIABILITY.md
fault-matrix: build
	$(PY) tools/fault_matrix.py --build $(BUILD)

fuzz: setup
	rc=0; bash tools/run_fuzz.sh long & p1=$$!; bash tools/run_fuzz_all.sh long & p2=$$!
	wait $$p1 || rc=1; wait $$p2 || rc=1; exit $$rc

clean:
	rm -rf $(BUILD) $(TBUILD) out build-cov build-analyzer build-fuzz-all build-fuzz build-cross-* build-baremetal
