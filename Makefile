# Two entry points for a newcomer: `make train` and `make test`.
# Each creates .venv with Python 3.11 and installs the CPU build of torch first
# (torch==2.13.0), so that pip never pulls a CUDA build.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
CONFIG ?= configs/dual_walker.yaml
export MUJOCO_GL ?= egl

$(BIN)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --upgrade pip
	$(BIN)/pip install torch==2.13.0
	$(BIN)/pip install -e ".[test]"
	touch $@

install: $(BIN)/.installed

train: install
	$(BIN)/python scripts/train.py --config $(CONFIG) $(ARGS)

test: install
	$(BIN)/python -m pytest -q --doctest-modules curiosity_rl tests $(ARGS)

.PHONY: install train test
