# Overlay on config/config.yaml + config/validation.yaml + config/studies/validation_rep0.yaml: one
# completion setting of the issue "Touches that help on objects no one tuned on", the frame of the first completion kept after a touch (the issue located a re-estimated frame behind a small flat object's worse touches),
# measured on the validation runs against the same runs of validation_rep0
# (benchmarks/compare_settings.py). Act-VH and the paper's random only. Reuse the model of the
# validation_rep0 run (a further overlay setting igr.pretrained to its results/igr/model.pt).
policies: [actvh, random]
igr:
  completion: {refit_frame: false}
