# Two commands do all set-up: `make run` and `make test`.
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
FRONTEND_BUILD := frontend/dist/index.html
FRONTEND_SOURCES := $(shell find frontend/src -type f 2>/dev/null) frontend/index.html \
	frontend/questionnaire.html frontend/vite.config.ts frontend/tsconfig.json frontend/package.json

.PHONY: run test lint types pytest setup frontend browser postgres clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# torch first, pinned to the CPU build, so that nothing pulls a CUDA build of torch.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet torch==2.13.0
	$(BIN)/pip install --quiet -e '.[dev]'
	touch $(STAMP)

setup: $(STAMP)

frontend/node_modules/.package-lock.json: frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund --loglevel=error

$(FRONTEND_BUILD): frontend/node_modules/.package-lock.json $(FRONTEND_SOURCES)
	cd frontend && npm run --silent build

frontend: $(FRONTEND_BUILD)

# The browser tests drive Debian's Chromium; install it when the machine lacks it.
browser:
	@command -v chromium >/dev/null || (apt-get update -qq && apt-get install -y -qq chromium)

# The storage and API tests also run on PostgreSQL: without DEMOSHAPE_TEST_POSTGRES_URL they
# start a throwaway cluster with Debian's server programs; install them when they are missing.
postgres:
	@ls /usr/lib/postgresql/*/bin/initdb >/dev/null 2>&1 || \
		(apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq postgresql)

run: setup frontend
	@echo "demoshape: demo without a robot, in a second terminal:"
	@echo "  DEMOSHAPE_API_TOKEN=\$$($(BIN)/demoshape token create demo) $(BIN)/demoshape simulate-study --server http://127.0.0.1:8000 --participants 17 --seed 0"
	$(BIN)/demoshape serve

# Ruff (style, complexity at most 15), the layers (import-linter, contracts in pyproject.toml)
# and the size rules (tests/house/sizes.py: files <= 400 lines, functions <= 60).
lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/lint-imports --no-cache
	$(BIN)/python tests/house/sizes.py backend

types: setup
	$(BIN)/mypy

pytest: setup frontend browser postgres
	$(BIN)/pytest -n 2

test: lint types pytest

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache frontend/node_modules frontend/dist
