# Quick run: an overlay on config/config.yaml that only shrinks the study (fewer objects, rotations,
# touches, policies and repetitions, a small network, coarser GPIS, collision shapes and grasp planning),
# so the whole DAG runs on the default science in minutes (docs/running.md). Run with:
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/quick.yaml --directory quick
# Name both files: run from the repository, Snakemake reads config/config.yaml (the Snakefile's configfile)
# before it anyway, but from another --directory that relative path is not found.

# 6 training objects and 2 test runs; no validation runs, since the training objects here are some of
# the default config's validation objects.
train_objects: [002_master_chef_can, 006_mustard_bottle, 010_potted_meat_can, 013_apple, 061_foam_brick, 077_rubiks_cube]
test_objects: ["004_sugar_box", "014_lemon@r0"]
validation_objects: []

dataset:
  samples_per_mesh: 20000
  rotations: [r0, x90, y90, z90]
  manifest_objects: split   # the default cleans and lists all 78

# A small IGR that trains in about 2 minutes on 1 core (shapes are few).
igr:
  latent_size: 64
  width: 128
  depth: 4
  skip_in: [2]
  epochs: 40
  shapes_per_batch: 8
  points_pool: 8192
  lr_step_epochs: 20

# Episodes: 2 touches, one repetition, the paper's three policies; no long exploration.
touches: 2
repetitions: 1
policies: [actvh, random, gpis]
episodes:
  gpis: {resolution: 30, gpis: {max_points: 200}}
long_exploration: {runs: []}

# Methods: the default's six; GPIS on fewer points, fewer Chamfer samples.
method_params:
  gpis:
    max_points: 200
metrics:
  chamfer_samples: 20000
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
  touches: [0, 2]
  repetitions: 1
  planner: {n_points: 200, max_evaluated: 50}
resources:
  train_igr: {threads: 1, runtime_min: 20}
