# @package _global_
# Results run: multi-task pretraining of `small` on all five tasks (state observations, std), 60 min on
# 2 CPU cores. cogwam-rl pretrain experiment=suite_small
name: suite_small
tasks: []
variants: [std]
demo_episodes: 100
steps: 3000
batch_size: 32
val:
  every: 1000
checkpoint_every: 500
