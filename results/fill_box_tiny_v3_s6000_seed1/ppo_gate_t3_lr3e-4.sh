#!/usr/bin/env bash
# ppo_gate_t3.sh at a tenth of the learning rate (3e-4, the ppo_gate default): does the softened head
# stay soft long enough for the needless / late costs to move it? (At 3e-3 its entropy fell from 0.089 to
# under 0.01 in 4 iterations.) Same costs, steps and seeds; then against the other two gate PPO runs.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1; N=ppo_gate_t3_lr3e-4
S=$S P=runs/${N}_fill_box_s6000_seed1 NAME=$N LR=3e-4 EXTRA=algo.temperature=3 \
  bash results/fill_box_tiny_v3_seed3/ppo_gate.sh
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/ppo_gate,$R/ppo_gate_t3,$R/$N,$R/event,$R/oracle] \
    names=[ppo_gate,ppo_gate_t3,$N,event,oracle] baseline=event out=$S/$N/vs_event_all_seed${first}_noise0.md
done
