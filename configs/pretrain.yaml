# cogwam-rl pretrain: imitation pretraining (schema: cogwam_rl.algos.bc.config.PretrainConfig)
defaults:
  - model: small
  - _self_
  - experiment: null     # experiment=<name>: a preset from configs/experiment/ (the results runs)
name: pretrain
data: []                # dataset folders; empty = generate demo_episodes per task and variant
tasks: []               # empty = every task of the data (all tasks when generating)
task_weights: {}        # {task: weight} per frame in both batches, unnamed tasks 1, e.g. {fill_box: 2}
task_weights_semantic: true   # false: the weights apply to the physical batch only
variants: [std]
demo_episodes: 100
demo_noise: 0.1        # DART: executed actions get this noise, the expert's clean action is recorded
steps: 2000
batch_size: 32
semantic_counts: [8, 4, 4]   # UPDATE / hard KEEP / random KEEP (paper: 2 / 2 / 2; see lambda_sem)
future_stride: 16
objective:
  lambda_world: 1.0
  lambda_sem: 1.0        # paper: 0.005, for a pretrained VLM that can already read. From scratch the
                         # semantic head needs the weight: sequence_press, tiny, 1000 steps: val subtask
                         # match 0.22 at 0.005 with 2/2/2 samples, 0.33-0.56 at 1.0 with 8/4/4
  gen_on_keep: 0.25
optim:
  lr_planner: 5.0e-4     # everything trains from scratch here (paper: 1e-5 for a pretrained VLM)
  lr_queries: 5.0e-4
  lr_world_action: 5.0e-4
  betas: [0.9, 0.95]
  eps: 1.0e-8
  weight_decay: 1.0e-8
  warmup_steps: 200
  lr_floor: 5.0e-7
  clip_norm: 1.0
rho: [[0.6, 0.0], [0.8, 0.2], [1.0, 0.5]]   # paper ramp; [] = off
ss_mode: greedy          # or teacher_forced (cheaper approximation)
val:
  every: 500
  frames: 128
  samples: 4
  sigma: 0.1
  decision_points: 512
  generations: 48
  batch_size: 64
log_every: 25
checkpoint_every: 500
keep_checkpoints: 2
logger: csv              # csv | tensorboard | wandb | "" (none)
out: ""                  # default runs/<name>
resume: false
init: ""                 # a run or checkpoint whose weights start this run (fresh optimiser and schedule)
train: all               # all | semantic | action: one path of a separate_semantic model alone, the other frozen
seed: 0
threads: 0
device: cpu              # cpu | cuda | cuda:<i> | mps (random draws stay on the CPU: same run on any device)
