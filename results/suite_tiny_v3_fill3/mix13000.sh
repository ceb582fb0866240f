#!/usr/bin/env bash
# mix12000.sh with `handover` weighted up and 1000 more steps. mix12000 met `sequence_press` (70) and missed
# `fill_box` (42) and SSR (65.0), with `handover` at 46 from about 1600 frames where the unweighted run got 90
# from about 1590; here handover x1.3 and 13000 steps (the most that fit the 60-minute cap at this machine's
# 4.1-4.4 steps/s of 2026-12-25) give about 6100 fill_box, 2100 handover and 2100 sequence_press frames.
# Otherwise the recipe of mix12000.sh (separate_semantic, training seed 0, the same 300 demonstrations per
# task). The training had the machine to itself (2 threads; 2026-12-25, 4.1-4.7 steps/s, 3073.1 s = 51.2 min);
# the evaluations ran after it, one at a time (148-185 s each).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=mix13000; C=runs/suite_tiny_v3_$N
W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7,handover:1.3}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N steps=13000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
U=results/suite_tiny_v3_sep_seed0/eval_noise0; UN=results/suite_tiny_v3_no_state/eval_noise0/sync
U50=results/suite_tiny_v3_sep_seed0/eval_noise0_seed50; UN50=results/suite_tiny_v3_sep_seed1/eval_noise0_seed50/no_state
for first in 0 50; do
  R=$S/eval_noise0_seed$first; UE=$U/event; NS=$UN; [ $first = 0 ] || { UE=$U50/event; NS=$UN50; }
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/mix12000_no_state,$NS,$R/${N}_event,$R/mix12000_event,$R/event,$UE] \
    names=[fill3_no_state,mix12000_no_state,no_state,$N,mix12000,fill3,unweighted] baseline=fill3_no_state \
    out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
