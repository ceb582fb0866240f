#!/usr/bin/env bash
# Task weights sized by the budget each task needed (unweighted_s7000.sh: a task's SR tracks its batch-frames,
# steps x its physical share, across the weighted and unweighted runs): fill_box about 6000 (62 with
# fill_box x3 at 11000 steps), sequence_press about 2100 (60 unweighted at 11000, 10 and 0 at about 1320),
# handover about 1600 (90 at 1580, 56-60 at about 1000), fewer for drawer (92-100 at 960-1230) and stack (SR
# 0-2 everywhere), inside 12000 steps, the most that fit the 60-minute cap at this machine's 3.9 steps/s:
# task_weights={fill_box:1.8,drawer:0.5,stack:0.7} gives shares of about drawer 0.08, fill_box 0.49, handover
# 0.13, sequence_press 0.17, stack 0.12. Otherwise the recipe of commands.sh (separate_semantic, training seed
# 0, the same 300 demonstrations per task). The training had the machine to itself (2 threads; 2026-12-24
# night, 4.1-4.9 steps/s, 2764.2 s = 46.1 min); the evaluations ran after it, one at a time (201-235 s each).
# Its own no-state model: mix12000_no_state.sh.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=mix12000; C=runs/suite_tiny_v3_$N; W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N steps=12000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
U=results/suite_tiny_v3_sep_seed0/eval_noise0; UN=results/suite_tiny_v3_no_state/eval_noise0/sync
U50=results/suite_tiny_v3_sep_seed0/eval_noise0_seed50; UN50=results/suite_tiny_v3_sep_seed1/eval_noise0_seed50/no_state
for first in 0 50; do
  R=$S/eval_noise0_seed$first; UE=$U/event; NS=$UN; [ $first = 0 ] || { UE=$U50/event; NS=$UN50; }
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$NS,$R/${N}_event,$R/event,$UE] \
    names=[fill3_no_state,no_state,$N,fill3,unweighted] baseline=fill3_no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
