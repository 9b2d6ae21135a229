# Half the points of the completion's steps, for a CPU without AMX (measured on one with AVX2 only): 128 cloud
# points and 64 free-space points per step (default 256 and 128). It used to halve the first completion's
# steps too, 300 to 150; the default config now runs 150 there itself.
# Use on top of the default: snakemake --cores 2 --configfile config/config.yaml config/fast.yaml
# What it costs and saves (paired with the default on the same episodes and clouds): README, "A 5-second
# touch step without AVX-512: config/fast.yaml"; docs/figures/touch_step_avx2.txt, fast_avx2_*.
igr:
  completion:
    points_per_step: 128
    free_space_points_per_step: 64
