# Overlay on config/config.yaml + config/validation.yaml + config/studies/validation_rep0.yaml: one
# completion setting of the issue "Touches that help on objects no one tuned on": the previous frame kept
# after a touch unless a touch point lies outside it (refit_frame: outside; refit_frame false helped the
# small and flat objects and hurt the elongated ones, whose touches extend the cloud:
# docs/studies/2026-12-21_validation_rep0.md), measured on the validation runs against the same runs of
# validation_rep0 (benchmarks/compare_settings.py). Act-VH and the paper's random only. Reuse the model of
# the validation_rep0 run (a further overlay setting igr.pretrained to its results/igr/model.pt).
policies: [actvh, random]
igr:
  completion: {refit_frame: outside}
