# Overlay on config/config.yaml for the final study: the test runs of config/config.yaml plus ten objects
# of our own that nothing is tuned on (data/own_objects/, made by make_own_objects.py; docs/igr.md,
# "The split"). Look at their results once, with the test runs, by the final study:
#
#   .venv/bin/snakemake --cores 2 --configfile config/config.yaml config/unseen.yaml
custom_objects:
  own_cup: data/own_objects/own_cup.ply
  own_tube: data/own_objects/own_tube.ply
  own_hammer: data/own_objects/own_hammer.ply
  own_wedge: data/own_objects/own_wedge.ply
  own_board: data/own_objects/own_board.ply
  own_dumbbell: data/own_objects/own_dumbbell.ply
  own_stool: data/own_objects/own_stool.ply
  own_t_beam: data/own_objects/own_t_beam.ply
  own_vase: data/own_objects/own_vase.ply
  own_kettlebell: data/own_objects/own_kettlebell.ply
# config/config.yaml's test_objects (tests/test_own_objects.py keeps them equal), then the unseen own objects
test_objects:
  - "003_cracker_box"
  - "004_sugar_box"
  - "005_tomato_soup_can"
  - "014_lemon"
  - "019_pitcher_base"
  - "021_bleach_cleanser"
  - "035_power_drill"
  - "036_wood_block"
  - "050_medium_clamp"
  - "053_mini_soccer_ball"
  - "057_racquetball"
  - "065-h_cups"
  - "021_bleach_cleanser@y90"
  - "021_bleach_cleanser@y180"
  - "021_bleach_cleanser@y270"
  - "019_pitcher_base@y180"
  - "035_power_drill@y180"
  - own_cup
  - own_tube
  - own_hammer
  - own_wedge
  - own_board
  - own_dumbbell
  - own_stool
  - own_t_beam
  - own_vase
  - own_kettlebell
