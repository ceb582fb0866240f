#!/usr/bin/env bash
# A second variant of the second phase, written after phase2.sh's seeds 0-99 were seen (phase2: SSR 68.8 / 67.7,
# handover 72 / 60 against its no-state model's 82 / 82, fill_box not lifted): phase2b = the same second phase
# (init from mix12000, 2000 steps, peak 2e-4, rho 0.5, seed 0) with handover weighted back up,
# task_weights={fill_box:2.0,drawer:0.3,stack:0.5,handover:1.3} (shares drawer 0.05, fill_box 0.53, handover
# 0.17, sequence_press 0.17, stack 0.09). Because the variant was chosen after looking, the choice between
# phase2 and phase2b is made on evaluation seeds 100-149, which no report uses: the larger mean SSR of `event`
# over the five tasks (the target it chases), ties to phase2. The chosen one is reported on seeds 0-99
# (phase2.sh for phase2; phase2b_report.sh for phase2b). One job at a time.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_fill3; N=phase2b; C=runs/suite_tiny_v3_$N
W='task_weights={fill_box:2.0,drawer:0.3,stack:0.5,handover:1.3}'
P2="steps=2000 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=0 optim.lr_planner=2e-4"
P2="$P2 optim.lr_queries=2e-4 optim.lr_world_action=2e-4"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N init=$S/mix12000/checkpoint \
  model.separate_semantic=true rho=[[0.0,0.5],[1.0,0.5]] $P2 "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0 seed=100"
R=$S/select_seed100   # the selection seeds of mix12000_select.sh
for run in phase2 phase2b; do
  cogwam-rl --no-progress evaluate checkpoint=$S/$run gate=event $E out=$R/${run}_event
done
cogwam-rl compare evals=[$R/phase2_event,$R/phase2b_event] names=[phase2,phase2b] baseline=phase2 \
  out=$S/phase2b/select_seed100_noise0.md
