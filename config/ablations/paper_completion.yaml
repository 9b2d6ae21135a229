# Ablation (overlay on config/config.yaml): the paper's completion on today's network and policies: the touch
# normals minus the approach, the first view's frame for the whole episode, one chain's trajectory as the shape
# samples, warm-started after a touch, no free space. Earlier measured by bench_touches.py's "paper" variant
# (docs/ablation.md, section 1). Run and compare as config/ablations/README.md says.
igr:
  completion:
    touch_normals: approach
    refit_frame: false
    shape_samples: trajectory
    warm_start: true
    free_space: false
