# Overlay on config/config.yaml + config/unseen.yaml + config/studies/replication_outside_ycb.yaml
# (2026-12-24): the test of igr.completion.reconstruction: mean on the 14 objects outside YCB, repetition 1,
# Act-VH and random_free, paired against the same episodes of the replication
# (docs/studies/2026-12-24_replication_outside_ycb_metrics.csv). Run only after its validation run
# (config/studies/ensemble_validation.yaml) decided for it. Reuse the network of the validation run
# (--config igr.pretrained=<its results/igr/model.pt>): trained on the same split with the same config and
# seed on the same kind of CPU, it is the replication's checkpoint (checked at k = 0, chain 0).
policies: [actvh, random_free]
igr:
  completion: {reconstruction: mean}
