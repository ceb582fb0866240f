#!/usr/bin/env bash
# results/suite_tiny_v3_fill3 (commands.sh there) with sequence_press weighted as well:
# task_weights={fill_box:3,sequence_press:3} on both batches, training seed 0, the same data and 11000 steps.
# Why: over training seeds 0-2 the fill_box weights gain fill_box +20.0 [+12, +28] over the unweighted runs
# and lose sequence_press -36.0 [-44, -29] (pooled_training_seeds.md), sequence_press's share of the batches
# falling from about 0.19 to 0.12: does weighting it back keep both? No no-state model of its own (its
# fill_box and sequence_press are 16-22 and 0-6 with and without the fill_box weights; press3_no_state.sh adds one): against the
# fill_box-weighted one, on the same evaluation seeds. The machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3,sequence_press:3}'
C=runs/suite_tiny_v3_fill3_press3_seed0
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_press3_seed0 steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W"
mkdir -p $S/press3_seed0/checkpoint && cp $C/checkpoint/* $S/press3_seed0/checkpoint/
cp $C/{config.yaml,summary.json} $S/press3_seed0/ && cp $C/plots/training.png $S/press3_seed0/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/press3_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/press3_event] names=[no_state,fill3,fill3_press3] \
    baseline=no_state out=$S/press3_vs_no_state_seed${first}_noise0.md
done
U=results/suite_tiny_v3_sep_seed0/eval_noise0; N=results/suite_tiny_v3_no_state/eval_noise0; R=$S/eval_noise0_seed0
cogwam-rl compare evals=[$N/sync,$U/event,$R/event,$R/press3_event] \
  names=[unweighted_no_state,unweighted,fill3,fill3_press3] baseline=unweighted_no_state \
  out=$S/press3_vs_unweighted_noise0.md
