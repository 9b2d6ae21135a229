# Overlay on config/config.yaml + config/validation.yaml (2026-12-24): the validation runs' episodes for the
# per-touch harm analysis (benchmarks/touch_harm.py; docs/studies/2026-12-24_replication_outside_ycb.md,
# "Which touches hurt"): Act-VH and the random that skips swept space, repetition 0, IGR and the hull, the
# network trained here on the family-aware split (no validation object in it). Name the targets (the runs'
# igr metrics.csv): the grasping table of the full overlay would ask for 3 repetitions.
policies: [actvh, random_free]
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
