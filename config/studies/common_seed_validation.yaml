# Overlay on config/config.yaml + config/validation.yaml + config/studies/touch_harm_validation.yaml
# (2026-12-24): every step's completion draws with step 0's seed (igr.completion.common_seed, common random
# numbers), measured offline on that study's recorded clouds (benchmarks/bench_completion.py) against its own
# completions: does a touch that adds little then change little, so that fewer episodes end worse than with
# no touch (docs/studies/2026-12-24_replication_outside_ycb.md, "Which touches hurt", "Common random numbers")?
igr:
  completion: {common_seed: true}
