# Overlay on config/config.yaml + config/validation.yaml: the validation study reduced to what one session
# affords (docs/studies/). Run it in a clone or a --directory of its own, from an empty results/:
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/validation.yaml \
#       config/studies/validation_rep0.yaml -- results/metrics.csv results/figures/policy_comparison.md \
#       results/figures/fig_policies.png
# What it keeps: the default science, all six policies, the validation runs (11 YCB, 11 of our own) and
# training on the default config's 46 training objects (the family-aware split). What it drops:
# repetitions 1-2, every method but IGR and the hull, the long exploration and the grasping.
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
grasping:
  objects: ["006_mustard_bottle"]   # not run (not a target above); must name a test run of this study
  repetitions: 1
