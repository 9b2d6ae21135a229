# Overlay on config/config.yaml + config/validation.yaml: the validation study reduced to what one session
# affords (docs/studies/). Run it in a clone or a --directory of its own, from an empty results/:
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/validation.yaml \
#       config/studies/validation_rep0.yaml -- results/metrics.csv results/figures/policy_comparison.md \
#       results/figures/fig_policies.png
# What it keeps: the default science, Act-VH, both randoms and the oracle, the validation runs (11 YCB,
# 11 of our own) and training on the default config's 46 training objects (the family-aware split). What
# it drops: the paper's rule and GPIS (rows of the test study; no setting is chosen by them), repetitions
# 1-2, every method but IGR and the hull, the long exploration and the grasping.
policies: [actvh, random, random_free, oracle]
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
grasping:
  objects: ["006_mustard_bottle"]   # not run (not a target above); must name a test run of this study
  repetitions: 1
