#!/usr/bin/env bash
# What every run script here ends with: the checkpoint's `oracle` and `sync` gates on evaluation seeds 0-49
# (beside its `event` evaluation, which the script has already made), compared with `event` on SR
# (gates_noise0.md) and on regenerations per episode (regen_noise0.md).
#     bash results/suite_tiny_v3_fill3/gates.sh CHECKPOINT NAME
# CHECKPOINT: a run or checkpoint folder; NAME: the run's name here (eval_noise0_seed0/NAME_{event,oracle,sync},
# tables in results/suite_tiny_v3_fill3/NAME/).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 CHECKPOINT NAME" >&2; exit 2; }
C=$1; N=$2; S=results/suite_tiny_v3_fill3; R=$S/eval_noise0_seed0
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
[ -f "$R/${N}_event/metrics.json" ] || { echo "$0: no event evaluation at $R/${N}_event" >&2; exit 2; }
for gate in oracle sync; do
  cogwam-rl --no-progress evaluate checkpoint=$C gate=$gate $E out=$R/${N}_$gate
done
mkdir -p $S/$N
cogwam-rl compare evals=[$R/${N}_sync,$R/${N}_event,$R/${N}_oracle] names=[sync,event,oracle] baseline=sync \
  out=$S/$N/gates_noise0.md
cogwam-rl compare evals=[$R/${N}_oracle,$R/${N}_event,$R/${N}_sync] names=[oracle,event,sync] baseline=oracle \
  metric=regen out=$S/$N/regen_noise0.md
