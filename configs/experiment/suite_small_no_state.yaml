# @package _global_
# Results run: the no-Semantic-State baseline of suite_small (same data and budget).
# 2 CPU cores. cogwam-rl pretrain experiment=suite_small
name: suite_small_no_state
tasks: []
variants: [std]
demo_episodes: 100
steps: 3000
batch_size: 32
val:
  every: 1000
checkpoint_every: 500
model:
  semantic: false
