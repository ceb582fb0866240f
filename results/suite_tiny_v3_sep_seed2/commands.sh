#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_sep_seed2 (2-core CPU machine, 2026-12-23, tasks v3): the
# separate_semantic recipe of results/suite_tiny_v3_sep_seed0 and _seed1 with training seed 2, on the same
# v3 demonstrations: a third training seed, to see the seed-to-seed spread of the targets. The run had the
# machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_sep_seed2 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=2   # 2954.1 s
C=runs/suite_tiny_v3_sep_seed2; S=results/suite_tiny_v3_sep_seed2; R=$S/eval_noise0
N=results/suite_tiny_v3_no_state; P0=results/suite_tiny_v3_sep_seed0; P1=results/suite_tiny_v3_sep_seed1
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
cogwam-rl compare evals=[$P0/eval_noise0/event,$P1/eval_noise0/event,$R/event] names=[seed0,seed1,seed2] \
  baseline=seed0 out=$S/vs_seeds_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_noise0.md no_state=$N/eval_noise0/sync event=$R/event \
  oracle_state=$R/oracle_state sync=$R/sync
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
# the handover transfer in closed loop with the true state (probe of results/suite_tiny_v3_sep_seed0, 1 thread)
python $P0/handover_transfer_probe.py $S/handover_transfer_noise0.md 50 $S/checkpoint:oracle_state
