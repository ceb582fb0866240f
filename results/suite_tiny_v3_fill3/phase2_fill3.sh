#!/usr/bin/env bash
# The mirror of phase2.sh, written after its seeds 0-99: the one suite checkpoint that meets fill_box
# (sep_seed0 here, task_weights={fill_box:3}: fill_box 62 / 56, sequence_press 10 / 6; 2156.3 s = 35.9 min of
# training on 2026-12-24) continued for 4000 steps with sequence_press weighted up and fill_box kept high:
# task_weights={sequence_press:2.5,fill_box:2,drawer:0.3,stack:0.3,handover:0.8} (physical shares about drawer
# 0.04, fill_box 0.46, handover 0.09, sequence_press 0.36, stack 0.05: 1440 sequence_press frames, above the
# ~1300 under which no v3 run solves it), otherwise phase2.sh's second phase (peak 2e-4, rho 0.5, seed 0);
# 35.9 min + about 20 min stays inside the 60-minute cap. Its no-state model (no_state here, the same weights'
# first phase) gets the same second phase. One job at a time, the machine to itself.
# LR=5e-4 STEPS=3000 N=phase2_fill3_lr5 W=... (2026-12-25, written after the run above; see the last lines):
# the same second phase at the first phase's peak learning rate (does a larger step re-teach sequence_press?).
# This day's machine runs 2.25 steps/s (3.15 for the run above), so 4000 steps would take about 30 min, past
# the 60-minute cap with the first phase's 35.9; 3000 steps (about 22 min) fit, and sequence_press:3.5
# (shares about 0.04 / 0.41 / 0.08 / 0.44 / 0.04) keeps its frames at about 1330 (the run above: 1440).
set -euo pipefail
LR=${LR:-2e-4}; STEPS=${STEPS:-4000}
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_fill3; N=${N:-phase2_fill3}; C=runs/suite_tiny_v3_$N; B=runs/suite_tiny_v3_${N}_no_state
W=${W:-'task_weights={sequence_press:2.5,fill_box:2,drawer:0.3,stack:0.3,handover:0.8}'}
P2="steps=$STEPS threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=0 optim.lr_planner=$LR"
P2="$P2 optim.lr_queries=$LR optim.lr_world_action=$LR"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N init=$S/sep_seed0/checkpoint \
  model.separate_semantic=true rho=[[0.0,0.5],[1.0,0.5]] $P2 "$W"
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_${N}_no_state \
  init=$S/no_state/checkpoint $P2 "$W"
for run in $N ${N}_no_state; do
  src=runs/suite_tiny_v3_$run
  mkdir -p $S/$run/checkpoint && cp $src/checkpoint/* $S/$run/checkpoint/
  cp $src/{config.yaml,summary.json} $S/$run/ && cp $src/plots/training.png $S/$run/
done
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl --no-progress evaluate checkpoint=$B gate=sync $E seed=$first out=$R/${N}_no_state
  cogwam-rl compare evals=[$R/${N}_no_state,$R/${N}_event,$R/no_state,$R/event] \
    names=[${N}_no_state,$N,fill3_no_state,fill3] baseline=${N}_no_state \
    out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
# The run at the first phase's learning rate:
# LR=5e-4 STEPS=3000 N=phase2_fill3_lr5 \
#   W='task_weights={sequence_press:3.5,fill_box:2,drawer:0.3,stack:0.3,handover:0.8}' bash $0
