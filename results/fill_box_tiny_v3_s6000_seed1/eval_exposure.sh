#!/usr/bin/env bash
# What every exposure_*.sh here runs after its fine-tuning: the fine-tuned gate (`event`) on both seed sets
# (1 core each, side by side), compared against this checkpoint's event / oracle / true-state / no-state
# evaluations, and the run's checkpoint, config, history and plot copied here.
#     bash results/fill_box_tiny_v3_s6000_seed1/eval_exposure.sh FOLDER RUN_DIR NAME
# FOLDER: results/fill_box_tiny_v3_s6000_seed<t>, the pretrained checkpoint's folder.
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 FOLDER RUN_DIR NAME" >&2; exit 2; }
S=$1; P=$2; N=$3
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  cogwam-rl --no-progress evaluate checkpoint=$P/checkpoint gate=event $E seed=$first out=$S/eval_noise0_seed$first/$N &
done
wait
mkdir -p $S/$N/checkpoint
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/event,$R/$N,$R/oracle,$R/oracle_state,$R/no_state] \
    names=[event,$N,oracle,oracle_state,no_state] baseline=event out=$S/$N/vs_event_seed${first}_noise0.md
  cogwam-rl compare evals=[$R/no_state,$R/$N] names=[no_state,$N] baseline=no_state \
    out=$S/$N/vs_no_state_seed${first}_noise0.md
done
cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
