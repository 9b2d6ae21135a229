# Ablation (overlay on config/config.yaml): Act-VH's candidates may lie where the finger has passed
# (episodes.actvh.exclude_free_space false); the completion still uses the paths. bench_free_space.py's
# "completion" variant.
episodes:
  actvh:
    exclude_free_space: false
