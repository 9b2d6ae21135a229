# Default configuration: the paper's simulated study, sized for a 2-core CPU.
# Every key is described in workflow/schemas/config.schema.yaml.

# The split: the paper's YCB test objects (protocol.md) and their rotated variants; training
# uses every other YCB object except members of a test object's family (065-* cups).
train_objects:
  - 002_master_chef_can
  - 006_mustard_bottle
  - 007_tuna_fish_can
  - 008_pudding_box
  - 009_gelatin_box
  - 010_potted_meat_can
  - 011_banana
  - 012_strawberry
  - 013_apple
  - 015_peach
  - 016_pear
  - 017_orange
  - 018_plum
  - 022_windex_bottle
  - 024_bowl
  - 025_mug
  - 026_sponge
  - 028_skillet_lid
  - 029_plate
  - 030_fork
  - 031_spoon
  - 032_knife
  - 033_spatula
  - 037_scissors
  - 038_padlock
  - 040_large_marker
  - 042_adjustable_wrench
  - 043_phillips_screwdriver
  - 044_flat_screwdriver
  - 048_hammer
  - 051_large_clamp
  - 052_extra_large_clamp
  - 054_softball
  - 055_baseball
  - 056_tennis_ball
  - 058_golf_ball
  - 059_chain
  - 061_foam_brick
  - 062_dice
  - 063-a_marbles
  - 063-b_marbles
  - 070-a_colored_wood_blocks
  - 070-b_colored_wood_blocks
  - 071_nine_hole_peg_test
  - 072-a_toy_airplane
  - 072-b_toy_airplane
  - 072-c_toy_airplane
  - 072-d_toy_airplane
  - 072-e_toy_airplane
  - 073-a_lego_duplo
  - 073-b_lego_duplo
  - 073-c_lego_duplo
  - 073-d_lego_duplo
  - 073-e_lego_duplo
  - 073-f_lego_duplo
  - 073-g_lego_duplo
  - 077_rubiks_cube
test_objects:
  - "003_cracker_box"
  - "004_sugar_box"
  - "005_tomato_soup_can"
  - "014_lemon"
  - "019_pitcher_base"
  - "021_bleach_cleanser"
  - "035_power_drill"
  - "036_wood_block"
  - "050_medium_clamp"
  - "053_mini_soccer_ball"
  - "057_racquetball"
  - "065-h_cups"
  - "021_bleach_cleanser@y90"
  - "021_bleach_cleanser@y180"
  - "021_bleach_cleanser@y270"
  - "019_pitcher_base@y180"
  - "035_power_drill@y180"

custom_objects: {}

dataset:
  samples_per_mesh: 100000
  min_component_faces: 20
  seed: 0

# IGR shape prior, sized for a 2-core CPU (docs/igr.md has the measurements behind these sizes).
igr:
  latent_size: 128
  width: 192
  depth: 6
  skip_in: [3]
  softplus_beta: 100
  geometric_init: true
  radius_init: 1.0
  epochs: 150
  shapes_per_batch: 32
  points_per_shape: 256
  points_pool: 16384
  lr_network: 0.005
  lr_latent: 0.01
  lr_step_epochs: 50
  lr_gamma: 0.5
  normal_weight: 1.0
  eikonal_weight: 0.1
  latent_weight: 0.001
  local_sigma: 0.01
  global_extent: 1.8
  uniform_fraction: 0.125
  latent_init_std: null
  precision: bf16
  device: cpu
  seed: 0
  checkpoint_every: 5
  rotations: null
  threads: 1
  mem_mb: 4000
  runtime_min: 90
  pretrained: null
  completion:
    steps: 300
    steps_after_touch: 150
    sample_every: 50
    points_per_step: 256
    lr: 0.005
    latent_weight: 0.01
    init_std: null
    warm_start_std: 0.001
    precision: fp32
    optimise_offset: true
    offset_lr: 0.005
    offset_min: -0.1
    offset_max: 0.8
