"""The grasping experiment's default objects, without the simulator's imports (the workflow reads
them while it plans the jobs)."""

#: The default objects: ten of the paper's test runs of different sizes and shapes (boxes, cans,
#: a lemon, a ball, a cup, a clamp, the drill lying and upside down). The mini
#: soccer ball, the wood block and the pitcher are wider than the 85 mm stroke nearly everywhere
#: and are left out; the bleach bottle lying (y90) rolls away as a free body.
DEFAULT_OBJECTS = ["003_cracker_box", "004_sugar_box", "005_tomato_soup_can", "014_lemon",
                   "021_bleach_cleanser", "035_power_drill", "035_power_drill@y180", "050_medium_clamp",
                   "057_racquetball", "065-h_cups"]
