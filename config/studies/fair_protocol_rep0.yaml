# Overlay on config/config.yaml: a reduced study of the fair protocol (docs/studies/), for a session that
# cannot afford the full one. Run with
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/studies/fair_protocol_rep0.yaml \
#       -- results/metrics.csv
# What it keeps: the default config's science and all six policies. What it drops: the rotated variants
# (the same objects again), repetitions 1-2, every method but IGR and the hull, the long exploration, the
# grasping, and training (the shipped checkpoint of the default config, models/igr_default).
test_objects: ["003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "014_lemon", "019_pitcher_base",
               "021_bleach_cleanser", "035_power_drill", "036_wood_block", "050_medium_clamp",
               "053_mini_soccer_ball", "057_racquetball", "065-h_cups"]
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
igr: {pretrained: models/igr_default/model.pt}
grasping:
  objects: ["003_cracker_box"]   # not run (the target is results/metrics.csv); must name a test run
  repetitions: 1
