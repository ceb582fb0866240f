#!/usr/bin/env bash
# The semantic path of a sequence_press checkpoint on the action stream of the fill_box one (graft.py), after
# the DAgger runs of 2026-12-25: phase2_fill3_lr5's action stream meets both state targets with the true
# state (fill_box 70, sequence_press 70, SSR 74.0) and loses sequence_press to its own planner (12 / 20);
# phase2_sem's and mix12000_sem's semantic paths read sequence_press right beside their own action streams
# (78 and 98). Both parents are separate_semantic, training seed 0, the same data, tokenizer and statistics.
# NOT a capped run: the model is made of two runs' halves, phase2_fill3_lr5 (55.4 min) and phase2_sem (59.4
# min) or mix12000_sem (57.7 min), about 113-115 min of training together. Written 2026-12-25 evening after
# the two event evaluations on seeds 0-49 (made first from /tmp, the same weights: the cache keys them by
# content); then the rest. Margins against phase2_fill3_lr5's own no-state model (the action stream's data
# and budget). Alone on the machine, one evaluation at a time.
set -euo pipefail
S=results/suite_tiny_v3_fill3; A=$S/phase2_fill3_lr5; B=phase2_fill3_lr5
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for sem in phase2_sem mix12000_sem; do
  N=graft_$sem; python $S/graft.py $S/$sem $A $S/$N/checkpoint
  for first in 0 50; do
    R=$S/eval_noise0_seed$first
    cogwam-rl --no-progress evaluate checkpoint=$S/$N gate=event $E seed=$first out=$R/${N}_event
    T=; TN=; [ $first = 0 ] && T=",$R/${B}_oracle_state" && TN=",${B}_true_state"
    cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/${sem}_event,$R/${N}_event$T] \
      names=[${B}_no_state,$B,$sem,$N$TN] baseline=${B}_no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
  done
done
N=graft_mix12000_sem; R=$S/eval_noise0_seed100
cogwam-rl --no-progress evaluate checkpoint=$S/$N gate=event $E seed=100 out=$R/${N}_event
Q=$S/select_seed100  # phase2_sem_seed100.sh, mix12000_sem.sh
cogwam-rl compare evals=[$Q/phase2_sem_event,$Q/mix12000_sem_event,$R/${N}_event] names=[phase2_sem,mix12000_sem,$N] \
  baseline=phase2_sem out=$S/$N/vs_phase2_sem_seed100_noise0.md
bash $S/gates.sh $S/$N $N
