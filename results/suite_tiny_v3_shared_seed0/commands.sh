#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_shared_seed0 (2-core CPU machine, 2026-12-22, tasks v3): the
# paper's shared planner (no separate_semantic) with relative slots, training seed 0, on the v3
# demonstrations: the recipe of results/suite_tiny_d300_rest02 (tasks v2) on the v3 data, a second v3
# checkpoint beside results/suite_tiny_v3_sep_seed1, against the no-state model results/suite_tiny_v3_no_state.
# The run had 2 threads; for its first 8 minutes (about 1100 of 11000 steps) short test runs and probes
# shared the cores, later it had the machine to itself.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_shared_seed0 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true seed=0
C=runs/suite_tiny_v3_shared_seed0; S=results/suite_tiny_v3_shared_seed0; R=$S/eval_noise0
N=results/suite_tiny_v3_no_state; V2=results/suite_tiny_d300_rest02; P=results/suite_tiny_v3_sep_seed1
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
cogwam-rl compare evals=[$N/eval_noise0/sync,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
  baseline=no_state out=$S/vs_no_state_noise0.md
cogwam-rl compare evals=[$P/eval_noise0/event,$R/event] names=[separate_seed1,shared_seed0] \
  baseline=separate_seed1 out=$S/vs_separate_noise0.md
# the same recipe and seed on the v2 data (fill_box there is task v2: a different task on the same seeds)
cogwam-rl compare evals=[$V2/eval_noise0/event,$R/event] names=[v2_event,v3_event] baseline=v2_event \
  out=$S/vs_v2_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_noise0.md no_state=$N/eval_noise0/sync event=$R/event \
  oracle_state=$R/oracle_state sync=$R/sync
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
# the arms in closed loop and offline (probes of results/suite_tiny_v3_sep_seed1), then the decision table
python $P/fill_box_arm_probe.py $S/fill_box_arms_noise0.md 50 $S/checkpoint:oracle_state &
python $P/fill_box_offline_arms.py $S/fill_box_offline_arms.md $D 1024 $S/checkpoint
wait
