# Entry points (README). Every target sets up first; set-up is idempotent and quick when done.
SHELL := /bin/bash
export PATH := $(CURDIR)/.venv/bin:$(PATH)
PROFILE ?= laptop

.PHONY: setup test validate bench clean
setup:
	bash scripts/setup.sh

test:
	bash scripts/test.sh

validate:
	PROFILE=$(PROFILE) bash scripts/validate.sh

bench: setup
	snakemake --profile workflow/profiles/$(PROFILE) bench_overhead

clean:
	rm -rf runs results .snakemake
