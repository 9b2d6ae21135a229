# Overlay after config/studies/touch_harm_validation.yaml (2026-12-25): every policy of config/config.yaml
# may run, so the ranking under the imperfections (issue "Beyond the paper") can add the plain random,
# GPIS and the paper's rule to the Act-VH and random_free episodes the touch-harm and imperfection runs
# already hold. Name the targets (the runs' igr and hull metrics.csv of the policies wanted): the runs
# above are reused as they are (docs/studies/2026-12-25_ranking_imperfections_validation.md).
policies: [actvh, actvh_paper, random, random_free, gpis, oracle]
