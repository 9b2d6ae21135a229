# Overlay on config/config.yaml + config/unseen.yaml: the second final study of the choices fixed on
# validation (docs/studies/), after retry_distance_m and five more own objects: it looks at the test runs
# once. Run it in a clone or a --directory of its own, after making the four example objects:
#   python docs/examples/custom_objects/make_objects.py
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/unseen.yaml \
#       config/studies/final_retry.yaml -- results/metrics.csv results/figures/policy_comparison.md \
#       results/figures/fig_policies.png
# What it keeps: the default science and all six policies; training on the default config's 46 objects
# (the family-aware split); the 12 YCB test objects, the ten own objects nothing was tuned on
# (config/unseen.yaml) and the four of docs/examples/custom_objects (outside YCB; earlier choices were
# checked on them, none on the validation split). What it drops: the rotated variants (the same objects
# again), repetitions 1-2, every method but IGR and the hull, the long exploration and the grasping.
# The episodes of final_rep0.yaml whose settings did not change (random, the paper's rule, GPIS and the
# oracle on its 21 objects) are the same files: the study page says which were reused.
custom_objects: {cone: data/cone.stl, capsule: data/capsule.stl, bracket: data/bracket.stl,
                 annulus: data/annulus.stl}
test_objects: ["003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "014_lemon", "019_pitcher_base",
               "021_bleach_cleanser", "035_power_drill", "036_wood_block", "050_medium_clamp",
               "053_mini_soccer_ball", "057_racquetball", "065-h_cups",
               own_cup, own_tube, own_hammer, own_wedge, own_board,
               own_dumbbell, own_stool, own_t_beam, own_vase, own_kettlebell,
               cone, capsule, bracket, annulus]
repetitions: 1
methods: [igr, hull]
long_exploration: {runs: []}
grasping:
  objects: ["003_cracker_box"]   # not run (not a target above); must name a test run of this study
  repetitions: 1
