#!/usr/bin/env bash
# With the true state (gate oracle_state: the sim's Semantic State, updated at the true transitions), can the
# action streams of the fill_box x3 checkpoint's continuations still press the sequence? Seeds 0-49, all five
# tasks (the first phase's oracle_state evaluation, commands.sh, is the reference), noise 0; 2026-12-25, alone.
set -euo pipefail
S=results/suite_tiny_v3_fill3; R=$S/eval_noise0_seed0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0 gate=oracle_state"
for N in phase2_fill3_lr5 exposure_press; do
  cogwam-rl --no-progress evaluate checkpoint=$S/$N $E out=$R/${N}_oracle_state
done
cogwam-rl compare evals=[$R/oracle_state,$R/phase2_fill3_lr5_oracle_state,$R/exposure_press_oracle_state] \
  names=[fill3,phase2_fill3_lr5,exposure_press] baseline=fill3 out=$S/true_state_press.md
