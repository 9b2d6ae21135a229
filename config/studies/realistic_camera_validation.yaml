# Overlay on config/config.yaml + config/validation.yaml + config/studies/touch_harm_validation.yaml
# (2026-12-24): the validation runs seen by an imperfect camera (issue "Beyond the paper"): the D4xx depth noise
# of sim.noise at its defaults (axial sigma_z = z^2 x 0.08 px / (focal x 0.05 m), 1 mm quantisation, grazing and
# 1 % random dropout), flying pixels at depth edges with probability 0.3, a segmentation that lets table pixels
# within 2 px of the object join the mask with probability 0.5 and loses parts narrower than about 3 px. Assumed
# values, not calibrated against a real D435 (docs/simulator.md, "The camera"); the cloud stage (sim.cloud) is
# the default's, not tuned for them. Run with igr.pretrained set to the touch-harm run's model, so that run's
# episodes (a perfect camera, the same seeds) are the paired reference.
sim:
  noise: {enabled: true, flying_pixels: 0.3}
  segmentation: {leak_px: 2, leak_probability: 0.5, thin_px: 1}
