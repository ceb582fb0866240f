#!/usr/bin/env bash
# The commands behind results/suite_tiny* (2-core CPU machine, 2026-12-15, tasks sequence_press v2 and
# fill_box v2; see the README's Results section).
set -euo pipefail
cogwam-rl demos tasks=[sequence_press,handover,stack,fill_box,drawer] variants=[std] episodes=100 \
  noise_std=0.1 out=data/demos-all-std-100-noise0.1
# the three runs side by side, one core each (three processes on two cores)
for run in suite_tiny suite_tiny_no_state suite_tiny_action_only; do
  cogwam-rl --no-progress pretrain experiment=$run threads=1 data=[data/demos-all-std-100-noise0.1] &
done
wait
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache"
R=results/suite_tiny/eval
for gate in event sync oracle; do
  cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny gate=$gate $E out=$R/$gate
done
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_no_state gate=sync $E out=$R/no_state
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_action_only gate=sync $E out=$R/action_only
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle] names=[sync,event,oracle] baseline=sync out=results/suite_tiny/gates.md
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state out=results/suite_tiny/semantic.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=results/suite_tiny/decomposition.md
# checkpoints copied: runs/<run>/{checkpoint,config.yaml,summary.json,plots/training.png} -> results/<run>/
