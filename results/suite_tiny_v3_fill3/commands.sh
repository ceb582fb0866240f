#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_fill3 (2-core CPU machine, 2026-12-24, tasks v3): the best suite
# recipe (results/suite_tiny_v3_sep_seed0: separate_semantic, training seed 0, 11000 steps, the same 300
# demonstrations per task) with fill_box's frames drawn three times as often (task_weights={fill_box:3}:
# physical batch share 0.29 -> 0.55), and the no-state model on the same data, weights and budget. Why:
# fill_box is the one target no suite run meets (sep_seed0: 18 vs the no-state model's 22), while fill_box
# trained alone for 6000 steps meets it on 3 of 8 evaluations (+25.0 [+18.8, +31.2] pooled): 0.55 x 11000
# is about 6000 steps' worth of fill_box frames. Each run had the machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_sep_seed0 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W"
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_fill3_no_state steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true "$W"
C=runs/suite_tiny_v3_fill3_sep_seed0; B=runs/suite_tiny_v3_fill3_no_state
for run in sep_seed0:$C no_state:$B; do
  mkdir -p $S/${run%%:*}/checkpoint && cp ${run#*:}/checkpoint/* $S/${run%%:*}/checkpoint/
  cp ${run#*:}/{config.yaml,summary.json} $S/${run%%:*}/ && cp ${run#*:}/plots/training.png $S/${run%%:*}/
done
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/event
  cogwam-rl --no-progress evaluate checkpoint=$B gate=sync $E seed=$first out=$R/no_state
  cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,event] baseline=no_state \
    out=$S/vs_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
for gate in oracle oracle_state sync; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=$gate $E out=$R/$gate
done
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$S/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$S/regen_noise0.md
U=results/suite_tiny_v3_sep_seed0/eval_noise0; N=results/suite_tiny_v3_no_state/eval_noise0
cogwam-rl compare evals=[$U/event,$R/event,$N/sync,$R/no_state] names=[unweighted,fill3,unweighted_no_state,fill3_no_state] \
  baseline=unweighted out=$S/vs_unweighted_noise0.md
