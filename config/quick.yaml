# Quick configuration: the same DAG as config/config.yaml, small enough to run end to end in
# about 3 minutes on 2 cores (docs/studies/2026-12-20_overview.md). Run with: snakemake --cores 2 --configfile config/quick.yaml
train_objects: [002_master_chef_can, 006_mustard_bottle, 010_potted_meat_can, 013_apple, 061_foam_brick, 077_rubiks_cube]
test_objects: ["004_sugar_box", "014_lemon@r0"]

custom_objects: {}

dataset:
  samples_per_mesh: 20000
  rotations: [r0, x90, y90, z90]
  manifest_objects: split   # the default config cleans and lists all 78
  min_component_faces: 20
  seed: 0

# A small IGR that trains in about 2 minutes on 1 core (shapes are few). Only this file is read (the run's log:
# "Config file(s): [.../config/quick.yaml]"), so what it does not set takes the schema's defaults, not
# config/config.yaml's: the completion and the policies run with e.g. gradient: autograd, free space off and
# Act-VH candidates: variance. A smoke test of the DAG, not of the default config's settings.
igr:
  latent_size: 64
  width: 128
  depth: 4
  skip_in: [2]
  epochs: 40
  shapes_per_batch: 8
  points_per_shape: 256
  points_pool: 8192
  lr_step_epochs: 20
  precision: auto

# Episodes: 2 touches, one repetition, every policy; no long exploration.
touches: 2
repetitions: 1
policies: [actvh, random, gpis]
episodes:
  gpis: {resolution: 30, gpis: {max_points: 200}}
long_exploration: {runs: []}

# Methods: all six; GPIS on a coarser grid and fewer points so a job takes seconds.
methods: [igr, bpa, poisson, hull, alpha, gpis]
method_params:
  gpis:
    max_points: 200
    resolution: 50
metrics:
  chamfer_samples: 20000
  jaccard_resolution: 40
figures:
  curve_touches: 2
  summary_touches: [0, 2]
  mesh_touches: 2

# Simulator: the defaults (docs/simulator.md), a coarser decomposition so it takes seconds.
sim:
  collision: {method: coacd, threshold: 0.08, max_hulls: 8, mcts_iterations: 50, resolution: 1000, preprocess_resolution: 30}

# Grasping: both test runs, after 0 and 2 touches, one repetition (a few minutes).
grasping:
  objects: ["004_sugar_box", "014_lemon@r0"]
  methods: [igr, hull]
  touches: [0, 2]
  repetitions: 1
  planner: {n_points: 200, max_evaluated: 50}
resources:
  train_igr: {threads: 1, runtime_min: 20}
