# One entry point for people and CI. `make run` and `make test` set everything up first.
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
TRAIN_STAMP := $(VENV)/.installed-train
TASK ?= libero_pro/spatial_swap/0
INIT ?= 0

.PHONY: setup setup-train run snapshot test test-all lint bench eval docs clean

setup: $(STAMP)

$(STAMP): pyproject.toml requirements.lock scripts/setup.sh
	bash scripts/setup.sh
	touch $(STAMP)

## The main set-up plus the training extra (torch, transformers, trl, peft, datasets) and the export extra
## (PyAV, rerun-sdk, pyarrow, pandas): what `make test` needs.
setup-train: $(TRAIN_STAMP)

$(TRAIN_STAMP): $(STAMP)
	WAA_EXTRAS="$${WAA_EXTRAS:-dev,gui},train,export" bash scripts/setup.sh
	touch $(TRAIN_STAMP)

## The main job: one LIBERO-Pro episode, scripted pilot, simulator backends (no API key).
## Prints a line per turn; the trace and report.html go to runs/<task>/init_<N>/.
run: setup
	$(VENV)/bin/waa run $(TASK) --init $(INIT) --pilot scripted

## A scene snapshot: a PNG per camera + the fused point cloud (PLY).
snapshot: setup
	$(VENV)/bin/waa snapshot $(TASK) --init $(INIT) --out runs/snapshot

## Default test suite (what CI runs).
test: setup-train
	$(PY) -m pytest -q

## Every test, including the slow ones (every task's scene is built).
test-all: setup-train
	$(PY) -m pytest -q -m ""

## Style, formatting, security lint (bandit: medium severity and above; each kept finding has a `# nosec` with its reason)
## and the import floors of DESIGN.md (import-linter contracts in pyproject.toml).
lint: setup
	$(VENV)/bin/ruff check waa tests bench
	$(VENV)/bin/ruff format --check waa tests bench
	$(VENV)/bin/bandit -q -r waa -ll
	$(VENV)/bin/lint-imports

## Every benchmark script, one after the other (long: the pilot bench runs 90 episodes).
bench: setup
	for b in world motion canvas grasps tools_traces context eval pilot; do $(PY) bench/$$b.py || exit 1; done

## A small scripted evaluation with its tables, index and chart in runs/eval/.
eval: setup
	$(VENV)/bin/waa eval --suite libero_pro/object_swap --episodes 1 --workers 2 --out runs/eval/object_swap

## The documentation site (docs/, mkdocs.yml) into site/, strictly: a broken link, a missing page or an unknown
## `waa` flag in an example fails it. `make test` builds it too (tests/test_docs.py).
docs: setup
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict

clean:
	rm -rf $(VENV) .waa runs site
