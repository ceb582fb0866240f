name: exposure
checkpoint: results/suite_tiny_v3_fill3/phase2_fill3_lr5
tasks:
- sequence_press
variant: std
max_steps: 0
out: runs/suite_tiny_v3_fill3_lr5_sem_denseA
seed: 0
threads: 2
logger: csv
resume: false
noise_scale: 0.0
algo:
  name: exposure
  iterations: 5
  num_envs: 10
  frames_per_batch: 360
  updates: 240
  batch_size: 32
  lr: 0.0001
  clip_norm: 1.0
  weight_decay: 1.0e-08
  online_ratio: 0.5
  buffer_size: 20000
  offline_samples: 4096
  data:
  - data/demos-all-std-300-noise0.1-rest0.02-v3
  demo_tasks:
  - sequence_press
  - fill_box
  - drawer
  - stack
  - handover
  demo_episodes: 20
  demo_noise: 0.1
  beta: 0.0
  beta_end: 0.0
  beta_decay: 0.7
  beta_schedule: linear
  rho: 0.5
  rho_lo: 0.1
  rho_hi: 0.9
  rho_schedule: fixed
  objective:
    lambda_world: 1.0
    lambda_sem: 1.0
    gen_on_keep: 0.25
  train: semantic
  decision_labels: stage
  checkpoint_every: 2
