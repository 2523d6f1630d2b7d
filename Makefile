# Entry points (README). Every target sets up first; set-up is idempotent and quick when done.
SHELL := /bin/bash
export PATH := $(CURDIR)/.venv/bin:$(PATH)
PROFILE ?= laptop

.PHONY: setup test test-all validate bench clean
setup:
	bash scripts/setup.sh

test: setup
	pytest -q

test-all: setup          # includes the slow coupled runs
	pytest -q -m ""

validate: setup
	snakemake --profile workflow/profiles/$(PROFILE) validate_all

bench: setup
	snakemake --profile workflow/profiles/$(PROFILE) bench_overhead

clean:
	rm -rf runs results .snakemake
