# @package _global_
# Results run: the no-Semantic-State baseline of suite_tiny (same data and budget).
# cogwam-rl pretrain experiment=suite_tiny_no_state threads=1   (results/suite_tiny/commands.sh)
# tiny at lr 1e-3 and batch 64: the recipe of the quickstart, which is what 2 CPU cores can train in an hour.
defaults:
  - override /model: tiny
name: suite_tiny_no_state
tasks: []
variants: [std]
demo_episodes: 100
steps: 6000
batch_size: 64
optim:
  lr_planner: 1.0e-3
  lr_queries: 1.0e-3
  lr_world_action: 1.0e-3
val:
  every: 2000
checkpoint_every: 1000
model:
  semantic: false
