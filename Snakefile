# sedflow pipeline. `snakemake --profile workflow/profiles/laptop validate_all`
# (the Makefile's `make validate` does that after `make setup`).
# A run folder runs/<case>/ is rendered from config/cases.yaml; `config["set"]` entries
# (e.g. from a profile) override catalogue keys for every case of a scale.

configfile: "workflow/config.yaml"

include: "workflow/rules/common.smk"
include: "workflow/rules/couple.smk"
include: "workflow/rules/validate.smk"


rule validate_all:
    input:
        "results/settling/metrics.json",
        "results/cloud/metrics.json",
