# libcompass-gen: design -> generate -> build -> report
#   make          main job (venv, then compassgen build)
#   make test     THE test command (tools + venv + whole pytest suite)
SHELL := /bin/bash
.DEFAULT_GOAL := all

PYTHON3 ?= python3
VENV    := .venv
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.installed

.PHONY: all test venv tools check-generated clean

all: venv
	$(PY) -m compassgen.cli build

# The suite runs on every core (pytest-xdist; at most 4 workers: each builds its own
# cache of variant libraries), a test file per worker at a time.
TEST_WORKERS ?= $(shell n=$$(nproc 2>/dev/null || echo 1); [ "$$n" -gt 4 ] && n=4; echo $$n)

test: tools venv
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

venv: $(STAMP)

# Re-runs only when pyproject.toml changes (or the venv is missing).
# A clean venv (no system site-packages): pyproject.toml alone must describe
# everything the project imports, as on a fresh machine.
$(STAMP): pyproject.toml
	$(PYTHON3) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install -e '.[test,bench]'
	touch $@

tools:
	bash scripts/install-tools.sh

check-generated: venv
	@tmp=$$(mktemp -d) && trap 'rm -rf "$$tmp"' EXIT && \
	$(PY) -m compassgen.cli generate --out "$$tmp/libcompass" && \
	diff -r libcompass "$$tmp/libcompass" && echo "libcompass/ is up to date"

clean:
	rm -rf $(VENV) build report .pytest_cache .hypothesis *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
	find . -name '*.o' -type f -delete
