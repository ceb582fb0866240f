#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_sep (2-core CPU machine, 2026-12-22, tasks v2): the
# recipe and data of results/suite_tiny_d300_rest02 (lambda_sem=1, scheduled sampling as the recipe) with a
# separate semantic path (model.separate_semantic=true): the decision slot and the generation run in an
# encoder and planner of their own, trained by L_sem only, and the WORLD / ACTION queries in the usual
# encoder and planner, trained by the world and action losses only. The question: the weight sweep
# (results/lambda_sem_sweep.md) moves fill_box and sequence_press against each other because the semantic
# heads and the queries share one planner; does separating them keep both? The run had the machine to
# itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02        # the same 139,359 frames as rest02's (demos are seeded)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 133 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02_sep steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true
C=runs/suite_tiny_d300_rest02_sep; S=results/suite_tiny_d300_rest02_sep; R=$S/eval_noise0
Q=results/suite_tiny_d300_rest02; Q1=results/suite_tiny_d300_rest02_seed1; N=results/suite_tiny_d300_rest02_no_state
Z=results/suite_tiny_d300_rest02_sem0; P=results/suite_tiny_d300_rest02_sem01; T=results/suite_tiny_d300_rest02_sem03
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
cogwam-rl compare evals=[$N/eval_noise0/sync,$Q/eval_noise0/event,$Q1/eval_noise0/event,$P/eval_noise0/event,$T/eval_noise0/event,$R/event] \
  names=[no_state,sem1_seed0,sem1_seed1,sem01,sem03,separate] baseline=no_state out=$S/vs_no_state_noise0.md
cogwam-rl compare evals=[$Q/eval_noise0/event,$Q1/eval_noise0/event,$R/event] \
  names=[shared_seed0,shared_seed1,separate] baseline=shared_seed0 out=$S/vs_rest02_noise0.md
cogwam-rl compare evals=[$Q/eval_noise0/oracle_state,$Z/eval_noise0/oracle_state,$R/oracle_state] \
  names=[shared_seed0,sem0,separate] baseline=shared_seed0 out=$S/vs_shared_oracle_state_noise0.md
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
