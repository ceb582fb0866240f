#!/usr/bin/env bash
# results/suite_tiny_v3_fill3 (commands.sh there) on another training seed: the same recipe (separate_semantic,
# task_weights={fill_box:3} on both batches, 11000 steps, the same 300 demonstrations per task), training seed
# SEED (1 or 2): `SEED=2 bash results/suite_tiny_v3_fill3/seed.sh`. Why: the fill_box target was met by one
# training run only (seed 0: +46.0 [+30, +60]), while runs of one recipe have differed by up to 20 points of SR
# across training seeds; and sequence_press fell to 10 there. Against the same no-state model (no_state/,
# weighted alike) and the unweighted run of the same training seed (results/suite_tiny_v3_sep_seed<SEED>), on
# the same evaluation seeds. The machine to itself (2 threads).
set -euo pipefail
T=${SEED:?set SEED to the training seed, 1 or 2}
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; W='task_weights={fill_box:3}'; C=runs/suite_tiny_v3_fill3_sep_seed${T}
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_fill3_sep_seed${T} steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=${T} "$W"
mkdir -p $S/sep_seed${T}/checkpoint && cp $C/checkpoint/* $S/sep_seed${T}/checkpoint/
cp $C/{config.yaml,summary.json} $S/sep_seed${T}/ && cp $C/plots/training.png $S/sep_seed${T}/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/seed${T}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/seed${T}_event] names=[no_state,fill3_seed0,fill3_seed${T}] \
    baseline=no_state out=$S/seed${T}_vs_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$R/seed${T}_oracle_state
U=results/suite_tiny_v3_sep_seed${T}/eval_noise0
cogwam-rl compare evals=[$U/event,$R/seed${T}_event,$U/oracle_state,$R/seed${T}_oracle_state] \
  names=[unweighted,fill3,unweighted_true_state,fill3_true_state] baseline=unweighted \
  out=$S/seed${T}_vs_unweighted_noise0.md
