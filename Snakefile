# sedflow pipeline. `snakemake --profile workflow/profiles/laptop validate_all`
# (the Makefile's `make validate` does that after `make setup`).
# A run folder runs/<case>/ is rendered from config/cases.yaml; the entries of
# `config["overrides"][scale][case]` (workflow/config.yaml, or a profile's config) override
# that case's catalogue keys at that scale (`sedflow prepare --set key=value`).

import os
import sys

configfile: "workflow/config.yaml"

# the `sedflow` command of the environment Snakemake runs in, whatever PATH says
os.environ["PATH"] = os.path.dirname(sys.executable) + os.pathsep + os.environ["PATH"]

include: "workflow/rules/common.smk"
include: "workflow/rules/couple.smk"
include: "workflow/rules/validate.smk"


rule validate_all:
    # every validation, and the HTML report comparing each result with its reference
    input:
        "results/settling/metrics.json",
        "results/cloud/metrics.json",
        "results/packed_bed/metrics.json",
        "results/report.html",
        "results/table3.md",


rule validate_case1:
    # the Case 1 series (flat bed in motion): metrics, figures, report
    input:
        expand("results/{case}/metrics.json", case=config["case1_series"]),
        "results/case1_report.html",


rule validate_dunes:
    # the dune cases of the scale (laptop: reduced; formation and seeded), their metrics
    # and Table 3; validate_all adds them to the report with Fig. 7-10 and the regime map
    # (which needs Case 1 too)
    input:
        expand("results/{case}/metrics.json", case=config["dune_series"][config["scale"]]),
        "results/table3.md",


rule formation:
    # the formation runs of the scale (laptop: case2a_formation_laptop, REDUCED, 40 s = 1000 H/ub, ~10 h
    # on 2 cores): a flat bed to 1000 H/ub, continued from its kept checkpoint
    # (docs/validation/<case>/run) where the repository has one; stop it any time with
    # SIGTERM (it checkpoints), keep it with `sedflow keep runs/<case> docs/validation/<case>/run`
    input:
        expand("results/{case}/metrics.json", case=config["formation_series"][config["scale"]]),


rule validate_suspended:
    # Case 3 of the scale (laptop: reduced) and the clear-water LES check
    input:
        expand("results/{case}/metrics.json", case=config["suspended_series"][config["scale"]]),
        "results/les_check/metrics.json",


rule bed_checks:
    # every bed case of the catalogue: does its coupling leave a settled bed at rest?
    input:
        expand("results/{case}_bed_check/metrics.json", case=bed_cases()),


rule validate_smoke:
    # a tiny Case 1 through the whole pipeline (the test suite runs it)
    input:
        "results/smoke_report.html",
