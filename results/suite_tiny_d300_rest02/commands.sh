#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02 (2-core CPU machine, 2026-12-19, tasks v2): the recipe
# of results/suite_tiny_d300_rest with a smaller rest_jitter, 0.02 instead of 0.05 (idle arms rest within
# +-2 cm of HOME along x and y, -4 to +1 cm along z). The question: does a smaller offset keep the planner's
# fix of rest_jitter=0.05 (event as good as oracle_state on sequence_press) without its cost on fill_box?
# The run had the machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 155 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true
C=runs/suite_tiny_d300_rest02; R=results/suite_tiny_d300_rest02/eval_noise0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E out=$R/oracle &
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$R/sync &
wait
python results/suite_tiny_d300_rel/idle_arm_probe.py results/suite_tiny_d300_rest02 results/suite_tiny_d300_rest02/idle_arm_probe.md 30   # 41 s
