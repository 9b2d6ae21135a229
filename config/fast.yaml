# Half the completion's work, for a CPU without AVX-512 or AMX: 150 optimisation steps at k = 0 as after a
# touch, 128 cloud points and 64 free-space points per step (default 300/150 steps, 256 and 128 points).
# Use on top of the default: snakemake --cores 2 --configfile config/config.yaml config/fast.yaml
# What it costs and saves (a paired study against the default on the same episodes): README, "A faster
# completion for CPUs without AVX-512".
igr:
  completion:
    steps: 150
    steps_after_touch: 150
    points_per_step: 128
    free_space_points_per_step: 64
