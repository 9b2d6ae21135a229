# Ablation (overlay on config/config.yaml): the finger's free paths used by neither the completion
# (igr.completion.free_space) nor Act-VH's candidates (episodes.actvh.exclude_free_space); random_free keeps
# skipping swept space, which is what makes it random_free. Earlier measured by bench_free_space.py's "off"
# against "on" (docs/episodes.md, "Free space from the finger's path").
igr:
  completion:
    free_space: false
episodes:
  actvh:
    exclude_free_space: false
