#!/usr/bin/env bash
# phase2.sh's second phase on another draw of the mix12000 recipe: SEED=1 continues mix12000_seed1 (44.4 min of
# training on 2026-12-25; with 2000 more steps inside the 60-minute cap). The same weights, steps, learning
# rates and rho as phase2.sh, the training seed SEED in both phases. Against phase2.sh's no-state model (the
# recipe's one no-state model, as pooled.py pools the mix12000 draws) and against its own first phase. One job
# at a time; SEED=2 (59.3 min in its first phase) would pass the cap and is not run. SEED=1 ran to the seeds 50-99
# compare; its oracle / sync evaluations at the end were stopped for time (phase2_fill3.sh ran instead) and run
# after phase2_fill3.sh with this script's last seven lines, unchanged.
set -euo pipefail
SEED=${SEED:?set SEED=1}
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_fill3; N=phase2_seed$SEED; C=runs/suite_tiny_v3_$N
W='task_weights={fill_box:2.5,drawer:0.3,stack:0.3,handover:0.6}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N init=$S/mix12000_seed$SEED/checkpoint \
  model.separate_semantic=true rho=[[0.0,0.5],[1.0,0.5]] steps=2000 threads=2 demo_episodes=300 data=[$D] \
  model.relative_slots=true seed=$SEED optim.lr_planner=2e-4 optim.lr_queries=2e-4 optim.lr_world_action=2e-4 "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/phase2_no_state,$R/${N}_event,$R/mix12000_seed${SEED}_event] \
    names=[phase2_no_state,$N,mix12000_seed$SEED] baseline=phase2_no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
