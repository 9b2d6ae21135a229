# Ablation (overlay on config/config.yaml): Act-VH's candidates are the maximum-variance occupied voxels of the
# shape samples (the paper's rule) instead of the surface farthest from the observed cloud (evidence); the
# variance needs the shape samples, so Act-VH is in episodes.uncertainty_policies. Earlier measured by
# bench_touches.py's "fresh" against "evidence" (docs/episodes.md, "Evidence candidates").
episodes:
  uncertainty_policies: [actvh]
  actvh:
    candidates: variance
