name: sb3
checkpoint: results/suite_small
tasks:
- sequence_press
- handover
- stack
- fill_box
- drawer
variant: std
max_steps: 0
out: runs/sb3_ppo
seed: 0
threads: 1
logger: csv
resume: false
algo:
  name: sb3
  learner: PPO
  total_timesteps: 2048
  net_arch:
  - 64
  learning_rate: 0.0003
  gamma: 0.99
  n_steps: 128
  batch_size: 64
  regen_cost: 0.05
  stale_cost: 0.0
