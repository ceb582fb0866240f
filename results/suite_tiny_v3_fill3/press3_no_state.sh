#!/usr/bin/env bash
# The no-state model for fill3_press3.sh: the same data, weights (task_weights={fill_box:3,sequence_press:3})
# and 11000 steps as the CogWAM run there, so that its state targets are measured against a baseline trained
# alike (fill3_press3.sh compares with the fill_box-weighted no-state model). The machine to itself.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3,sequence_press:3}'
C=runs/suite_tiny_v3_fill3_press3_seed0; B=runs/suite_tiny_v3_fill3_press3_no_state
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_fill3_press3_no_state \
  steps=11000 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true "$W"
mkdir -p $S/press3_no_state/checkpoint && cp $B/checkpoint/* $S/press3_no_state/checkpoint/
cp $B/{config.yaml,summary.json} $S/press3_no_state/ && cp $B/plots/training.png $S/press3_no_state/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$B gate=sync $E seed=$first out=$R/press3_no_state
  cogwam-rl compare evals=[$R/press3_no_state,$R/press3_event] names=[press3_no_state,fill3_press3] \
    baseline=press3_no_state out=$S/press3_vs_own_no_state_seed${first}_noise0.md
done
