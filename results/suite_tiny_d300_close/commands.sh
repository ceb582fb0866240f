#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_close (2-core CPU machine, 2026-12-19, tasks v2): the recipe
# of results/suite_tiny_d300_rest02 (tiny, 11000 steps, model.relative_slots=true, 300 demos per task, DART
# noise 0.1, rest_jitter=0.02) with one change to the data, close_perturb=0.05: recovery demonstrations
# for a grasp closed on nothing. The reason: on jittered data fill_box fails by stalling, with a gripper
# shut on nothing for most of a failed episode, a state the clean expert never shows
# (fill_box_stall_before_noise0.md). The training run had the machine to itself (2 threads): 1935 s.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-close0.05
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 close_perturb=0.05 \
  out=$D                                                                                          # 96 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_close steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true
# Evaluation: 50 held-out seeds per task, noise_scale=0, as results/suite_tiny_d300_rest02 (same seeds: every
# difference against it is paired).
C=results/suite_tiny_d300_close; R=$C/eval_noise0; Q=results/suite_tiny_d300_rest02/eval_noise0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_close gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_close gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_close gate=oracle $E out=$R/oracle &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_close gate=sync $E out=$R/sync &
wait
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$C/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$C/regen_noise0.md
cogwam-rl compare evals=[$Q/event,$R/event] names=[rest02,close] baseline=rest02 out=$C/vs_rest02_noise0.md
cogwam-rl compare evals=[$Q/event,$R/event] names=[rest02,close] baseline=rest02 metric=ssr \
  out=$C/vs_rest02_ssr_noise0.md
cogwam-rl compare evals=[$Q/oracle_state,$R/oracle_state] names=[rest02,close] baseline=rest02 \
  out=$C/vs_rest02_oracle_state_noise0.md
# Where failed fill_box episodes spend their time (1 thread each, side by side; about 10 min).
P=results/suite_tiny_d300_close/fill_box_stall_probe.py
python $P $C/fill_box_stall_noise0.json 50 runs/suite_tiny_d300_close:event runs/suite_tiny_d300_close:oracle_state &
python $P $C/fill_box_stall_before_noise0.json 50 results/suite_tiny_d300_rest02/checkpoint:event \
  results/suite_tiny_d300_rest/checkpoint:event &
wait
# The same count on handover (after results/suite_tiny_d300_rest02_seed1 existed; 1 thread each, side by side).
python $P --task handover $C/handover_stall_noise0.json 50 runs/suite_tiny_d300_close:event &
python $P --task handover $C/handover_stall_before_noise0.json 50 results/suite_tiny_d300_rest02/checkpoint:event \
  results/suite_tiny_d300_rest02_seed1/checkpoint:event &
wait
# How the failed handover episodes end (1 thread each, side by side; about 2 min).
python $C/handover_end_probe.py runs/suite_tiny_d300_close $C/handover_end_noise0.json &
python $C/handover_end_probe.py results/suite_tiny_d300_rest02_seed1/checkpoint $C/handover_end_seed1_noise0.json &
wait
