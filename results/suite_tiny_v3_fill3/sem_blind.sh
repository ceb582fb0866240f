#!/usr/bin/env bash
# The fill_box-weighted recipe (commands.sh: separate_semantic, task_weights={fill_box:3}, training seed 0,
# 11000 steps, the same data) with model.sem_relative_slots=false: the semantic path reads zeros in place of
# the relative slot features (where each gripper is from each object), the action stream reads them as before.
# Why (press_errors.md): on sequence_press the weighted action stream moves the wrong arm first in 15 of 50
# episodes, and the planner, unweighted or not, then names that arm (14-15 `arm` errors); the unweighted run's
# action stream never does (50 of 50), and it solves 60. The parameters are drawn as in sep_seed0; the no-state
# model is the weighted one of commands.sh (it has no semantic path). The machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3}'; N=sem_blind; C=runs/suite_tiny_v3_fill3_$N
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_$N steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true \
  model.sem_relative_slots=false seed=0 "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/${N}_event] names=[no_state,fill3,fill3_$N] \
    baseline=no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
for gate in oracle sync oracle_state; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=$gate $E out=$R/${N}_$gate
done
cogwam-rl compare evals=[$R/${N}_sync,$R/${N}_event,$R/${N}_oracle,$R/${N}_oracle_state] \
  names=[sync,event,oracle,oracle_state] baseline=sync out=$S/$N/gates_noise0.md
cogwam-rl compare evals=[$R/${N}_oracle,$R/${N}_event,$R/${N}_sync] names=[oracle,event,sync] baseline=oracle \
  metric=regen out=$S/$N/regen_noise0.md
python $S/press_errors.py $S/$N/press_errors.md 50 $C/checkpoint:event
