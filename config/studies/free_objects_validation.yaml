# Overlay on config/config.yaml + config/validation.yaml + config/studies/touch_harm_validation.yaml
# (2026-12-24): the validation runs with objects a touch can move (sim.object.free, the default density 500
# kg/m3 and friction 0.8), the robot looking again after every touch and re-registering its first cloud to
# the moved object (episodes.object_motion.handling: reregister). Run with igr.pretrained set to the
# touch-harm run's model, so the welded episodes of that run are the paired reference
# (docs/simulator.md, "Objects that can move"; issue "Beyond the paper"). For the robot that never checks,
# add config/studies/free_objects_ignore.yaml after this file.
sim:
  object: {free: true}
episodes:
  object_motion: {handling: reregister}
