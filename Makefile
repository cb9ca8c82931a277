# The two promises of the README: `make demo` and `make test` work on a fresh clone.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test test-fast test-without-data venv clean bench bench-replan mutate fuzz soak bench-threads test-movingai bench-any-angle bench-runner viewer-screenshot bench-hybrid

# Rebuild the environment whenever the project's own dependency list changes.
$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

demo: $(STAMP)
	$(BIN)/gridnav paper --out paper-output

test: $(STAMP)
	$(BIN)/python -m pytest -q
	NUMBA_DISABLE_JIT=1 $(BIN)/python -m pytest -q -m kernel -p no:cacheprovider tests/test_numba_engine.py tests/test_conformance.py tests/test_fields.py tests/test_several_ends.py tests/test_jps.py tests/test_replanning.py tests/test_any_angle.py tests/test_clearance.py tests/test_curves.py tests/test_footprint.py

# Peers of the benchmark (bench extra); run by hand, results in bench/results/.
bench: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python bench/engine.py
	$(BIN)/python bench/peers.py
	$(BIN)/python bench/fields.py
	$(BIN)/python bench/replan.py
	cd bench/js && npm ci --silent
	$(BIN)/python bench/jps.py

# The compiled A*, Dijkstra, bidirectional A*, JPS and JPS+ on every one of the 22,294 Moving AI
# scenarios (make test checks every 10th of each file and its longest); about 15 minutes.
test-movingai: $(STAMP)
	GRIDNAV_MOVINGAI=all $(BIN)/python -m pytest -q tests/test_numba_movingai.py tests/test_bidirectional.py tests/test_jps_movingai.py -k published

# Replanning on a changing map alone (about 2 minutes); results in bench/results/replan.*.
bench-replan: $(STAMP)
	$(BIN)/python bench/replan.py

# Mutation testing of the core modules (mutate extra; cosmic-ray, kernels interpreted); run by hand,
# not in CI; results in mutation/results/. MUTATE_ARGS="--sample 0.25" runs a seeded quarter.
mutate: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[mutate]'
	$(BIN)/python mutation/mutate.py $(MUTATE_ARGS)

# The README's picture of the viewer, taken by its browser test (needs chromium and chromium-driver).
viewer-screenshot: $(STAMP)
	GRIDNAV_VIEWER_SCREENSHOT=docs/images/viewer.png $(BIN)/python -m pytest -q tests/test_viewer_browser.py -k click_start

# The loader fuzz tests with many more mutated files (about 20 minutes on 2 cores); not in CI.
fuzz: $(STAMP)
	GRIDNAV_FUZZ_EXAMPLES=3000 $(BIN)/python -m pytest -q -p no:cacheprovider tests/test_fuzz_loaders.py

# Threads: 2 threads against 1 on one Planner, and 10^6 queries from 2 threads (RSS, every path checked).
bench-threads: $(STAMP)
	$(BIN)/python bench/threads.py

soak: $(STAMP)
	$(BIN)/python bench/soak.py

# The benchmark runner on the whole Moving AI dev set (executors, overhead) and a sample report;
# run by hand, results in bench/results/.
DATA ?= $(or $(GRIDNAV_DATA),../shared/data)
bench-runner: $(STAMP)
	$(BIN)/python bench/runner.py --data $(DATA)/movingai
	rm -f bench/results/sample-runs.jsonl
	$(BIN)/gridnav bench $(DATA)/movingai --algorithm astar,dijkstra,greedy --sample 20 --seed 1 \
		--out bench/results/sample-runs.jsonl > bench/results/sample-summary.txt
	$(BIN)/gridnav bench-report bench/results/sample-runs.jsonl --out bench/results/sample-report

test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow"

# A fresh clone's first run: the fast part of the suite with the oracle data nowhere (an empty folder),
# so a test that reads ../shared/data without the skipping helper (tests/conftest.py) fails here.
test-without-data: $(STAMP)
	empty=$$(mktemp -d) && trap 'rm -rf "$$empty"' EXIT && \
		env -u GRIDNAV_REQUIRE_DATA GRIDNAV_DATA="$$empty" $(BIN)/python -m pytest -q -m "not slow" -p no:cacheprovider

# Also the compiled kernels numba cached beside the sources (stale after editing a module they import).
clean:
	rm -rf $(VENV) demo-output paper-output .pytest_cache
	find src -name __pycache__ -type d -prune -exec rm -rf {} +

# Any-angle paths against the exact optimum (run by hand, results in bench/results/).
bench-any-angle: $(STAMP)
	$(BIN)/python bench/any_angle.py

# Hybrid A* against pathplanning's C++ hybrid_astar on the ROS and Moving AI maps, every path checked by
# tests/pose_oracle.py (run by hand; results in bench/results/hybrid_astar.*). HYBRID_ARGS="--backend python".
bench-hybrid: $(STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python bench/hybrid_astar.py $(HYBRID_ARGS)
