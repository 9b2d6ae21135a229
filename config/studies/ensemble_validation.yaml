# Overlay on config/config.yaml + config/validation.yaml + config/studies/touch_harm_validation.yaml
# (2026-12-24): the completion's reconstruction as the mean SDF of its three chains
# (igr.completion.reconstruction: mean), in closed loop, on the validation runs' Act-VH and random_free
# episodes of repetition 0, against the same episodes of touch_harm_validation (benchmarks/compare_settings.py).
# Offline, on that study's recorded clouds, it gave random_free -0.37 mm and Act-VH -0.05
# (docs/studies/2026-12-24_replication_outside_ycb.md, "Less noise per completion"). Reuse that run's model
# (--config igr.pretrained=<its results/igr/model.pt>): the same network, so chain 0 of k = 0 is the same.
igr:
  completion: {reconstruction: mean}
