#!/usr/bin/env bash
# The commands behind results/suite_small* (2-core CPU machine; see the README's Results section).
set -euo pipefail
cogwam-rl demos tasks=[sequence_press,handover,stack,fill_box,drawer] variants=[std] episodes=100 \
  noise_std=0.1 out=data/demos-all-std-100-noise0.1
# the three runs side by side, one core each
for run in suite_small suite_small_no_state suite_small_action_only; do
  cogwam-rl --no-progress pretrain experiment=$run threads=1 data=[data/demos-all-std-100-noise0.1] &
done
wait
E="episodes=10 workers=5 threads=1 cache=runs/eval_cache"
for gate in event sync oracle; do
  cogwam-rl --no-progress evaluate checkpoint=runs/suite_small gate=$gate $E out=results/suite_small/eval/$gate
done
cogwam-rl --no-progress evaluate checkpoint=runs/suite_small_no_state gate=sync $E out=results/suite_small/eval/no_state
cogwam-rl --no-progress evaluate checkpoint=runs/suite_small_action_only gate=sync $E out=results/suite_small/eval/action_only
R=results/suite_small/eval
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle] names=[sync,event,oracle] baseline=sync out=results/suite_small/gates.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state out=results/suite_small/semantic.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=results/suite_small/decomposition.md
