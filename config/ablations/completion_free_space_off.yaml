# Ablation (overlay on config/config.yaml): the completion ignores the finger's free paths
# (igr.completion.free_space false); the policies still skip swept space. bench_free_space.py's "policy" variant.
igr:
  completion:
    free_space: false
