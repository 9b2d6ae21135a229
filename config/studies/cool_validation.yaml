# Overlay on config/config.yaml + config/validation.yaml + config/studies/touch_harm_validation.yaml
# (2026-12-24): a cool end of every completion (igr.completion.cool_fraction 1/3, the learning rates falling
# linearly to a tenth over the last third of the steps), measured offline on that study's recorded clouds
# (benchmarks/bench_completion.py) against its own completions, then in closed loop (with igr.pretrained set
# to that study's model): does it lower the restart noise that confirming touches show
# (docs/studies/2026-12-24_replication_outside_ycb.md, "Which touches hurt", "A cool end")?
igr:
  completion: {cool_fraction: 0.3333, cool_lr_factor: 0.1}
