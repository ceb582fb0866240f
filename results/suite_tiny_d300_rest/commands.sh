#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest (2-core CPU machine, 2026-12-18, tasks v2): the
# suite_tiny_d300_rel recipe (tiny, batch 64, lr 1e-3, 11000 steps, model.relative_slots=true) on new
# demonstrations, made as before (300 per task, DART noise 0.1) with one change, rest_jitter=0.05: an idle
# arm waits at HOME plus an offset redrawn at every stage change. The reason is
# results/suite_tiny_d300_rel/idle_arm_probe.md: with a fixed home the planner of suite_tiny_d300_rel reads
# "this arm left home" as "this arm acts next", and the policy's drifting idle arm then names the wrong
# button. The run had the machine to itself (2 threads). Evaluation as results/suite_tiny_d300_rel.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.05
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.05 out=$D        # 159 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true
