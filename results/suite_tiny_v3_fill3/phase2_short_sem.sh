#!/usr/bin/env bash
# The cap split the other way between the two corrections of the first mix12000 draw (2764.2 s = 46.1 min):
# phase2_sem spent 9.9 min on the second imitation phase (2000 steps) and 3.4 min on 4 iterations of
# semantic-path DAgger (SSR 69.8 / 70.0 / 69.3, sequence_press 78 where the true state gives 94);
# mix12000_sem spent 11.6 min on 15 iterations alone (sequence_press 98, but handover stays at 46, an
# action-side loss that the second phase repaired; SSR 67.0). Here: phase2.sh's second phase for 1500 steps
# (about 8 min at this day's 3.2-3.4 steps/s), then 6 iterations x 240 updates of phase2_sem.sh's DAgger
# (about 5 min): about 59 min in all. Its no-state model is not retrained (time); the state targets are
# read against phase2's no-state model (the same second phase for 2000 steps) and mix12000's. Written
# 2026-12-25 afternoon after mix12000_sem, before it ran; every seed set reported (0-49, 50-99, 100-149).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=phase2_short; C=runs/suite_tiny_v3_$N; M=phase2_short_sem; P=runs/suite_tiny_v3_fill3_$M
W='task_weights={fill_box:2.5,drawer:0.3,stack:0.3,handover:0.6}'
P2="steps=1500 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=0 optim.lr_planner=2e-4"
P2="$P2 optim.lr_queries=2e-4 optim.lr_world_action=2e-4"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N init=$S/mix12000/checkpoint \
  model.separate_semantic=true rho=[[0.0,0.5],[1.0,0.5]] $P2 "$W"
mkdir -p $S/$N && cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
cogwam-rl --no-progress finetune algo=exposure checkpoint=$C algo.train=semantic algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=6 algo.updates=240 noise_scale=0 threads=2 out=$P
mkdir -p $S/$M/checkpoint && cp $P/checkpoint/* $S/$M/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$M/ && cp $P/plots/exposure.png $S/$M/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${M}_event
  cogwam-rl compare evals=[$R/phase2_no_state,$R/mix12000_no_state,$R/phase2_sem_event,$R/${M}_event] \
    names=[phase2_no_state,mix12000_no_state,phase2_sem,$M] baseline=phase2_no_state \
    out=$S/$M/vs_no_state_seed${first}_noise0.md
done
R=$S/select_seed100
cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=100 out=$R/${M}_event
cogwam-rl compare evals=[$R/phase2_sem_event,$R/${M}_event] names=[phase2_sem,$M] baseline=phase2_sem \
  out=$S/$M/vs_phase2_sem_seed100_noise0.md
bash $S/gates.sh $P $M
