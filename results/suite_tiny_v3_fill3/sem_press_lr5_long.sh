#!/usr/bin/env bash
# sem_press_lr5.sh continued past the 60-minute cap, as a diagnostic only (it cannot count for the targets):
# does a longer semantic-path correction close the gap between phase2_fill3_lr5's own states (sequence_press
# 12-20) and the true state (70)? A copy of the 7-iteration run resumed (resume=true) to 24 iterations, the
# length of exposure_sem.sh; then event on both seed sets. 2026-12-25, alone.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_fill3; N=lr5_sem_press_long; P=runs/suite_tiny_v3_fill3_$N; B=phase2_fill3_lr5
rm -rf $P && cp -r runs/suite_tiny_v3_fill3_lr5_sem_press $P
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/$B tasks=[sequence_press] \
  algo.demo_tasks=[sequence_press,fill_box,drawer,stack,handover] algo.train=semantic algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=24 noise_scale=0 threads=2 out=$P resume=true
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/lr5_sem_press_event,$R/${N}_event] \
    names=[${B}_no_state,$B,lr5_sem_press,$N] baseline=${B}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
