# Overlay on config/config.yaml + config/validation.yaml + config/studies/validation_rep0.yaml: one
# completion setting of the issue "Touches that help on objects no one tuned on", measured on the
# validation runs against the same runs of validation_rep0 (benchmarks/compare_settings.py). Act-VH and the
# paper's random only. Reuse the model of the validation_rep0 run (a further overlay or --config setting
# igr.pretrained to its results/igr/model.pt): the same first completion, so the pairs share k = 0.
policies: [actvh, random]
igr:
  completion: {free_space_region: outside_camera_hull, steps_after_touch: 300}
