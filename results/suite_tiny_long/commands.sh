#!/usr/bin/env bash
# The commands behind results/suite_tiny_long* (2-core CPU machine, 2026-12-15, tasks v2): the suite_tiny
# recipe with 11000 steps instead of 6000 (each run under 60 minutes on one core), 50 seeds per task.
set -euo pipefail
D=data/demos-all-std-100-noise0.1
# made by results/suite_tiny/commands.sh (cogwam-rl demos ... out=$D)
# two runs side by side (one core each); the Action-MoT run starts when the no-state run ends
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_long steps=11000 threads=1 data=[$D] &
( cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_long_no_state steps=11000 \
    threads=1 data=[$D]
  cogwam-rl --no-progress pretrain experiment=suite_tiny_action_only name=suite_tiny_long_action_only \
    steps=11000 threads=1 data=[$D] ) &
wait
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache"
R=results/suite_tiny_long/eval
for gate in event sync oracle oracle_state; do
  cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_long gate=$gate $E out=$R/$gate
done
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_long gate=event:0.9 $E out=$R/event_0.9
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_long_no_state gate=sync $E out=$R/no_state
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_long_action_only gate=sync $E out=$R/action_only
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle] names=[sync,event,oracle] baseline=sync \
  out=results/suite_tiny_long/gates.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state \
  out=results/suite_tiny_long/semantic.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=results/suite_tiny_long/decomposition.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state metric=ssr \
  out=results/suite_tiny_long/semantic_ssr.md
cogwam-rl compare evals=[$R/sync,$R/event,$R/event_0.9,$R/oracle,$R/oracle_state] \
  names=[sync,event,event:0.9,oracle,oracle_state] baseline=sync out=results/suite_tiny_long/gates_extra.md
# checkpoints copied: runs/<run>/{checkpoint,config.yaml,summary.json,plots/training.png} -> results/<run>/
