# Set-up and checks. `make demo` and `make test` build .venv themselves from requirements.txt
# (and tf2 and launch from ../shared/vendor where the OS has none: tools/build_ros_sources.py).
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
WORLD ?= worlds/demo.yaml
PYTEST_ARGS ?=

.PHONY: venv test test-fast test-os lint format demo bags bench tune paper clean

venv: $(STAMP)

# Bytecode is compiled at install (pip's default), not left to the first import: where
# PYTHONDONTWRITEBYTECODE is set (it is on the development machine) nothing compiled at an
# import is kept, and every node would compile numpy, scipy and numba again: 5 s per start.
# pronav_bench (benchmarks, pages, `pronav run`, `demo`, `bench`) is a distribution of its own,
# installed editable beside pronav_ros: the robot's colcon install (setup.py) leaves it out.
ROS_SOURCES := requirements-build.txt tools/build_ros_sources.py $(wildcard ../shared/vendor/*.tar.gz)
$(STAMP): requirements.txt setup.py setup.cfg package.xml pronav_bench/pyproject.toml $(ROS_SOURCES)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python tools/build_ros_sources.py $(VENV)
	$(BIN)/pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e . -e pronav_bench
	touch $(STAMP)

lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

format: venv
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

# The ROS-free tests on every core; then the DDS tests, DDS_TEST_WORKERS at a time (each on a
# ROS_DOMAIN_ID of its own, a test file per worker so that its module fixtures are built once:
# most of a DDS test is waiting for nodes and messages, 0.9 cores on average run alone); last,
# one at a time, those whose bounds are on the wall clock (marker wall_clock), which another
# test's processes would otherwise share the cores with.
# Each run lists its 15 slowest tests: where the suite's time goes, on the machine that ran it.
TEST_WORKERS ?= auto
DDS_TEST_WORKERS ?= 2
test: lint
	$(BIN)/python -m pytest test/unit -n $(TEST_WORKERS) --dist worksteal --durations=15 $(PYTEST_ARGS)
	$(BIN)/python -m pytest test/ros -m "not wall_clock" -n $(DDS_TEST_WORKERS) --dist loadfile --durations=15 $(PYTEST_ARGS)
	$(BIN)/python -m pytest test/ros -m wall_clock --durations=15 $(PYTEST_ARGS)

# The edit-test loop: the ROS-free tests only (test/unit), no DDS, no lint.
test-fast: venv
	$(BIN)/python -m pytest test/unit -n $(TEST_WORKERS) -q $(PYTEST_ARGS)

# The ROS-free tests with Ubuntu 24.04's numpy, scipy, numba, matplotlib and PyYAML in a second
# environment (requirements-os.txt), numba's cache in it: beside the sources, the two numba
# versions would replace each other's cache at every switch.
VENV_OS := .venv-os
OS_STAMP := $(VENV_OS)/.installed
$(OS_STAMP): requirements-os.txt setup.py setup.cfg package.xml pronav_bench/pyproject.toml $(ROS_SOURCES)
	test -x $(VENV_OS)/bin/python || $(PYTHON) -m venv $(VENV_OS)
	$(VENV_OS)/bin/pip install --quiet --disable-pip-version-check -r requirements-os.txt
	$(VENV_OS)/bin/python tools/build_ros_sources.py $(VENV_OS) --requirements requirements-os.txt
	$(VENV_OS)/bin/pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e . -e pronav_bench
	touch $(OS_STAMP)

test-os: $(OS_STAMP)
	NUMBA_CACHE_DIR=$(CURDIR)/$(VENV_OS)/numba-cache $(VENV_OS)/bin/python -m pytest test/unit \
		-n $(TEST_WORKERS) --dist worksteal --durations=15 $(PYTEST_ARGS)

demo: venv
	$(BIN)/pronav demo $(WORLD)

# Reference bags (bags/reference/, docs/bags.md names each): ROS-free closed-loop runs of shipped worlds, each
# checked to replay exactly; together they exercise every mechanism of the navigator (the test
# test/unit/test_tunables_pinned.py says which tunable each pins). An entry is WORLD or
# WORLD:CONTROLLER (bag WORLD-MODE). Regenerate after an intended change of the controller.
REFERENCE_RUNS ?= demo fig11_rectangle corridor turn_back turn_back:pronav-paper crossing moving_goal
bags: venv
	rm -rf bags/reference
	mkdir -p bags/reference
	for run in $(REFERENCE_RUNS); do \
		world=$${run%%:*}; controller=$${run#*:}; name=$$world; \
		if [ "$$controller" = "$$run" ]; then controller=pronav; \
		else name=$$world-$${controller#pronav-}; fi; \
		$(BIN)/pronav run worlds/$$world.yaml --controller $$controller \
			--bag bags/reference/$$name || exit 1; \
		$(BIN)/pronav replay --exact bags/reference/$$name || exit 1; \
	done
	du -sh bags/reference

# docs/benchmarks.md and its plots (docs/bench/): the paper, random, BARN, DynaBARN, BARN on a
# real robot, fleet and crowd suites with every controller, the paper and BARN with goal
# headings and the robot presets' suite with the navigator, then the performance figures (the
# time each took is on docs/benchmarks.md).
BENCH_DIR := docs/bench
bench: venv
	mkdir -p $(BENCH_DIR)
	for suite in paper random barn dynabarn barn-real fleet crowd-tune crowd; do \
		$(BIN)/pronav bench --suite $$suite --json $(BENCH_DIR)/$$suite.json \
			--out $(BENCH_DIR) || exit 1; \
	done
	for suite in paper-heading barn-heading robots; do \
		$(BIN)/pronav bench --suite $$suite --controller pronav --json $(BENCH_DIR)/$$suite.json \
			--out $(BENCH_DIR) || exit 1; \
	done
	$(BIN)/pronav bench --perf --json $(BENCH_DIR)/perf.json
	$(BIN)/python -m pronav_bench.docs $(BENCH_DIR) docs/benchmarks.md

# The baselines' sweeps on a random suite of seed 100 (docs/bench/tuning_*.json, shown on the
# benchmarks page); their winners are the baselines' defaults.
tune: venv
	mkdir -p $(BENCH_DIR)
	for controller in dwa potential-field; do \
		$(BIN)/python -m pronav_bench.tuning --controller $$controller \
			--json $(BENCH_DIR)/tuning_$$controller.json || exit 1; \
	done

# docs/paper.md and its figures (docs/paper/): the paper's equations, Tables 1 and 2 and Figs. 7
# to 15 recomputed from the closed form, an integration of the law and closed-loop runs; about a
# minute. test/unit/test_paper_page.py fails when the committed page is out of date.
paper: venv
	$(BIN)/python -m pronav_bench.paper docs/paper.md docs/paper/

clean:
	rm -rf $(VENV) $(VENV_OS) build install log .mypy_cache .ruff_cache .pytest_cache
