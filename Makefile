# teleop-fmi — the first two targets are the README's first two commands.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
ROBOT  ?= examples/robots/planar2.yaml

.PHONY: demo test test-slow lint bench generate clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

## demo: set up .venv and run the main job on the default robot (the paper's two-link arm):
##       derive and check the model, print its LaTeX, generate its C code and FMUs into generated/
demo: $(STAMP)
	$(BIN)/modelgen derive $(ROBOT)
	@echo
	$(BIN)/modelgen derive $(ROBOT) --latex
	@echo
	$(BIN)/modelgen generate $(ROBOT)

## test: set up .venv and run the default test suite (slow tests excluded)
test: $(STAMP)
	$(BIN)/python -m pytest -q

## test-slow: the long-running tests only
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

lint: $(STAMP)
	$(BIN)/ruff check .

## bench: derivation time and peak memory per example robot
bench: $(STAMP)
	$(BIN)/python bench/derive.py

## generate: C model functions and the plant FMUs (FMI 2 and 3) of ROBOT into generated/<robot>/
generate: $(STAMP)
	$(BIN)/modelgen generate $(ROBOT)

clean:
	rm -rf generated/*/ .pytest_cache .ruff_cache
