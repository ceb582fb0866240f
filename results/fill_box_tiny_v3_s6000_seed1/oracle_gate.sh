#!/usr/bin/env bash
# What any decision-only correction of the gate can win on the 6000-step seed-1 CogWAM checkpoint: the
# `oracle` gate (UPDATE exactly when the sim's true stage changes, the state still the planner's) against
# the pretrained `event` gate and the true state, both seed sets, 1 core each, side by side. Gate PPO
# (ppo_gate.sh, ppo_gate_t3.sh) trains the decisions only, so `oracle` - `event` bounds what it can gain.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1; C=$S/sep
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E seed=$first out=$S/eval_noise0_seed$first/oracle &
done
wait
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/event,$R/oracle,$R/oracle_state,$R/ppo_gate,$R/ppo_gate_t3] \
    names=[event,oracle,oracle_state,ppo_gate,ppo_gate_t3] baseline=event out=$S/oracle_gate_seed${first}_noise0.md
done
