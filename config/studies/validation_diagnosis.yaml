# Overlay on config/config.yaml + config/validation.yaml: the validation diagnosis of 2026-12-24
# (docs/studies/2026-12-24_replication_outside_ycb.md, "A look at validation"): Act-VH only, repetition 0,
# IGR and the hull, with the network of the replication run (trained on the 46 training objects of the
# family-aware split, which hold no validation object). Name the targets (the 22 runs' igr metrics.csv):
# the grasping table of the full overlay would ask for 3 repetitions.
igr: {pretrained: /path/to/replication_run/results/igr/model.pt}
policies: [actvh]
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
