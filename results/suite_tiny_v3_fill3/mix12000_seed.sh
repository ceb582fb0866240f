#!/usr/bin/env bash
# mix12000.sh on another training seed, SEED: `SEED=1 bash results/suite_tiny_v3_fill3/mix12000_seed.sh`.
# The same weights (task_weights={fill_box:1.8,drawer:0.5,stack:0.7}), 12000 steps, data and recipe. Why:
# mix13000.sh (handover x1.3, 13000 steps, seed 0) lost sequence_press (16) with the ~2100 frames that gave 70
# in mix12000, so more seeds of the mix12000 recipe itself tell the recipe from the run (seeds 0-2 pooled by
# `python results/suite_tiny_v3_fill3/pooled.py OUT.md --recipe mix12000`). Each training had the machine to
# itself (2 threads), the evaluations ran after it. Seed 1: 2026-12-25, 4.6-5.1 steps/s, 2663.5 s = 44.4 min;
# evaluations 196-202 s each (the sync one, rerun after a machine restart from the committed checkpoint,
# 399.3 s beside a demonstrations run). Seed 2: later that day, 2.6-3.6 steps/s, 3560.6 s = 59.3 min (inside the
# 60-minute cap by 40 s on that slower machine); evaluations 264-296 s each. Its two gate compares (the last two
# commands) were run by hand: this file's header was edited while bash was reading it, and the run misread its tail.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
T=${SEED:?set SEED to the training seed, 1 or 2}
S=results/suite_tiny_v3_fill3; N=mix12000_seed$T; C=runs/suite_tiny_v3_$N
W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N steps=12000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=$T "$W"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/mix12000_no_state,$R/${N}_event,$R/mix12000_event,$R/mix13000_event] \
    names=[fill3_no_state,mix12000_no_state,$N,mix12000,mix13000] baseline=fill3_no_state \
    out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
