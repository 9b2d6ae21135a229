# Overlay on config/config.yaml + config/validation.yaml + config/studies/validation_rep0.yaml: one policy
# setting of the issue "Touches that help on objects no one tuned on": retry_distance_m (a retry after an
# attempt that added nothing -- a table hit or a sweep without contact -- goes 5 cm away from the failed
# paths and from the step's earlier candidates), for Act-VH and random_free alike, measured on the
# validation runs against the same runs of validation_rep0 run before the setting existed (the same as
# validation_rep0 with episodes.actvh.retry_distance_m and episodes.random_free.retry_distance_m 0 today,
# now that 0.05 is their default). Only the two
# policies whose episodes it changes; reuse the model of the validation_rep0 run (a further overlay
# setting igr.pretrained to its results/igr/model.pt).
policies: [actvh, random_free]
episodes:
  actvh: {retry_distance_m: 0.05}
  random_free: {retry_distance_m: 0.05}
