#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300* (2-core CPU machine, 2026-12-15, tasks v2): the
# suite_tiny_long recipe (tiny, batch 64, lr 1e-3, 11000 steps, one core per run) on 300 DART demos per task
# instead of 100: the same gradient budget over 3.1x the frames. 50 evaluation seeds per task.
set -euo pipefail
D=data/demos-all-std-300-noise0.1
cogwam-rl --no-progress demos episodes=300 workers=2 noise_std=0.1 out=$D        # 95.5 s
P="steps=11000 threads=1 demo_episodes=300 data=[$D]"
# two runs side by side (one core each); the Action-MoT run starts when the no-state run ends
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300 $P &
( cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_d300_no_state $P
  cogwam-rl --no-progress pretrain experiment=suite_tiny_action_only name=suite_tiny_d300_action_only $P ) &
wait
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache"
R=results/suite_tiny_d300/eval
for gate in event sync oracle oracle_state; do
  cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300 gate=$gate $E out=$R/$gate
done
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_no_state gate=sync $E out=$R/no_state
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_action_only gate=sync $E out=$R/action_only
O=results/suite_tiny_d300
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle] names=[sync,event,oracle] baseline=sync out=$O/gates.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state out=$O/semantic.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state metric=ssr \
  out=$O/semantic_ssr.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=$O/decomposition.md
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$O/gates_extra.md
# data comparison, same seeds: 100 vs 300 demos per task, event gate
cogwam-rl compare evals=[results/suite_tiny_long/eval/event,$R/event] names=[demos_100,demos_300] \
  baseline=demos_100 out=$O/demos.md
# checkpoints copied: runs/<run>/{checkpoint,config.yaml,summary.json,plots/training.png} -> results/<run>/
