#!/usr/bin/env bash
# Action-side DAgger on sequence_press alone (2026-12-25, after phase2_fill3.sh at two learning rates left it at
# 12-14): exposure_all.sh's run (algo=exposure algo.train=all algo.decision_labels=stage, the default beta
# 0.5 -> 0, 16 iterations x 360 replanning steps, lr 1e-4, noise 0) on the fill_box-weighted checkpoint
# (sep_seed0 here, 35.9 min of training), with every env rolling out sequence_press (tasks=[sequence_press])
# while the offline half of each batch rehearses all five tasks' demonstrations (algo.demo_tasks, new). The
# question: does correcting the wrong first arm on-policy teach sequence_press without pulling the others off,
# as exposure_all.sh's five-task rollouts did (handover 60 -> 0)? Then event on both seed sets against the
# first phase's no-state model, and the gates on seeds 0-49. One job at a time, the machine to itself.
# Ran to the seeds 50-99 compare (545.0 s of fine-tuning); the gate evaluations below were stopped for time once
# sequence_press had come out at 0 / 4, and were not run.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=exposure_press; P=runs/suite_tiny_v3_fill3_$N
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep_seed0 tasks=[sequence_press] \
  algo.demo_tasks=[sequence_press,fill_box,drawer,stack,handover] algo.train=all algo.decision_labels=stage \
  algo.data=[$D] algo.iterations=16 algo.lr=1e-4 noise_scale=0 threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/exposure_all_event,$R/${N}_event] \
    names=[no_state,fill3,fill3_exposure_all,fill3_$N] baseline=no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $P $N
