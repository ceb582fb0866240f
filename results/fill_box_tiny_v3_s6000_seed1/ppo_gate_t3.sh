#!/usr/bin/env bash
# Gate PPO on the 6000-step seed-1 CogWAM checkpoint with its decision head softened 3x first
# (algo.temperature=3): the recipe of ppo_gate.sh left the gate where it was (SR +0.0, the head's entropy
# 0.0002-0.006 nats: on-policy sampling explored almost no other decision). Dividing the logits by 3 keeps
# every event decision of the pretrained gate (the threshold stays 0.5) and makes the sampled decisions
# differ from them; the KL reference is the softened head. Same costs, steps and seeds as ppo_gate.sh, then
# its gate against the untempered run's on both seed sets. Run after ppo_gate.sh.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1
S=$S P=runs/ppo_gate_t3_fill_box_s6000_seed1 NAME=ppo_gate_t3 EXTRA=algo.temperature=3 \
  bash results/fill_box_tiny_v3_seed3/ppo_gate.sh
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/ppo_gate,$R/ppo_gate_t3,$R/event] names=[ppo_gate,ppo_gate_t3,event] \
    baseline=ppo_gate out=$S/ppo_gate_t3/vs_ppo_gate_seed${first}_noise0.md
done
