#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_sem03 (2-core CPU machine, 2026-12-22, tasks v2): the
# recipe and data of results/suite_tiny_d300_rest02 with the semantic objective at 0.3 of its weight
# (objective.lambda_sem=0.3), scheduled sampling as the recipe (the paper's ramp). The question: at 1.0 the
# planner keeps the colour order (sequence_press 60, seed 0) and loses fill_box (30); at 0.1 the reverse
# (6 and 72, results/suite_tiny_d300_rest02_sem01). Does a weight between keep both? The run had the
# machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02        # the same 139,359 frames as rest02's (demos are seeded)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 90 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02_sem03 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true objective.lambda_sem=0.3
C=runs/suite_tiny_d300_rest02_sem03; S=results/suite_tiny_d300_rest02_sem03; R=$S/eval_noise0
Q=results/suite_tiny_d300_rest02; Q1=results/suite_tiny_d300_rest02_seed1; N=results/suite_tiny_d300_rest02_no_state
Z=results/suite_tiny_d300_rest02_sem0; P=results/suite_tiny_d300_rest02_sem01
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
cogwam-rl compare evals=[$N/eval_noise0/sync,$Q/eval_noise0/event,$Q1/eval_noise0/event,$P/eval_noise0/event,$R/event] \
  names=[no_state,sem1_seed0,sem1_seed1,sem01,sem03] baseline=no_state out=$S/vs_no_state_noise0.md
cogwam-rl compare evals=[$Q/eval_noise0/event,$Q1/eval_noise0/event,$P/eval_noise0/event,$R/event] \
  names=[sem1_seed0,sem1_seed1,sem01,sem03] baseline=sem1_seed0 out=$S/vs_rest02_noise0.md
cogwam-rl compare evals=[$Q/eval_noise0/oracle_state,$Z/eval_noise0/oracle_state,$P/eval_noise0/oracle_state,$R/oracle_state] \
  names=[sem1_seed0,sem0,sem01,sem03] baseline=sem1_seed0 out=$S/vs_lambda_sem_oracle_state_noise0.md
python results/lambda_sem_sweep.py results/lambda_sem_sweep       # the figure and table of every weight
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
