name: suite_tiny_v3_decoupled_no_state
data:
- data/demos-all-std-300-noise0.1-rest0.02-v3
tasks: []
task_weights:
  sequence_press: 3.5
  fill_box: 2.0
  drawer: 0.3
  stack: 0.3
  handover: 0.8
task_weights_semantic: true
variants:
- std
demo_episodes: 300
demo_noise: 0.1
model:
  name: tiny
  d_model: 64
  n_layers: 2
  n_heads: 4
  ffn_mult: 2
  world_width: 32
  action_width: 64
  mot_layers: 2
  mot_heads: 4
  mot_head_dim: 16
  n_world_queries: 16
  horizon: 25
  action_dim: 12
  teacher_dim: 16
  image_patch: 8
  max_new_tokens: 96
  fm_shift: 5.0
  fm_train_timesteps: 1000
  fm_inference_steps: 20
  semantic: false
  world: true
  shared_query: false
  relative_slots: true
  separate_semantic: false
  sem_relative_slots: true
  decision_threshold: 0.5
  dropout: 0.0
  teacher_path: ''
  gen_on_keep: 0.25
steps: 1778
batch_size: 64
semantic_counts:
- 8
- 4
- 4
future_stride: 16
objective:
  lambda_world: 1.0
  lambda_sem: 1.0
  gen_on_keep: 0.25
optim:
  lr_planner: 0.0005
  lr_queries: 0.0005
  lr_world_action: 0.0005
  betas:
  - 0.9
  - 0.95
  eps: 1.0e-08
  weight_decay: 1.0e-08
  warmup_steps: 200
  lr_floor: 5.0e-07
  clip_norm: 1.0
rho:
- - 0.6
  - 0.0
- - 0.8
  - 0.2
- - 1.0
  - 0.5
ss_mode: greedy
val:
  every: 2000
  frames: 128
  samples: 4
  sigma: 0.1
  decision_points: 512
  generations: 48
  batch_size: 64
log_every: 25
checkpoint_every: 1000
keep_checkpoints: 2
logger: csv
out: ''
resume: false
init: results/suite_tiny_v3_fill3/no_state/checkpoint
train: all
seed: 0
threads: 2
device: cpu
