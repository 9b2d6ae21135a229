# The study: what the default run computes, sized for a 2-core CPU. The science (network, training,
# completion, the policies' settings, the simulator) is the schema's defaults: every key is described in
# workflow/schemas/config.schema.yaml, and docs/igr.md ("Which split chose each setting") says where each
# choice was measured. Overlays on this file (snakemake --configfile config/config.yaml config/X.yaml):
# quick.yaml (this study, smaller), paper.yaml (the paper's choices), validation.yaml, unseen.yaml,
# fast.yaml and studies/*.yaml.

# The split (docs/igr.md, "The split"): the paper's YCB test objects (protocol.md) and their rotated
# variants, looked at once per session by the final study; validation objects, on which settings are
# chosen (config/validation.yaml runs them); training uses every other YCB object except members of a
# test or validation object's family (actvh/data/families.py: the 065-* cups, the clamps 051 and 052).
train_objects:
  - 007_tuna_fish_can
  - 009_gelatin_box
  - 010_potted_meat_can
  - 011_banana
  - 012_strawberry
  - 013_apple
  - 015_peach
  - 017_orange
  - 018_plum
  - 022_windex_bottle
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
  - 043_phillips_screwdriver
  - 044_flat_screwdriver
  - 054_softball
  - 055_baseball
  - 058_golf_ball
  - 059_chain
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
# Validation runs (taken out of the training objects; one object per family and shape class the test
# runs have: a can, a bottle (also on its side), a flat box, a fruit, an open bowl (also upside down), a
# flat tool, a T-shaped tool, a ball, a block). Own non-YCB validation objects: config/validation.yaml.
validation_objects:
  - "002_master_chef_can"
  - "006_mustard_bottle"
  - "008_pudding_box"
  - "016_pear"
  - "024_bowl"
  - "042_adjustable_wrench"
  - "048_hammer"
  - "056_tennis_ball"
  - "061_foam_brick"
  - "006_mustard_bottle@y90"
  - "024_bowl@y180"

# Touch episodes (Algorithm 1; docs/episodes.md): touches per episode, repetitions per run and policy.
touches: 5
repetitions: 3
# The policies compared on the same episodes (docs/episodes.md, "The policies"): ours (actvh), the
# paper's rule on today's completion (actvh_paper), the paper's random and a random that skips swept
# space as Act-VH does (random_free), GPIS, and the ceiling (oracle: reads the true mesh, analysis only).
policies: [actvh, actvh_paper, random, random_free, gpis, oracle]
# The two costly rows run repetition 0 only, paired with the others' repetition 0 (their cost per episode:
# docs/studies/2026-12-21_final_rep0.md, "Cost"); the statistics are per object either way.
policy_repetitions: {oracle: 1, actvh_paper: 1}
# The long exploration (paper Fig. 8): Act-VH on three objects, one repetition each (config/paper.yaml:
# three, as the paper), in results/episodes/actvh_long/ (build with: snakemake --cores 2 episodes).
long_exploration:
  runs: ["003_cracker_box", "021_bleach_cleanser", "035_power_drill"]
  touches: 50
  repetitions: 1

# Reconstruction methods (see method_params in the schema for each method's settings). Add your own
# baseline: a module mybaselines/mymethod.py with reconstruct(points_m, normals_m, params), then
# method_packages: [mybaselines] and its name here. The paper's six methods; alpha_5cm below is our own
# extra (an alpha shape that is not the hull): add it to the list to evaluate it too.
methods: [igr, bpa, poisson, hull, alpha, gpis]
# the fair comparison's extra policies are compared on IGR and the hull (docs/episodes.md); the paper's
# three policies get every method (Fig. 5a)
policy_methods: {policies: [actvh_paper, random_free, oracle], methods: [igr, hull]}
# Measurement sizes of this study, below the protocol's (config/paper.yaml sets the protocol's; what
# each costs and changes: docs/configuration.md, "Measurement sizes").
method_params:
  gpis:
    resolution: 50      # the GPIS method's level-set grid per axis
  alpha_5cm:            # our own alpha (metres), chosen on one-view YCB clouds with touches
    module: alpha
    alpha: 0.05
metrics:
  chamfer_samples: 30000   # surface samples per mesh for the Chamfer distance
  jaccard_supersample: 2   # fine voxels per Jaccard voxel and axis that carve the solid
figures:
  curve_touches: 5
  summary_touches: [0, 5]
  mesh_touches: 5

# Grasping experiment (paper section IV-C, in simulation; docs/grasping.md): grasps planned on the
# IGR and convex-hull reconstructions of the Act-VH episodes after 0, 3 and 5 touches, executed
# with the Kinova Gen3 and a Robotiq 2F-85 on the true object.
grasping:
  policy: actvh
  objects: [003_cracker_box, 004_sugar_box, 005_tomato_soup_can, 014_lemon, 021_bleach_cleanser,
            035_power_drill, "035_power_drill@y180", 050_medium_clamp, 057_racquetball, 065-h_cups]
  methods: [igr, hull]
  touches: [0, 3, 5]
  repetitions: 3

# Job resources per rule (threads, mem_mb, runtime_min; every rule in the schema's resources block):
# the SLURM profile passes them on; changing them reruns nothing.
resources:
  train_igr: {threads: 2, mem_mb: 4000, runtime_min: 90}   # training runs alone: nothing else is ready until the model exists
  episode: {threads: 1, mem_mb: 3000, runtime_min: 30}
