#!/usr/bin/env bash
# DAgger for the whole policy on the fill_box-weighted checkpoint (sep_seed0), after press_errors.md showed
# sequence_press lost on the action side (a wrong first arm, failed presses): `algo=exposure algo.train=all
# algo.decision_labels=stage`, all five tasks (10 envs, 2 per task), the default beta schedule (the expert
# executes a chunk with probability 0.5 falling linearly to 0), every visited decision point labelled with the
# expert's chunk from that state and the sim's truth; half on-policy, half unweighted demonstration samples.
# 16 iterations x 360 replanning steps, noise 0, 2 threads, alone. Then event on both seed sets.
# LR (default 1e-4, the exposure default): `LR=3e-5 bash results/suite_tiny_v3_fill3/exposure_all.sh` writes
# exposure_all_lr3e-5/ (run after 1e-4 fell to SR 27.6).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
LR=${LR:-1e-4}; N=exposure_all; [ "$LR" = 1e-4 ] || N=exposure_all_lr$LR
S=results/suite_tiny_v3_fill3; P=runs/suite_tiny_v3_fill3_$N
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep_seed0 algo.train=all \
  algo.decision_labels=stage algo.data=[$D] algo.iterations=16 algo.lr=$LR noise_scale=0 threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/${N}_event] names=[no_state,fill3,fill3_$N] \
    baseline=no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
