# Ablation (overlay on config/config.yaml): after a touch each chain goes on from its latent (warm start) instead
# of completing from fresh latents. Earlier measured by bench_touches.py's "all" against "fresh"
# (docs/ablation.md, section 2; docs/igr.md, "After a touch").
igr:
  completion:
    warm_start: true
