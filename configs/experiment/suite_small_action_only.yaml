# @package _global_
# Results run: the decomposition's first row (no world stream, no Semantic State), same data and budget.
# 2 CPU cores. cogwam-rl pretrain experiment=suite_small
name: suite_small_action_only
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
  world: false
