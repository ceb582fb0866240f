#!/usr/bin/env bash
# A second training seed of results/suite_tiny_v3_fill3 (commands.sh there): the same weighted recipe
# (task_weights={fill_box:3}) with training seed 1, against the same no-state model (no_state/, the same
# data, weights and budget). Why: training seed 0 meets the fill_box target in the suite (+46.0) but
# sequence_press falls to 10 (60 unweighted), and which of the unweighted seeds reads the colour order is
# a matter of the seed (60, 46, 16 for seeds 0-2). The machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3}'; C=runs/suite_tiny_v3_fill3_sep_seed1
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_sep_seed1 steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=1 "$W"
mkdir -p $S/sep_seed1/checkpoint && cp $C/checkpoint/* $S/sep_seed1/checkpoint/
cp $C/{config.yaml,summary.json} $S/sep_seed1/ && cp $C/plots/training.png $S/sep_seed1/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/event_seed1
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/event_seed1] names=[no_state,event_seed0,event_seed1] \
    baseline=no_state out=$S/seed1_vs_no_state_seed${first}_noise0.md
done
