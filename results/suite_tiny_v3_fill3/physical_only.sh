#!/usr/bin/env bash
# results/suite_tiny_v3_fill3 (commands.sh there) with the task weights on the physical batch only
# (task_weights_semantic=false, new): the same weights (fill_box:3), training seed, data and budget. Why:
# with the weights on both batches sequence_press falls from 60 (unweighted) to 10 under `event` although
# it stays at 60 with the true state, and the planner's semantic accuracy there falls from 91.5 to 58.5
# (handover 75.9 -> 48.3): the weighted semantic batch costs the states of the other tasks, while what
# fill_box gained looks like the action stream's (its semantic accuracy 56.1 unweighted, 41.6 weighted).
# Against the same no-state model (no_state/: it has no semantic batch, so for it the two settings are one).
# The machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3}'; C=runs/suite_tiny_v3_fill3_phys_seed0
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_phys_seed0 steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W" \
  task_weights_semantic=false
mkdir -p $S/phys_seed0/checkpoint && cp $C/checkpoint/* $S/phys_seed0/checkpoint/
cp $C/{config.yaml,summary.json} $S/phys_seed0/ && cp $C/plots/training.png $S/phys_seed0/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/phys_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/phys_event] names=[no_state,fill3,fill3_physical_only] \
    baseline=no_state out=$S/physical_only_vs_no_state_seed${first}_noise0.md
done
# then, because the run lost under `event` on every task: its action stream with the true state (112 s)
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$S/eval_noise0_seed0/phys_oracle_state
