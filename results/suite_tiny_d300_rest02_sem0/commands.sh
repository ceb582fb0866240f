#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rest02_sem0 (2-core CPU machine, 2026-12-22, tasks v2): the
# recipe and data of results/suite_tiny_d300_rest02 with the semantic objective off (objective.lambda_sem=0)
# and scheduled sampling off (rho=[]: with no semantic loss the planner's own states would be noise). The
# model still reads the Semantic State; nothing trains its decision or generation heads, so it is evaluated
# with the true state only (oracle_state). The question: on fill_box the models with a Semantic State
# solve 30-38% with the true state, the model without one 76%. Is that the cost of the semantic objective
# on the shared encoder and planner, or of reading the state? The run took 6070 s with 2 threads; its first 21 min shared the cores with a CI run. The grasp probe
# ran beside the evaluation.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02        # the same 139,359 frames as rest02's (demos are seeded)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 90 s
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rest02_sem0 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true objective.lambda_sem=0 'rho=[]'
C=runs/suite_tiny_d300_rest02_sem0; S=results/suite_tiny_d300_rest02_sem0; R=$S/eval_noise0
Q=results/suite_tiny_d300_rest02; Q1=results/suite_tiny_d300_rest02_seed1; N=results/suite_tiny_d300_rest02_no_state
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
python results/suite_tiny_d300_rest02_no_state/fill_box_grasp_probe.py $S/fill_box_grasp_noise0.json 50 \
  $C/checkpoint:oracle_state &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$R/oracle_state
cogwam-rl compare evals=[$N/eval_noise0/sync,$Q/eval_noise0/oracle_state,$Q1/eval_noise0/oracle_state,$R/oracle_state] \
  names=[no_state,seed0,seed1,sem0] baseline=no_state out=$S/vs_no_state_oracle_state_noise0.md
cogwam-rl compare evals=[$Q/eval_noise0/oracle_state,$Q1/eval_noise0/oracle_state,$R/oracle_state] \
  names=[seed0,seed1,sem0] baseline=seed0 out=$S/vs_rest02_oracle_state_noise0.md
wait
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
