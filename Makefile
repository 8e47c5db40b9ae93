# The few commands people type. Each first runs the idempotent provisioning
# (scripts/setup.sh): SWI-Prolog >= 9.1.12, .venv, iras and janus-swi.
VENV   := .venv
PY     := $(VENV)/bin/python
IRAS   := $(VENV)/bin/iras

.PHONY: setup demo test bench lint format

setup:
	@bash scripts/setup.sh

demo: setup
	@$(IRAS) run

test: setup
	@$(PY) -m pytest

bench: setup
	@bash scripts/bench.sh

lint: setup
	@$(VENV)/bin/ruff check iras tests benchmarks
	@$(VENV)/bin/ruff format --check iras tests benchmarks

format: setup
	@$(VENV)/bin/ruff format iras tests benchmarks
