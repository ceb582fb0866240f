#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3 (2-core CPU machine, 2026-12-23, tasks v3): is the
# Semantic State's fill_box miss a matter of five tasks sharing one tiny model? Single-task pretraining on
# the fill_box episodes of the suite's v3 data only (tasks=[fill_box]: 300 DART demonstrations, 48,221 frames,
# 43,446 of them in the training split), 4000 steps (the suite runs spend about 29% of their 11000 steps' frames on fill_box, about 3200
# steps' worth), CogWAM with the best suite recipe (separate_semantic, relative slots, seed 0) against the
# no-state model (same data, steps and seed); the two trained side by side, 1 thread each.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh (246.2 s on this day)
P="tasks=[fill_box] steps=4000 threads=1 demo_episodes=300 data=[$D] model.relative_slots=true seed=0"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=fill_box_tiny_v3_sep $P model.separate_semantic=true &  # 2525.0 s
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=fill_box_tiny_v3_no_state $P &           # 1672.8 s
wait
S=results/fill_box_tiny_v3; R=$S/eval_noise0; CS=runs/fill_box_tiny_v3_sep; CN=runs/fill_box_tiny_v3_no_state
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"   # one core each
cogwam-rl --no-progress evaluate checkpoint=$CN gate=sync $E out=$R/no_state      # 341.6 s (beside the CogWAM training)
cogwam-rl --no-progress evaluate checkpoint=$CS gate=event $E out=$R/event &      # 314.7 s
cogwam-rl --no-progress evaluate checkpoint=$CS gate=oracle_state $E out=$R/oracle_state &   # 295.2 s
wait
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
  baseline=no_state out=$S/vs_no_state_noise0.md
for m in sep no_state; do
  mkdir -p $S/$m/checkpoint && cp runs/fill_box_tiny_v3_$m/checkpoint/* $S/$m/checkpoint/
  cp runs/fill_box_tiny_v3_$m/{config.yaml,summary.json} $S/$m/ && cp runs/fill_box_tiny_v3_$m/plots/training.png $S/$m/
done
# How the episodes end, and what the arms do before the N-th item (the probes of the suite checkpoints)
python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_noise0.md no_state=$R/no_state \
  event=$R/event oracle_state=$R/oracle_state
python results/suite_tiny_v3_sep_seed1/fill_box_arm_probe.py /tmp/fb_arm_a.md 50 $S/sep/checkpoint:oracle_state &
python results/suite_tiny_v3_sep_seed1/fill_box_arm_probe.py /tmp/fb_arm_b.md 50 $S/no_state/checkpoint:sync &
wait
{ cat /tmp/fb_arm_a.md; tail -1 /tmp/fb_arm_b.md; } > $S/fill_box_arms_noise0.md
# Seeds 50-99 (1 core each, side by side: 368.8 s and 406.4 s)
T=$S/eval_noise0_seed50; E50="tasks=[fill_box] episodes=50 seed=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$S/sep/checkpoint gate=event $E50 out=$T/event &
cogwam-rl --no-progress evaluate checkpoint=$S/no_state/checkpoint gate=sync $E50 out=$T/no_state &
wait
cogwam-rl compare evals=[$T/no_state,$T/event] names=[no_state,event] baseline=no_state out=$S/vs_no_state_seed50_noise0.md
python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed50_noise0.md no_state=$T/no_state event=$T/event
