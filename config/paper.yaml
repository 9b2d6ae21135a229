# The paper's choices where today's defaults (the schema's) differ: its sizes (8 x 512 network, 8 shapes x
# 8000 points, 3500 epochs, 16 rotations), its completion and its Act-VH rule, and the protocol's
# measurement sizes; for a GPU or a cluster. An overlay on the study:
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/paper.yaml
# Where each default departs from the paper: docs/igr.md, "Choices that differ from the paper".
dataset:
  samples_per_mesh: 100000

# The paper's IGR (protocol.md): 8 x 512, latent 256, skip at layer 4, 8 shapes x 8000 points,
# 3500 epochs, lr 0.005 / 0.001 halved every 500 epochs, 1000 points per completion step.
igr:
  latent_size: 256
  width: 512
  depth: 8
  skip_in: [4]
  softplus_beta: 100
  epochs: 3500
  shapes_per_batch: 8
  points_per_shape: 8000
  points_pool: 100000
  lr_network: 0.005
  lr_latent: 0.001
  lr_step_epochs: 500
  lr_gamma: 0.5
  latent_weight: 0.001
  precision: fp32
  blas: torch                    # torch's products, as IGR's code
  grid: dense                    # every voxel of the SDF grid evaluated
  device: cuda
  completion:
    points_per_step: 1000
    lr: 0.005
    latent_weight: 0.01
    steps_after_touch: 150
    warm_start: true             # after a touch, each chain goes on from its latent
    touch_normals: approach      # the paper's touch normals (minus the approach), weight 1
    refit_frame: false           # the first view's frame for the whole episode
    shape_samples: trajectory    # one chain, a latent every 50 steps
    free_space: false            # touches tell only their contact points
    gradient: autograd           # IGR's own arithmetic (second-order autograd graph)
method_params:
  gpis:
    max_points: 350
    resolution: 100
metrics:
  chamfer_samples: 100000
  jaccard_supersample: 4
long_exploration:
  repetitions: 3
episodes:
  uncertainty_policies: [actvh]  # Act-VH ranks the shape samples' variance
  actvh:
    fallback: false              # the paper's rule: no usable maximum-variance cluster, no touch
    candidates: variance         # the maximum-variance occupied voxels of the shape samples
    exclude_free_space: false
    retry_distance_m: 0.0        # no reordering of the candidates after a failed attempt
resources:
  train_igr: {threads: 4, mem_mb: 32000, runtime_min: 4320}
