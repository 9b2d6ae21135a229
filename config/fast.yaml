# Half the completion's work, for a CPU without AMX (measured on one with AVX2 only): 150 optimisation steps at
# k = 0 as after a touch, 128 cloud points and 64 free-space points per step (default 300/150 steps, 256 and
# 128 points).
# Use on top of the default: snakemake --cores 2 --configfile config/config.yaml config/fast.yaml
# What it costs and saves (paired with the default on the same episodes and clouds): docs/studies/2026-12-17_fast_config_avx2.md, "A 5-second
# touch step without AVX-512: config/fast.yaml"; docs/figures/touch_step_avx2.txt, fast_avx2_*.
igr:
  completion:
    steps: 150
    steps_after_touch: 150
    points_per_step: 128
    free_space_points_per_step: 64
