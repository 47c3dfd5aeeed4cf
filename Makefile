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

.PHONY: lcm-spy all setup build build-test test test-unit test-float test-python test-static test-can test-install test-cross test-reliability test-soak soak demo bench bench-time-optimal fuzz fault-matrix clean

all: build

setup:
	bash tools/setup.sh

# Build directories and their options are CMakePresets.json's (release = build/, test = build-test/,
# float = build-float/, cov = build-cov/); ctest runs every C test through the same presets.
build: setup
	cmake --preset release >/dev/null
	cmake --build --preset release -j $(JOBS)

build-test: setup
	cmake --preset test >/dev/null
	cmake --build --preset test -j $(JOBS)

test-unit: build-test
	ctest --preset test -j $(JOBS)

# lib/ in single precision (CRANE_REAL=float, docs/DEPLOYMENT.md section 3): its unit tests with
# sanitizers; the rest of the tree is double-only.
test-float: setup
	cmake --preset float >/dev/null
	cmake --build --preset float -j $(JOBS)
	ctest --preset float -j $(JOBS)

# Two workers, one test file each at a time (pytest-xdist --dist loadfile: a file's module fixtures,
# such as the 50-digit reference sweeps, are built once, on one worker).
test-python: build
	CRANE_BUILD=$(BUILD) $(PY) -m pytest -q -n $(JOBS) --dist loadfile tests/python

test-install: build
	bash tests/install/test_install.sh $(BUILD)

test-cross: setup
	bash tools/run_cross_tests.sh

# Coverage (lib/, can/ and runtime/ each enforced at 90 % lines / 80 % branches, the vcan tests of
# the SocketCAN port in one VM boot, docs/RELIABILITY.md), gcc -fanalyzer, and the bounded fuzz runs
# of the configuration parser and crane-plan's arguments alongside.
test-reliability: setup
	bash tools/run_fuzz_all.sh bounded > $(ROOT)/build-fuzz-all.log 2>&1 & fz=$$!
	rc=0
	bash tools/coverage.sh | grep -E '^(coverage|part |lib |can |runtime |never called|[0-9]+% tests passed)' || rc=1
	bash tools/analyzer.sh | tail -n 3 || rc=1
	wait $$fz || rc=1
	grep run_fuzz_all $(ROOT)/build-fuzz-all.log
	exit $$rc

test-static: setup
	bash tools/static_checks.sh

test-can: build
	@if [ -x tools/run_can_tests.sh ]; then bash tools/run_can_tests.sh; else echo "no CAN tests"; fi

# Soak (docs/RELIABILITY.md, "Soak"): the real crane-runtime on the memory CAN bus with its plant
# peer, automatic cycles in lock-step, telemetry logged by lcm-logger in a network namespace of its
# own, once under ASan/UBSan/LSan (build-test) and once under valgrind (the plain build).
# test-soak is the bounded run of `make test` (and the checks' own tests, tests/soak/test_soak_checks.py);
# `make soak` the full one (SOAK_CYCLES each).
SOAK_CYCLES ?= 1000
test-soak: build-test build
	CRANE_TBUILD=$(TBUILD) $(PY) -m pytest -q tests/soak
	$(PY) tests/soak/soak.py --sanitizer asan --build $(TBUILD) --cycles 20 --out $(ROOT)/out/soak-bounded/asan
	$(PY) tests/soak/soak.py --sanitizer valgrind --build $(BUILD) --cycles 10 --out $(ROOT)/out/soak-bounded/valgrind

soak: build-test build
	rc=0
	$(PY) tests/soak/soak.py --sanitizer asan --build $(TBUILD) --cycles $(SOAK_CYCLES) --out $(ROOT)/out/soak/asan || rc=1
	$(PY) tests/soak/soak.py --sanitizer valgrind --build $(BUILD) --cycles $(SOAK_CYCLES) --out $(ROOT)/out/soak/valgrind || rc=1
	exit $$rc

test: test-unit test-float test-python test-install test-static test-cross test-reliability test-can test-soak
	@echo "make test: all suites passed"

# The demo's closed-loop step and bench-control run through the scenario runner (crane-scenario,
# cranebench.scenario; bench/scenarios/ holds example scenario files).
demo: build
	$(VENV)/bin/crane-demo --build $(BUILD) --out out/demo

bench: build
	$(PY) bench/bench_planner.py --build $(BUILD)

# Control methods x plant cases, closed loop over vcan (docs/BENCHMARKS.md)
bench-control: build
	$(VENV)/bin/crane-bench-control --build $(BUILD) --out out/bench_control

# Cycle time vs the time-optimal bound by direct collocation (docs/BENCHMARKS.md). CasADi is a
# bench-only dependency: installed here from tools/requirements-bench.txt, once per change of it.
bench-time-optimal: build
	want=$$(sha256sum tools/requirements-bench.txt | cut -d' ' -f1)
	if [ "$$(cat $(VENV)/.requirements-bench.sha256 2>/dev/null)" != "$$want" ]; then
	  $(PY) -m pip install -q -r tools/requirements-bench.txt
	  echo "$$want" > $(VENV)/.requirements-bench.sha256
	fi
	$(PY) bench/time_optimal.py --build $(BUILD) --out out/bench_time_optimal

# Fault-injection matrix (issue 7): host rows + one vcan boot, rewrites its table in docs/RELIABILITY.md
fault-matrix: build
	$(PY) -m cranebench.fault_matrix --build $(BUILD)

fuzz: setup
	rc=0; bash tools/run_fuzz.sh long & p1=$$!; bash tools/run_fuzz_all.sh long & p2=$$!
	wait $$p1 || rc=1; wait $$p2 || rc=1; exit $$rc

# Replay a demo telemetry log into lcm-spy (tools/lcm_spy.sh; installs the JDK on demand, only here).
# LOG=FILE picks the log (default: the newest out/demo/closed_loop/*.lcmlog); LCM_SPY_SCREENSHOT=FILE.png runs
# it under Xvfb and saves a screenshot instead of opening a window.
lcm-spy: setup
	bash tools/lcm_spy.sh $(LOG)

clean:
	rm -rf $(BUILD) $(TBUILD) $(ROOT)/build-float out build-cov build-analyzer build-fuzz-all build-fuzz build-cross-* build-baremetal build-baremetal-m4f build-baremetal-m4d
