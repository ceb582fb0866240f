# @package _global_
# Results run: the decomposition's first row, no world stream and no Semantic State (same data, budget).
# cogwam-rl pretrain experiment=suite_small_action_only threads=1
name: suite_small_action_only
tasks: []
variants: [std]
demo_episodes: 100
steps: 1200
batch_size: 32
val:
  every: 600
checkpoint_every: 400
model:
  semantic: false
  world: false
