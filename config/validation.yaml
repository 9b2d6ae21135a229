# Overlay on config/config.yaml: the validation study, on which every setting is chosen from now on
# (docs/igr.md, "The split"). Its test runs are the validation runs of config/config.yaml and eleven
# objects of our own (data/own_objects/, made by make_own_objects.py); everything else is the default
# config, the same training objects included, so the model it trains is the final study's.
#
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/validation.yaml \
#       --directory /path/to/validation_run
#
# Run it in a working directory of its own (--directory): its results/ would otherwise mix with the final
# study's (the figures and tables have the same paths). data/own_objects/ is found in the workflow
# folder from there. Do not set igr.pretrained to models/igr_default/model.pt: that checkpoint was trained
# on the old split, which held every YCB validation object below (and the clamps 051/052); the model of
# the new split (results/igr/model.pt of a run of config/config.yaml) is the one to reuse.
custom_objects:
  own_mug: data/own_objects/own_mug.ply
  own_bowl: data/own_objects/own_bowl.ply
  own_ring: data/own_objects/own_ring.ply
  own_open_box: data/own_objects/own_open_box.ply
  own_l_bracket: data/own_objects/own_l_bracket.ply
  own_rolling_pin: data/own_objects/own_rolling_pin.ply
  own_plate: data/own_objects/own_plate.ply
  own_bottle: data/own_objects/own_bottle.ply
  own_pyramid: data/own_objects/own_pyramid.ply
  own_cube: data/own_objects/own_cube.ply
  own_large_box: data/own_objects/own_large_box.ply
# config/config.yaml's validation_objects (tests/test_own_objects.py keeps the two lists equal), then the
# own validation objects
test_objects:
  - "002_master_chef_can"
  - "006_mustard_bottle"
  - "008_pudding_box"
  - "016_pear"
  - "024_bowl"
  - "042_adjustable_wrench"
  - "048_hammer"
  - "056_tennis_ball"
  - "061_foam_brick"
  - "006_mustard_bottle@y90"
  - "024_bowl@y180"
  - own_mug
  - own_bowl
  - own_ring
  - own_open_box
  - own_l_bracket
  - own_rolling_pin
  - own_plate
  - own_bottle
  - own_pyramid
  - own_cube
  - own_large_box
validation_objects: []   # they are this study's test runs
# the long exploration (paper Fig. 8) on a box, a bottle and a tool, as the default's on the test runs
long_exploration:
  runs: ["008_pudding_box", "006_mustard_bottle", "048_hammer"]
# ten runs the 85 mm gripper can close on, as the default's ten test runs
grasping:
  objects: ["006_mustard_bottle", "008_pudding_box", "016_pear", "024_bowl", "042_adjustable_wrench",
            "048_hammer", "056_tennis_ball", "061_foam_brick", "006_mustard_bottle@y90", own_mug]
