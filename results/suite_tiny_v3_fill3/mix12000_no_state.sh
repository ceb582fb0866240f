#!/usr/bin/env bash
# The no-state model of mix12000.sh: the same data, task weights, 12000 steps and seed, model.semantic=false
# (experiment=suite_tiny_no_state). The training had the machine to itself (2 threads; 2026-12-24 night,
# 5.4-6.9 steps/s, 1723.0 s = 28.7 min); then its evaluations (118-121 s each) and the compares.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_fill3; N=mix12000; B=runs/suite_tiny_v3_${N}_no_state; W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_${N}_no_state steps=12000 \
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
