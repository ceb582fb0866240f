#!/usr/bin/env bash
# What any decision-only correction of the gate can win on a 6000-step CogWAM checkpoint (SEED, default 1:
# results/fill_box_tiny_v3_s6000_seed$SEED): the `oracle` gate (UPDATE exactly when the sim's true stage
# changes, the state still the planner's) against the pretrained `event` gate and the true state, both
# seed sets, 1 core each, side by side. Gate PPO (ppo_gate.sh, ppo_gate_t3*.sh) trains the decisions only,
# so `oracle` - `event` bounds what it can gain. The comparison takes every gate evaluated in the folder.
set -euo pipefail
SEED=${SEED:-1}; S=results/fill_box_tiny_v3_s6000_seed$SEED; C=$S/sep
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E seed=$first out=$S/eval_noise0_seed$first/oracle &
done
wait
for first in 0 50; do
  R=$S/eval_noise0_seed$first; names=(event oracle oracle_state)
  for n in ppo_gate ppo_gate_t3; do if [ -d $R/$n ]; then names+=($n); fi; done
  evals=$(printf "$R/%s," "${names[@]}"); list=$(IFS=,; echo "${names[*]}")
  cogwam-rl compare evals=[${evals%,}] names=[$list] baseline=event out=$S/oracle_gate_seed${first}_noise0.md
done
