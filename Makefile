# The few commands people type. Each first runs the idempotent provisioning
# (scripts/setup.sh): SWI-Prolog >= 9.1.12, .venv, iras and janus-swi, and the dev tools
# (pytest, ruff, import-linter).
VENV   := .venv
PY     := $(VENV)/bin/python
IRAS   := $(VENV)/bin/iras

.PHONY: setup demo test bench lint format

setup:
	@bash scripts/setup.sh

demo: setup
	@$(IRAS) run

# The suite on every core (pytest-xdist): the tests are independent processes' work, each
# worker starts its own Prolog engine; `.venv/bin/python -m pytest` runs it serially.
test: setup
	@$(PY) -m pytest -n auto

bench: setup
	@bash scripts/bench.sh

# ruff (style and errors), the walls of docs/architecture.md (import-linter contracts in
# pyproject.toml's [tool.importlinter]), then mypy against its baseline (mypy-baseline.json,
# which only shrinks). setup installs all three (the dev extra).
lint: setup
	@$(VENV)/bin/ruff check iras tests benchmarks
	@$(VENV)/bin/ruff format --check iras tests benchmarks
	@$(VENV)/bin/lint-imports
	@$(PY) scripts/mypy_baseline.py

format: setup
	@$(VENV)/bin/ruff format iras tests benchmarks
