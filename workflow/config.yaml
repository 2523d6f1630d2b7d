# Workflow settings; profiles override them (workflow/profiles/*/config.yaml).
catalogue: config/cases.yaml
scale: laptop          # laptop | paper
# per-scale overrides of catalogue keys: {scale: {case: {"dotted.key": value}}}
overrides:
  laptop: {}
  paper: {}
