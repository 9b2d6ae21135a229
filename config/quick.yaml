# Quick configuration: the same DAG as config/config.yaml, small enough to run end to end in
# about 15 minutes on 2 cores. Run with: snakemake --cores 2 --configfile config/quick.yaml
train_objects: [002_master_chef_can, 006_mustard_bottle, 010_potted_meat_can, 013_apple, 061_foam_brick, 077_rubiks_cube]
test_objects: ["004_sugar_box", "014_lemon@r0"]

custom_objects: {}

dataset:
  samples_per_mesh: 20000
  rotations: [r0, x90, y90, z90]
  min_component_faces: 20
  seed: 0

# A small IGR that trains in about 2 minutes on 1 core (shapes are few); completion as the default.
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
  precision: bf16
  threads: 1
  runtime_min: 20
