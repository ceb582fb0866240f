#!/usr/bin/env bash
# The semantic path of the unweighted run with the action stream of the fill_box-weighted one (graft.py):
# results/suite_tiny_v3_sep_seed0's sem_encoder + sem_planner (sequence_press semantic accuracy 91.5) and
# results/suite_tiny_v3_fill3/sep_seed0's action stream (fill_box 62, true state 66; sequence_press with the
# true state 60, but 10 with its own planner, semantic accuracy 58.5). Both separate_semantic, training seed 0,
# the same data, tokenizer and 11000 steps; the model task_weights_semantic=false stands for, made of two runs.
# Against the weighted no-state model (the action stream's data weights) and the unweighted one. Evaluations
# one at a time, 10 workers on 1 thread, alone.
set -euo pipefail
S=results/suite_tiny_v3_fill3; N=graft; C=$S/$N
python $S/graft.py results/suite_tiny_v3_sep_seed0 $S/sep_seed0 $C/checkpoint
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
U0=results/suite_tiny_v3_no_state/eval_noise0/sync  # seeds 50-99: run in results/suite_tiny_v3_sep_seed1
U50=results/suite_tiny_v3_sep_seed1/eval_noise0_seed50/no_state
for first in 0 50; do
  R=$S/eval_noise0_seed$first; [ $first = 0 ] && U=$U0 || U=$U50
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/${N}_event] names=[no_state,fill3,$N] \
    baseline=no_state out=$C/vs_no_state_seed${first}_noise0.md
  cogwam-rl compare evals=[$U,$R/${N}_event] names=[unweighted_no_state,$N] \
    baseline=unweighted_no_state out=$C/vs_unweighted_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
for gate in oracle sync; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=$gate $E out=$R/${N}_$gate
done
cogwam-rl compare evals=[$R/${N}_sync,$R/${N}_event,$R/${N}_oracle,$R/oracle_state] \
  names=[sync,event,oracle,oracle_state] baseline=sync out=$C/gates_noise0.md
cogwam-rl compare evals=[$R/${N}_oracle,$R/${N}_event,$R/${N}_sync] names=[oracle,event,sync] baseline=oracle \
  metric=regen out=$C/regen_noise0.md
