#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_sep_seed1 (2-core CPU machine, 2026-12-22, tasks v2):
# results/suite_tiny_d300_rest02_sep (model.separate_semantic=true on the rest02 data and recipe) with
# training seed 1 instead of 0. The question: sequence_press with the true state went 96, 38, 62, 12, 86
# and 8 over the six runs of this data; is the separate path's 8 the setting or the seed? The run had the
# machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02        # the same 139,359 frames as rest02's (demos are seeded)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 129 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02_sep_seed1 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=1
C=runs/suite_tiny_d300_rest02_sep_seed1; S=results/suite_tiny_d300_rest02_sep_seed1; R=$S/eval_noise0
Q=results/suite_tiny_d300_rest02; Q1=results/suite_tiny_d300_rest02_seed1; N=results/suite_tiny_d300_rest02_no_state
P=results/suite_tiny_d300_rest02_sep
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E out=$R/oracle &
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$R/sync &
wait
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$S/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$S/regen_noise0.md
cogwam-rl compare evals=[$N/eval_noise0/sync,$P/eval_noise0/event,$R/event] names=[no_state,separate_seed0,separate_seed1] \
  baseline=no_state out=$S/vs_no_state_noise0.md
cogwam-rl compare evals=[$P/eval_noise0/event,$R/event,$Q/eval_noise0/event,$Q1/eval_noise0/event] \
  names=[separate_seed0,separate_seed1,shared_seed0,shared_seed1] baseline=separate_seed0 out=$S/seeds_noise0.md
cogwam-rl compare evals=[$P/eval_noise0/oracle_state,$R/oracle_state,$Q/eval_noise0/oracle_state,$Q1/eval_noise0/oracle_state] \
  names=[separate_seed0,separate_seed1,shared_seed0,shared_seed1] baseline=separate_seed0 out=$S/seeds_oracle_state_noise0.md
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
# Seeds 50-99 (the seeds 0-49 results met every event target but fill_box; is that the seeds?).
T=$S/eval_noise0_seed50; E50="episodes=50 seed=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E50 out=$T/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E50 out=$T/oracle &
wait
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E50 out=$T/sync &
cogwam-rl --no-progress evaluate checkpoint=$N/checkpoint gate=sync $E50 out=$T/no_state &
wait
cogwam-rl compare evals=[$T/sync,$T/event,$T/oracle] names=[sync,event,oracle] baseline=sync out=$S/gates_seed50_noise0.md
cogwam-rl compare evals=[$T/oracle,$T/event] names=[oracle,event] baseline=oracle metric=regen out=$S/regen_seed50_noise0.md
cogwam-rl compare evals=[$T/no_state,$T/event] names=[no_state,separate_seed1] baseline=no_state out=$S/vs_no_state_seed50_noise0.md
