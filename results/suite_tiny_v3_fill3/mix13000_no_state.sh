#!/usr/bin/env bash
# The no-state model of mix13000.sh: the same data, task weights (handover x1.3), 13000 steps and seed,
# model.semantic=false (experiment=suite_tiny_no_state), so that mix13000's fill_box and sequence_press
# differences are read against a baseline of the same budget, as mix12000_no_state.sh did for mix12000.
# The training had the machine to itself (2 threads; 2026-12-25, about 5.5 steps/s, 2366.9 s = 39.4 min); then
# its evaluations (187.4 s and 204.7 s) and the compares.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=mix13000; B=runs/suite_tiny_v3_${N}_no_state
W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7,handover:1.3}'
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_${N}_no_state steps=13000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true "$W"
mkdir -p $S/${N}_no_state/checkpoint && cp $B/checkpoint/* $S/${N}_no_state/checkpoint/
cp $B/{config.yaml,summary.json} $S/${N}_no_state/ && cp $B/plots/training.png $S/${N}_no_state/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$B gate=sync $E seed=$first out=$R/${N}_no_state
  cogwam-rl compare evals=[$R/${N}_no_state,$R/${N}_event] names=[${N}_no_state,$N] baseline=${N}_no_state \
    out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
