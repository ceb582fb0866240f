#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_seed1 (2-core CPU machine, 2026-12-19, tasks v2): the
# recipe and data of results/suite_tiny_d300_rest02 with training seed 1 instead of 0. The question: how
# far does a per-task SR move between two training runs of one recipe? It sizes what one run per data set
# can show (results/suite_tiny_d300_close). The run had the machine to itself (2 threads): 2151 s.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02        # the same 139,359 frames as rest02's (demos are seeded)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 90 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02_seed1 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true seed=1
C=runs/suite_tiny_d300_rest02_seed1; S=results/suite_tiny_d300_rest02_seed1; R=$S/eval_noise0
Q=results/suite_tiny_d300_rest02/eval_noise0; K=results/suite_tiny_d300_close/eval_noise0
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
cogwam-rl compare evals=[$Q/event,$R/event,$K/event] names=[seed0,seed1,close] baseline=seed0 out=$S/seeds_noise0.md
cogwam-rl compare evals=[$Q/oracle_state,$R/oracle_state,$K/oracle_state] names=[seed0,seed1,close] baseline=seed0 \
  out=$S/seeds_oracle_state_noise0.md
cogwam-rl compare evals=[$R/event,$K/event] names=[seed1,close] baseline=seed1 out=$S/close_vs_seed1_noise0.md
