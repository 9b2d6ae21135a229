# Default configuration: the paper's simulated study, sized for a 2-core CPU.
# Every key is described in workflow/schemas/config.schema.yaml.

# The split (docs/igr.md, "The split"): the paper's YCB test objects (protocol.md) and their rotated
# variants, looked at once per session by the final study; validation objects, on which settings are
# chosen (config/validation.yaml runs them); training uses every other YCB object except members of a
# test or validation object's family (actvh/families.py: the 065-* cups, the clamps 051 and 052).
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
  epochs: 35            # docs/igr.md: the epoch-35 checkpoint completes one-view clouds as well as epoch 70
  shapes_per_batch: 32
  points_per_shape: 256
  points_pool: 16384
  lr_network: 0.005
  lr_latent: 0.01
  lr_step_epochs: 35
  lr_gamma: 0.5
  normal_weight: 1.0
  eikonal_weight: 0.1
  latent_weight: 0.001
  local_sigma: 0.01
  global_extent: 1.8
  uniform_fraction: 0.125
  latent_init_std: null
  precision: auto       # bf16 where the CPU has AMX (or bf16 measures faster), else fp32
  blas: auto            # numpy's OpenBLAS on AMD CPUs, torch's MKL elsewhere (fp32 products without autograd)
  grid: band            # the SDF grid near its zero level set only: the same signs and mesh (docs/igr.md)
  device: cpu
  seed: 0
  checkpoint_every: 5
  rotations: null
  pretrained: null
  completion:
    steps: 300               # the first completion (150 measured, not taken: docs/igr.md, "The manual gradient")
    steps_after_touch: 150   # paper 150
    warm_start: false        # each step after a touch from fresh latents (paper: warm start; docs/igr.md)
    sample_every: 50
    points_per_step: 256
    lr: 0.005
    latent_weight: 0.01
    init_std: null
    warm_start_std: 0.001
    precision: fp32
    gradient: manual         # the same function as autograd, every derivative by hand; last bits differ (docs/igr.md)
    optimise_offset: true
    offset_lr: 0.005
    offset_min: -0.1
    offset_max: 0.8
    touch_normals: none      # touches constrain position only (paper: approach)
    refit_frame: true        # frame re-estimated from each step's cloud (paper's code too)
    shape_samples: chains    # independent chains (paper: trajectory, one chain's latents every 50 steps)
    chains: 3
    free_space: true         # the finger's swept paths are empty: SDF >= finger radius there (beyond the
                             # paper, off in paper.yaml; docs/episodes.md, "Free space from the finger's path")

# Touch episodes (Algorithm 1; docs/episodes.md): N touches per episode, repetitions per run and
# policy; every key in the schema's episodes block (protocol values).
touches: 5
repetitions: 3
# The policies compared on the same episodes (docs/episodes.md, "The policies"): ours (actvh), the
# paper's rule on today's completion (actvh_paper), the paper's random and a random that skips swept
# space as Act-VH does (random_free), GPIS, and the ceiling (oracle: reads the true mesh, analysis only).
policies: [actvh, actvh_paper, random, random_free, gpis, oracle]
episodes:
  seed: 0
  max_attempts: 5
  resolution: 40
  bounds: 1.2
  min_camera_points: 50
  table_margin_m: 0.008
  touch_disc: {radius_m: 0.006, rings: 25, fraction: 0.075, noise_m: 0.0005}
  # Act-VH touches the reconstruction's surface farthest from what was observed (the cloud and the
  # table top), never where the finger has passed (beyond the paper; docs/episodes.md): on the 51 default
  # test episodes, IGR after 5 touches 0.6 mm better than random touches (p = 0.05) where the paper's
  # maximum-variance voxels of 3 shape samples gave 0.2 mm (p = 0.4), and 2.4x cheaper, since no policy
  # then needs the shape samples (one chain per completion); with the completion's free space (above)
  # 1.0 mm better (p = 0.0003; docs/studies/2026-12-17_default_7011ef4.md, earlier protocol). The paper's choice: candidates: variance,
  # exclude_free_space: false, uncertainty_policies: [actvh] (config/paper.yaml).
  actvh: {bandwidth_voxels: 2.0, n_faces: 10, far_side_bonus: 10.0, flatness_floor: 1.0, min_touch_distance_m: 0.05,
          candidates: evidence, exclude_free_space: true}
  uncertainty_policies: []
  random: {n_faces: 10, max_checks: 200}
  random_free: {n_faces: 10, max_checks: 200}
  gpis: {resolution: 40, padding: 0.6, gpis: {max_points: 350}}
