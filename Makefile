# Rendezvous: one target per habit. `make run` and `make test` are all a newcomer needs.
SHELL := /bin/bash
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.setup-stamp
FRONT_STAMP := frontend/dist/.build-stamp
PYTEST_ARGS ?=

.PHONY: setup run test lint bench schemas clean

setup: $(STAMP) $(FRONT_STAMP)

$(STAMP): backend/pyproject.toml backend/constraints.txt
	@command -v $(PY) >/dev/null || { echo "error: $(PY) not found (Python 3.11 is required)" >&2; exit 1; }
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet -c backend/constraints.txt -e 'backend[dev]'
	touch $(STAMP)

$(FRONT_STAMP): $(STAMP) $(shell find frontend -path frontend/node_modules -prune -o -path frontend/dist -prune -o -type f -print 2>/dev/null)
	cd frontend && SCARF_ANALYTICS=false npm ci --no-audit --no-fund --loglevel=error && npm run build
	touch $(FRONT_STAMP)

run: setup
	$(BIN)/rendezvous demo

test: setup
	$(BIN)/python -m pytest $(PYTEST_ARGS)
	cd frontend && npm test

lint: setup
	$(BIN)/ruff check backend tests bench
	$(BIN)/ruff format --check backend tests bench
	$(BIN)/mypy

bench: setup
	@mkdir -p bench/results
	@set -e; for b in bench/bench_*.py; do echo "== $$b"; PYTHONPATH=. $(BIN)/python $$b; done
	@echo "results in bench/results/"

schemas: setup
	$(BIN)/python -m rendezvous.contracts.schemas --write shared/schemas

clean:
	rm -rf $(VENV) frontend/node_modules frontend/dist
