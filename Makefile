# cgs: every target runs `setup` first when the virtual environment is missing or stale.
SHELL := /bin/bash
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
DEMO_DIR ?= runs/demo
# Table II / III sweeps (override on the command line, e.g. make table2 SAMPLERS=antipodal,oracle).
SAMPLERS ?= vcgs,graspnet,graspnet_tai,antipodal,antipodal_free,oracle
BUDGETS ?= 100,500,5000,10000
MODES ?= constrained,unconstrained
TABLE3_SAMPLERS ?= vcgs,graspnet,graspnet_tai,antipodal
TABLE3_COMPARE ?= vcgs+snap+refine5+rerank graspnet+snap+refine5+rerank
TABLE3_ARGS ?=
# glibc's default allocator makes large torch batches 2-4x slower on small CPUs (page faults).
export MALLOC_MMAP_MAX_ = 0
export MALLOC_TRIM_THRESHOLD_ = 100000000000
# Rendering without a display; MuJoCo falls back cleanly where EGL is missing.
export MUJOCO_GL ?= egl
export WANDB_MODE ?= offline

.DEFAULT_GOAL := help
.PHONY: help setup test test-full lint format demo bench-sim bench-latency pretrained reranker table2 table3 clean

help: ## Show this list of targets
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  \033[36m%-11s\033[0m %s\n", $$1, $$2}'

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev]'
	@touch $@

setup: $(VENV)/.installed ## Create .venv and install cgs with its dev extras (about 1-2 min)

test: setup ## Fast test suite (skips tests marked slow)
	$(PY) -m pytest -q

test-full: setup ## Every test, slow ones included
	$(PY) -m pytest -q -m "slow or not slow"

lint: setup ## ruff check + format check, mypy on geometry and data
	$(VENV)/bin/ruff check src tests experiments
	$(VENV)/bin/ruff format --check src tests experiments
	$(VENV)/bin/mypy src/cgs/geometry src/cgs/data

format: setup ## Apply ruff fixes and formatting
	$(VENV)/bin/ruff check --fix src tests experiments
	$(VENV)/bin/ruff format src tests experiments

demo: setup ## End to end: the shipped vcgs, graspnet and antipodal on held-out built-in objects, a table and a picture
	rm -rf $(DEMO_DIR)
	$(PY) -m cgs.benchmark -m benchmark=demo benchmark_set=demo sampler=vcgs,graspnet,antipodal \
		mode=constrained budget=100 hydra.sweep.dir=$(DEMO_DIR)
	$(PY) -m cgs.report $(DEMO_DIR) --picture $(DEMO_DIR)/demo.png

bench-sim: setup ## Shake-test throughput (grasps/s) on a primitive and on the ACRONYM mug
	$(PY) -m cgs.simbench

bench-latency: setup ## Sampling + scoring time of 100-10000 grasps, paper vs one-pass network (table + JSON)
	$(PY) experiments/models/bench_latency.py

pretrained: setup ## Rebuild the shipped models from nothing, data included (about 4 h on 2 cores; resumable)
	$(PY) experiments/training/pretrained.py
	$(PY) experiments/training/heldout.py

reranker: setup ## Refit the shipped re-ranker on the tuning pools (shake-tests every kept grasp: about 1 h on 2 cores; resumable)
	$(PY) experiments/grasp_quality/pool.py experiments/grasp_quality/pool_tune --set tune --areas 160
	$(PY) experiments/grasp_quality/pool.py experiments/grasp_quality/pool_tune_cam --set tune --areas 240 --viewpoint
	$(PY) experiments/grasp_quality/reranker.py experiments/grasp_quality/pool_tune \
		experiments/grasp_quality/pool_tune_cam --out src/cgs/pretrained/reranker.json \
		--card src/cgs/pretrained/reranker.md --json experiments/grasp_quality/reranker.json \
		> experiments/grasp_quality/reranker.txt
	cat experiments/grasp_quality/reranker.txt

table2: setup ## Table II on the default held-out set: SAMPLERS x MODES x BUDGETS, table.md/csv/png
	$(PY) -m cgs.benchmark -m sampler=$(SAMPLERS) mode=$(MODES) budget=$(BUDGETS) \
		hydra.sweep.dir=experiments/table2/runs progress=false
	$(PY) -m cgs.report experiments/table2/runs --out experiments/table2

table3: setup ## Table III (real-robot protocol) in simulation + one-sided Wilcoxon TABLE3_COMPARE
	$(PY) -m cgs.benchmark -m benchmark=table3 sampler=$(TABLE3_SAMPLERS) mode=constrained \
		hydra.sweep.dir=experiments/table3/runs progress=false $(TABLE3_ARGS)
	$(PY) -m cgs.report experiments/table3/runs --out experiments/table3 --compare $(TABLE3_COMPARE)

clean: ## Remove caches, build outputs and run folders (keeps .venv)
	rm -rf build dist src/*.egg-info .pytest_cache .ruff_cache .mypy_cache outputs multirun runs
	find . -name __pycache__ -type d -prune -not -path './.venv/*' -exec rm -rf {} +
