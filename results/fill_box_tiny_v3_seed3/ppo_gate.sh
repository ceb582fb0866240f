#!/usr/bin/env bash
# Gate PPO on one single-task fill_box CogWAM checkpoint, and its gate's evaluations:
#   S=<results folder with sep/ and eval_noise0_seed{0,50}/{event,oracle_state,no_state}> P=<run dir> \
#     bash results/fill_box_tiny_v3_seed3/ppo_gate.sh
# The costs of the simulator's true stages (the v2 recipe that met the gate targets there: needless 1,
# late 0.6, no per-UPDATE cost, lr 3e-3, KL 0.02; 40 iterations x 360 steps), fill_box only, collected at
# noise 0, 2 threads; then its gate on both seed sets, 1 core each, side by side, paired with the
# pretrained gate, the true state and the no-state model on the same seeds. Writes $S/$NAME/ and
# $S/eval_noise0_seed{0,50}/$NAME; NAME (default ppo_gate), LR (default 3e-3) and EXTRA (more finetune
# overrides, e.g. EXTRA=algo.temperature=3 NAME=ppo_gate_t3) name a variant of the recipe.
set -euo pipefail
S=${S:?set S to the results folder}; P=${P:?set P to the run directory}; N=${NAME:-ppo_gate}
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$S/sep tasks=[fill_box] algo.needless_cost=1 \
  algo.late_cost=0.6 algo.regen_cost=0 algo.lr=${LR:-3e-3} algo.kl_coef=0.02 noise_scale=0 threads=2 out=$P ${EXTRA:-}
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  cogwam-rl --no-progress evaluate checkpoint=$P/checkpoint gate=event $E seed=$first out=$S/eval_noise0_seed$first/$N &
done
wait
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/event,$R/$N,$R/oracle_state,$R/no_state] names=[event,$N,oracle_state,no_state] \
    baseline=event out=$S/$N/vs_event_seed${first}_noise0.md
  cogwam-rl compare evals=[$R/no_state,$R/$N] names=[no_state,$N] baseline=no_state \
    out=$S/$N/vs_no_state_seed${first}_noise0.md
done
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/finetune.png $S/$N/
