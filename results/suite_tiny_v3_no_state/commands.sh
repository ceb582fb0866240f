#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_no_state (2-core CPU machine, 2026-12-22, tasks v3: fill_box
# ends with "both arms: go back to rest"): the model.semantic=false baseline of
# results/suite_tiny_d300_rest02_no_state (same recipe, seed and 300 DART demonstrations per task with
# rest_jitter 0.02) on the v3 demonstrations; only fill_box's episodes differ from the v2 data (demos are
# seeded). The run had the machine to itself (2 threads): 1699.3 s of training, 1711 s in all.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3       # 163,633 frames (drawer, fill_box, handover, sequence_press, stack)
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D        # 133.8 s
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_no_state steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true
N=results/suite_tiny_v3_no_state; C=runs/suite_tiny_v3_no_state
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$N/eval_noise0/sync        # 186.8 s
mkdir -p $N/checkpoint && cp $C/checkpoint/* $N/checkpoint/ && cp $C/{config.yaml,summary.json} $N/ && cp $C/plots/training.png $N/
# How its fill_box episodes end (success, early end = a failure, or the 700-step limit with or without all
# N items in); the CogWAM rows are added in results/suite_tiny_v3_sep_seed1/commands.sh
python $N/fill_box_outcomes.py $N/fill_box_outcomes_noise0.md no_state=$N/eval_noise0/sync
