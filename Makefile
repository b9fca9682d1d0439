# floorsight — the two commands of the README:
#   make demo   set up .venv and run `floorsight demo` (writes into out/)
#   make test   set up .venv with the dev tools and run ruff, mypy and the whole test suite
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
export MUJOCO_GL ?= egl

.PHONY: demo test lint typecheck unit docs bench system-deps system-deps-ros clean

$(VENV)/.run: pyproject.toml | system-deps
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e .
	touch $@

$(VENV)/.dev: pyproject.toml | system-deps-ros
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e '.[dev]'
	touch $@ $(VENV)/.run

system-deps:
	@bash scripts/system-deps.sh

system-deps-ros:
	@bash scripts/system-deps.sh ros

demo: $(VENV)/.run
	$(BIN)/floorsight demo

lint: $(VENV)/.dev
	$(BIN)/ruff check src tests benchmarks scripts examples conftest.py
	$(BIN)/lint-imports --no-cache

typecheck: $(VENV)/.dev
	$(BIN)/mypy

# The fast lane for the edit-test loop: everything but the closed-loop and ROS runs and the
# slow repetitions.
unit: $(VENV)/.dev
	$(BIN)/pytest -q -m "not integration and not slow"

# Everything CI runs: lint (ruff + the layer contract), mypy, every test.
test: lint typecheck
	$(BIN)/pytest -q

docs: $(VENV)/.dev
	$(BIN)/python scripts/make_docs_images.py

bench: $(VENV)/.dev
	$(BIN)/python benchmarks/sim.py
	$(BIN)/python benchmarks/garbage.py
	$(BIN)/python benchmarks/startup.py
	$(BIN)/python benchmarks/process.py
	$(BIN)/python benchmarks/ros2.py
	$(BIN)/python benchmarks/course_camera.py

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
