#!/usr/bin/env bash
# A second training phase (pretrain init=, new): the first mix12000 draw (results/suite_tiny_v3_fill3/mix12000:
# sequence_press 70 / 60, fill_box 42 / 32 on seeds 0-49 / 50-99; 2764.2 s = 46.1 min of training) continued
# for 2000 steps with fill_box weighted up and sequence_press kept at its share: task_weights={fill_box:2.5,
# drawer:0.3,stack:0.3,handover:0.6} (physical shares drawer 0.05, fill_box 0.66, handover 0.08,
# sequence_press 0.165, stack 0.05; phase 1: 0.08 / 0.49 / 0.13 / 0.17 / 0.12), a fresh cosine at a peak of
# 2e-4 for every part (phase 1: 5e-4), rho held at phase 1's last value 0.5, seed 0. Its own no-state model
# gets the same second phase from mix12000_no_state (same weights, steps and learning rates). Fixed before
# either ran; the two phases together must stay inside the 60-minute cap (phase 2 <= 13.9 min). One job at a
# time, the machine to itself; evaluations 10 workers on 1 thread.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=phase2; C=runs/suite_tiny_v3_$N; B=runs/suite_tiny_v3_${N}_no_state
W='task_weights={fill_box:2.5,drawer:0.3,stack:0.3,handover:0.6}'
P2="steps=2000 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=0 optim.lr_planner=2e-4"
P2="$P2 optim.lr_queries=2e-4 optim.lr_world_action=2e-4"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N init=$S/mix12000/checkpoint \
  model.separate_semantic=true rho=[[0.0,0.5],[1.0,0.5]] $P2 "$W"
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_${N}_no_state \
  init=$S/mix12000_no_state/checkpoint $P2 "$W"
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
  cogwam-rl compare evals=[$R/${N}_no_state,$R/${N}_event,$R/mix12000_no_state,$R/mix12000_event] \
    names=[${N}_no_state,$N,mix12000_no_state,mix12000] baseline=${N}_no_state \
    out=$S/$N/vs_own_no_state_seed${first}_noise0.md
  cogwam-rl compare evals=[$R/mix12000_event,$R/${N}_event] names=[mix12000,$N] baseline=mix12000 \
    out=$S/$N/vs_phase1_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
