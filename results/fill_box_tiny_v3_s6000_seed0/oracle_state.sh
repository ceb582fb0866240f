#!/usr/bin/env bash
# The 6000-step seed-0 CogWAM checkpoint with the true Semantic State (`gate=oracle_state`), on the same two
# seed sets, against its own `event` runs: how much of the remaining `fill_box` failures the state explains.
# Run after commands.sh (2026-12-24, the two evaluations side by side, 1 core each). Another training seed's
# 6000-step folder: SEED=3 bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed${SEED:-0}; CS=$S/sep/checkpoint
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  cogwam-rl --no-progress evaluate checkpoint=$CS gate=oracle_state $E seed=$first \
    out=$S/eval_noise0_seed$first/oracle_state &
done
wait
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
    baseline=no_state out=$S/oracle_state_seed${first}_noise0.md
done
