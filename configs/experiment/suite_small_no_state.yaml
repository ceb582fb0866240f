# @package _global_
# Results run: the no-Semantic-State baseline of suite_small (same data and budget).
# cogwam-rl pretrain experiment=suite_small_no_state threads=1
name: suite_small_no_state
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
