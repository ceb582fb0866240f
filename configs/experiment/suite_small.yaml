# @package _global_
# Results run: multi-task pretraining of `small` on all five tasks (state observations, std, 100 DART
# demonstrations per task). cogwam-rl pretrain experiment=suite_small threads=1
# The three suite_small* runs ran side by side, one core each, on the 2-core machine (README: Results).
name: suite_small
tasks: []
variants: [std]
demo_episodes: 100
steps: 1200
batch_size: 32
val:
  every: 600
checkpoint_every: 400
