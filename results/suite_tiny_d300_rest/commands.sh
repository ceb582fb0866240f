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
# 2966 s of training. Evaluation: 50 held-out seeds per task, noise_scale=0, as results/suite_tiny_d300_rel
# (event and oracle_state ran from runs/suite_tiny_d300_rest, the rest from this folder's copy).
C=results/suite_tiny_d300_rest; R=$C/eval_noise0; Q=results/suite_tiny_d300_rel/eval_noise0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$R/sync &                              # 204 s
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E out=$R/oracle &
wait
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$C/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$C/regen_noise0.md
cogwam-rl compare evals=[$Q/event,$R/event] names=[d300_rel,d300_rest] baseline=d300_rel out=$C/vs_rel_noise0.md
cogwam-rl compare evals=[$Q/event,$R/event] names=[d300_rel,d300_rest] baseline=d300_rel metric=ssr \
  out=$C/vs_rel_ssr_noise0.md
cogwam-rl compare evals=[$Q/oracle_state,$R/oracle_state] names=[d300_rel,d300_rest] baseline=d300_rel \
  out=$C/vs_rel_oracle_state_noise0.md
python results/suite_tiny_d300/reach.py $C/reach_noise0.md $R/oracle $R/sync      # the event cache was lost
# The no-state and Action-MoT models on the same data and steps, one core each side by side (2325 and 1853 s).
P="steps=11000 threads=1 demo_episodes=300 data=[$D] model.relative_slots=true"
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_d300_rest_no_state $P &
cogwam-rl --no-progress pretrain experiment=suite_tiny_action_only name=suite_tiny_d300_rest_action_only $P &
wait
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest_no_state gate=sync $E out=$R/no_state &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest_action_only gate=sync $E out=$R/action_only &
wait
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state out=$C/semantic_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,cogwam_event,cogwam_oracle_state] \
  baseline=no_state metric=ssr out=$C/semantic_ssr_noise0.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=$C/decomposition_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/oracle_state] names=[no_state,cogwam_oracle_state] baseline=no_state \
  out=$C/semantic_oracle_state_noise0.md
cogwam-rl compare evals=[$Q/no_state,$R/no_state,$Q/action_only,$R/action_only] \
  names=[no_state_rel,no_state_rest,action_mot_rel,action_mot_rest] baseline=no_state_rel out=$C/baselines_vs_rel_noise0.md
# Seeds 50-99.
S=$C/eval_noise0_seed50; E50="episodes=50 seed=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E50 out=$S/event
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E50 out=$S/oracle &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rest_no_state gate=sync $E50 out=$S/no_state &
wait
cogwam-rl compare evals=[$S/oracle,$S/event] names=[oracle,event] baseline=oracle metric=regen out=$C/regen_seed50_noise0.md
cogwam-rl compare evals=[$S/no_state,$S/event] names=[no_state,cogwam_event] baseline=no_state out=$C/semantic_seed50_noise0.md
Q50=results/suite_tiny_d300_rel/eval_noise0_seed50/event
cogwam-rl compare evals=[$Q50,$S/event] names=[d300_rel,d300_rest] baseline=d300_rel out=$C/vs_rel_seed50_noise0.md
python results/suite_tiny_d300_rel/idle_arm_probe.py $C $C/idle_arm_probe.md 30
