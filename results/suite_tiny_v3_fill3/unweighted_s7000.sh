#!/usr/bin/env bash
# Is sequence_press lost under the fill_box weights because it gets fewer frames? The unweighted recipe of
# results/suite_tiny_v3_sep_seed0 (separate_semantic, training seed 0, the same 300 demonstrations per task) for
# 7000 steps instead of 11000: sequence_press's physical batch share is about 0.19 unweighted and 0.12 under
# task_weights={fill_box:3}, so 0.19 x 7000 = 1330 ~ 0.12 x 11000 = 1320 sequence_press batch-frames, the
# budget the weighted run (results/suite_tiny_v3_fill3/sep_seed0) gave it (schedules scale with the steps, as in
# any shorter run). If this run's sequence_press SR is near the weighted run's 10, the frames explain the loss
# (and a weighted run would need about 2090 / 0.12 = 17,400 steps to give sequence_press the unweighted
# frames); near the unweighted 60, they do not (the fill_box-heavy batches hurt it otherwise). Made instead of
# a 14000-step weighted run, which at this machine's 3.9 steps/s would not fit the 60-minute cap.
# The training had the machine to itself (2 threads; 2026-12-24 night, 4.3-4.5 steps/s, 1671.8 s = 27.9 min);
# the evaluations ran after it, one at a time (231 s each); 36.9 min in all.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=unweighted_s7000; C=runs/suite_tiny_v3_$N; U=results/suite_tiny_v3_sep_seed0
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_$N steps=7000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
cp $C/{config.yaml,summary.json} $S/$N/ && cp $C/plots/training.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first; UR=$U/eval_noise0; [ $first = 0 ] || UR=$U/eval_noise0_seed50
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$UR/event,$R/${N}_event,$R/event,$R/no_state] \
    names=[unweighted_11000,unweighted_7000,fill3_11000,fill3_no_state] baseline=unweighted_11000 \
    out=$S/$N/vs_11000_seed${first}_noise0.md
done
# the first wrong subtask on sequence_press and which arm moved first (press_errors.sh), seeds 0-49
python $S/press_errors.py $S/$N/press_errors.md 50 $S/$N/checkpoint:event