# The long exploration (paper Fig. 8): 50 touches of Act-VH on three objects x 1 repetition,
# in results/episodes/actvh_long/ (build with: snakemake --cores 2 episodes).
long_exploration:
  runs: ["003_cracker_box", "021_bleach_cleanser", "035_power_drill"]
  touches: 50
  repetitions: 1         # paper.yaml: 3
  policy: actvh
  folder: actvh_long

# Reconstruction methods and metrics (protocol values; see method_params in the schema for each
# method's settings). Add your own baseline: a module mybaselines/mymethod.py with
# reconstruct(points_m, normals_m, params), then method_packages: [mybaselines] and its name here.
# The paper's six methods. alpha_5cm below is our own extra (an alpha shape that is not the hull):
# add it to the list to evaluate it too (about 4 s more per episode's evaluation).
methods: [igr, bpa, poisson, hull, alpha, gpis]
# the fair comparison's extra policies are compared on IGR and the hull (docs/episodes.md); the paper's
# three policies get every method (Fig. 5a)
policy_methods: {policies: [actvh_paper, random_free, oracle], methods: [igr, hull]}
method_packages: []
method_params:
  alpha:
    alpha: 1.0          # protocol (metres): in effect the convex hull
  gpis:
    resolution: 50      # protocol 100^3; 50^3 or 64^3 give the same Chamfer (+-0.1 mm) and Jaccard (+-0.001)
  alpha_5cm:            # our own value: of 0.01/0.02/0.03/0.05/1.0 m it gave the lowest Chamfer on
    module: alpha       # one-view YCB clouds + 5 touches (7.9 mm against 9.1 mm at 1.0 m)
    alpha: 0.05
metrics:
  chamfer_samples: 30000   # protocol 100,000 (paper.yaml): 5x faster per mesh; on 168 meshes of 5 episodes
                           # Chamfer 0.33 mm higher on average (0.09-0.79; IGR 0.26, hull 0.23, BPA 0.49)
  jaccard_resolution: 40
  jaccard_grid: common  # or per_mesh: the authors' per-mesh bounding cube
  jaccard_supersample: 2  # carving grid 80^3 instead of 160^3: Jaccard within 0.0034 (mean 0.0014) of 4
figures:
  curve_touches: 5
  summary_touches: [0, 5]
  mesh_touches: 5

# The simulator (docs/simulator.md; every key in the schema's sim block). The camera stands in
# front of the robot, facing it, so the side it cannot see faces the robot's finger.
sim:
  object: {xy_m: [0.62, 0.0], yaw_deg: 0.0}
  camera:
    position_m: [1.25, 0.0, 0.45]
    look_at_m: null       # the object's bounding-box centre
    width: 640
    height: 480
    focal_px: null        # RealSense D4xx: 385 px at 640 wide
    render: raycast       # or egl (needs MUJOCO_GL=egl)
  noise: {enabled: false}
  cloud: {voxel_m: 0.003, outlier_neighbours: 20, outlier_std: 2.0}
  touch: {start_offset_m: 0.05, beyond_m: 0.10, speed_m_s: 0.05, torque_noise_nm: 0.02}
  contact: {threshold: 1.25, drift: 0.25, torque_unit_nm: 1.0, rate_hz: 100.0}
  collision: {method: coacd, threshold: 0.05, max_hulls: 16}

# Grasping experiment (paper section IV-C, in simulation; docs/grasping.md): grasps planned on the
# IGR and convex-hull reconstructions of the Act-VH episodes after 0, 3 and 5 touches, executed
# with the Kinova Gen3 and a Robotiq 2F-85 on the true object (a free body, 500 kg/m^3).
grasping:
  policy: actvh
  objects: [003_cracker_box, 004_sugar_box, 005_tomato_soup_can, 014_lemon, 021_bleach_cleanser,
            035_power_drill, "035_power_drill@y180", 050_medium_clamp, 057_racquetball, 065-h_cups]
  methods: [igr, hull]
  touches: [0, 3, 5]
  repetitions: 3
  planner: {n_points: 300, mu: 0.5, n_edges: 8, max_evaluated: 80}
  execution: {density_kg_m3: 500.0, friction: 0.8, lift_m: 0.1, rotate_deg: 90.0, collision: decompose}

# Job resources per rule (threads, mem_mb, runtime_min; every rule in the schema's resources block):
# the SLURM profile passes them on; changing them reruns nothing.
resources:
  train_igr: {threads: 2, mem_mb: 4000, runtime_min: 90}   # training runs alone: nothing else is ready until the model exists
  episode: {threads: 1, mem_mb: 3000, runtime_min: 30}
