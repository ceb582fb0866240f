# make quickstart: the main job (schema: cogwam_rl.algos.quickstart.QuickstartConfig).
# Until the training issues land: render the gallery and roll out the experts.
gallery:
  tasks: []
  variant: std
  size: 256
  seed: 0
  mid_steps: 45
  out: runs/quickstart/gallery
experts:
  tasks: []
  variants: [std]
  episodes: 10
  perturbed: 5
  random_episodes: 5
  seed_offset: 0
  noise_std: 0.0
  out: runs/quickstart/experts.json
