# teleop-fmi — the first two targets are the README's first two commands.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
ROBOT  ?= examples/robots/planar2.yaml
TELEOP := generated/teleop
COSIM  := generated/cosim
WORKERS ?= auto
CONTROLLER ?= slotine_li
TARGET ?= host
PRECISION ?= $(if $(filter cortex-m4f,$(TARGET)),single,double)
EXPORT_LIB := $(if $(filter teleop_%,$(CONTROLLER)),,$(basename $(notdir $(ROBOT)))_)$(CONTROLLER)
EXPORT := generated/export/$(EXPORT_LIB)-$(TARGET)-$(PRECISION)

.PHONY: demo test test-slow mutants sweep lint bench bench-export generate teleop-fmus cosim check check-fmus export dist clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	@touch $(STAMP)

## demo: set up .venv and run the main job on the default robot (the paper's two-link arm):
##       derive and check the model, print its LaTeX, generate its C code and FMUs into generated/;
##       then build the teleoperator FMUs and co-simulate the default teleoperation scenario
##       (examples/systems/teleop_a_adaptive.yaml) into generated/cosim/ (report.md, CSV, npz, PNG)
demo: $(STAMP)
	$(BIN)/modelgen derive $(ROBOT)
	@echo
	$(BIN)/modelgen derive $(ROBOT) --latex
	@echo
	$(BIN)/modelgen generate $(ROBOT)
	@echo
	$(BIN)/modelgen generate-teleop --fmi 2 --out $(TELEOP)
	@echo
	$(BIN)/cosim report --only teleop_a_adaptive --out $(COSIM)

## test: set up .venv and run the default test suite (slow tests excluded) on every core
test: $(STAMP)
	$(BIN)/python -m pytest -q -n $(WORKERS)

## test-slow: the long-running tests only
test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -n $(WORKERS) -m slow

## sweep: example sweeps (1) scenario (d) with wave variables over delay and wave impedance, and (3) direct force
##        reflection over delay and force gain with the analytic delay margin (examples/sweeps/)
sweep: teleop-fmus $(STAMP)
	$(BIN)/cosim sweep examples/sweeps/wave_delay.yaml
	$(BIN)/cosim sweep examples/sweeps/force_reflection_delay.yaml

## mutants: mutation testing of the C templates (a sample of 12 mutants per template; tools/mutants.py)
mutants: $(STAMP)
	$(BIN)/python tools/mutants.py --limit 12

lint: $(STAMP)
	$(BIN)/ruff check .

## bench: every benchmark of bench/ (derivation time vs DOF up to 20, generated C vs Pinocchio, the master vs a
##        plain fmpy loop, sweep runs per second on 1 and 2 workers) as one Markdown table with the machine's
##        details: generated/bench.md (bench/suite.py; about 10 minutes, the Pinocchio harness's first build 3 more)
bench: teleop-fmus $(STAMP)
	$(BIN)/modelgen generate examples/robots/planar2.yaml --quiet
	$(BIN)/python bench/suite.py --out generated/bench.md

## generate: C model functions and the plant FMUs (FMI 2 and 3) of ROBOT into generated/<robot>/
generate: $(STAMP)
	$(BIN)/modelgen generate $(ROBOT)

## teleop-fmus: the 1-DOF teleoperator component FMUs (FMI 2) into generated/teleop/fmi2/
teleop-fmus: $(STAMP)
	$(BIN)/modelgen generate-teleop --fmi 2 --out $(TELEOP)

## cosim: build the teleoperator FMUs and the two-link arm's FMUs, run every scenario of
##        examples/systems/ and write generated/cosim/report.md with results and plots
cosim: teleop-fmus $(STAMP)
	$(BIN)/modelgen generate examples/robots/planar2.yaml --quiet
	$(BIN)/cosim report --systems examples/systems --out $(COSIM)

## check-fmus: the FMUs `cosim check` co-simulates: the teleoperator FMUs and those of the robots it uses
##             (rebuilt when a robot file, a template or modelgen changed)
CHECK_ROBOTS := planar2 planar2_motors planar2_sine rotor1 puma560_motors
MODELGEN_SOURCES := $(shell find modelgen templates -type f \( -name '*.py' -o -name '*.j2' -o -name '*.c' -o -name '*.h' -o -name '*.ld' \))
generated/%/manifest.json: examples/robots/%.yaml $(MODELGEN_SOURCES) $(STAMP)
	$(BIN)/modelgen generate $< --quiet
generated/teleop/manifest.json: $(MODELGEN_SOURCES) $(STAMP)
	$(BIN)/modelgen generate-teleop --fmi 2 --out $(TELEOP) --quiet
check-fmus: generated/teleop/manifest.json $(foreach r,$(CHECK_ROBOTS),generated/$(r)/manifest.json)

## check: every verification check (`cosim check`): co-simulations judged by linear theory and the paper's
##        claims, one line each; generated/check/check.md with the figures; exit 1 if one fails
check: check-fmus $(STAMP)
	$(BIN)/cosim check --out generated/check

## export: CONTROLLER (default slotine_li; of ROBOT unless a teleop_* law) as standalone C code for TARGET
##         (host, aarch64-linux or cortex-m4f) and PRECISION (double, single) into generated/export/,
##         then build it and run its test program there (natively, under qemu-aarch64, on QEMU's M4 board)
export: $(STAMP)
	$(BIN)/modelgen export $(CONTROLLER) $(if $(filter teleop_%,$(CONTROLLER)),,--robot $(ROBOT)) \
		--target $(TARGET) --precision $(PRECISION) --out $(EXPORT)
	$(MAKE) -C $(EXPORT) test

## bench-export: every controller on every target: code size, RAM, stack, ns per step, worst deviation
bench-export: $(STAMP)
	$(BIN)/python bench/export.py

## dist: the wheel and the sdist into dist/
dist: $(STAMP)
	$(BIN)/python -m build --outdir dist .

clean:
	rm -rf generated/*/ dist/ .pytest_cache .ruff_cache
