# Ablation (overlay on config/config.yaml): the paper's rule when every candidate cluster of Act-VH is dropped
# (near an earlier touch, too low, unreachable): no touch that step (episodes.actvh.fallback false) instead of
# ranking the next lower levels, then the whole surface.
episodes:
  actvh:
    fallback: false
