#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_seed1 and results/suite_tiny_d300_dart02, and the diagnostics
# added to results/suite_tiny_d300 and results/suite_tiny_long (2-core CPU machine, 2026-12-17, tasks v2).
# Two runs of the suite_tiny_d300 recipe (tiny, batch 64, lr 1e-3, 11000 steps, one core each, side by side):
# - suite_tiny_d300_seed1: training seed 1 on the same 300 DART demos per task (how much of a suite figure is
#   the training seed). 66.4 min of training: over the 60-minute cap (the other core generated the DART 0.2
#   demos for its first 6.5 minutes).
# - suite_tiny_d300_dart02: training seed 0 on 300 demos made with DART noise 0.2 instead of 0.1 (states
#   further from the expert's path, where the closed-loop failures are). 62.5 min: over the cap.
# Evaluated at noise_scale=0, 50 seeds per task, the seeds of results/suite_tiny_d300.
set -euo pipefail
D1=data/demos-all-std-300-noise0.1   # made by results/suite_tiny_d300/commands.sh
D2=data/demos-all-std-300-noise0.2
P="experiment=suite_tiny steps=11000 threads=1 demo_episodes=300"
cogwam-rl --no-progress pretrain $P name=suite_tiny_d300_seed1 data=[$D1] seed=1 &
( cogwam-rl --no-progress demos episodes=300 workers=1 noise_std=0.2 out=$D2     # 388 s
  cogwam-rl --no-progress pretrain $P name=suite_tiny_d300_dart02 data=[$D2] ) &
wait
# checkpoints copied: runs/<run>/{checkpoint,config.yaml,summary.json,plots/training.png} -> results/<run>/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for run in suite_tiny_d300_seed1 suite_tiny_d300_dart02; do
  ( for gate in event sync oracle oracle_state; do
      cogwam-rl --no-progress evaluate checkpoint=runs/$run gate=$gate $E out=results/$run/eval_noise0/$gate
    done ) &
done
wait
for run in suite_tiny_d300_seed1 suite_tiny_d300_dart02; do
  R=results/$run/eval_noise0
  cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
    baseline=sync out=results/$run/gates_noise0.md
done
R=results/suite_tiny_d300_seed1/eval_noise0
N=results/suite_tiny_d300/eval_noise0/no_state   # the no-state model of suite_tiny_d300 (training seed 0)
cogwam-rl compare evals=[$N,$R/event,$R/oracle_state] names=[no_state,cogwam_event,cogwam_oracle_state] \
  baseline=no_state out=results/suite_tiny_d300_seed1/semantic_noise0.md
C=results/suite_tiny_d300/eval_noise0
cogwam-rl compare evals=[$C/event,$R/event,results/suite_tiny_d300_dart02/eval_noise0/event] \
  names=[seed0_dart0.1,seed1_dart0.1,seed0_dart0.2] baseline=seed0_dart0.1 out=results/suite_tiny_d300_seed1/runs_noise0.md
# diagnostics on the suite_tiny_d300 checkpoint: the same oracle timing with the scripted expert acting
cogwam-rl --no-progress evaluate checkpoint=results/suite_tiny_d300/checkpoint gate=oracle $E expert_beta=1 \
  out=$C/oracle_expert1
cogwam-rl compare evals=[$C/oracle,$C/oracle_expert1] names=[oracle,oracle_expert_acting] baseline=oracle \
  out=results/suite_tiny_d300/expert_noise0.md
# ... and replanning every 5 control steps instead of 10 (the first 10 seeds per task)
E10="episodes=10 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=results/suite_tiny_d300/checkpoint gate=event $E10 out=$C/event_first10
cogwam-rl --no-progress evaluate checkpoint=results/suite_tiny_d300/checkpoint gate=event $E10 replan_interval=5 \
  out=$C/event_every5_first10
cogwam-rl compare evals=[$C/event_first10,$C/event_every5_first10] names=[every10,every5] baseline=every10 \
  out=results/suite_tiny_d300/replan_noise0.md
# per task and split: training-episode vs held-out validation of the checkpoints
for run in suite_tiny_d300 suite_tiny_d300_seed1; do
  cogwam-rl --no-progress validate checkpoint=results/$run/checkpoint data=[$D1] threads=1 out=results/$run/validation
done
cogwam-rl --no-progress validate checkpoint=results/suite_tiny_d300_dart02/checkpoint data=[$D2] threads=1 \
  out=results/suite_tiny_d300_dart02/validation
cogwam-rl --no-progress validate checkpoint=results/suite_tiny_long/checkpoint \
  data=[data/demos-all-std-100-noise0.1] threads=1 out=results/suite_tiny_long/validation
cogwam-rl --no-progress validate checkpoint=results/quickstart/cogwam/checkpoint \
  data=[data/demos-sequence_press-std-100-noise0.1] threads=2 out=results/quickstart/validation
# regenerations on the episodes that oracle, event and sync all solved (2026-12-17, from the records above)
for run in suite_tiny_d300 suite_tiny_d300_seed1; do
  R=results/$run/eval_noise0
  cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] metric=regen solved_by_all=true \
    out=results/$run/regen_solved_noise0.md
  cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] metric=regen out=results/$run/regen_noise0.md
done
# flow-matching steps per chunk (2026-12-17): chosen on seeds 50-59 per task (disjoint from the reported
# 0-49; outputs written to runs/flowsel/flow<N> and copied without timelines to
# results/suite_tiny_d300/flow_select/, flow_steps=0 as flow20), then 40 steps on the reported seeds
S="checkpoint=results/suite_tiny_d300/checkpoint gate=event workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for n in 0 5 10 40 80; do
  cogwam-rl --no-progress evaluate $S episodes=10 seed=50 flow_steps=$n out=runs/flowsel/flow$n
done
F=results/suite_tiny_d300/flow_select
cogwam-rl compare evals=[$F/flow20,$F/flow5,$F/flow10,$F/flow40,$F/flow80] out=$F/compare.md
cogwam-rl --no-progress evaluate $S episodes=50 flow_steps=40 out=results/suite_tiny_d300/eval_noise0/event_flow40
R=results/suite_tiny_d300/eval_noise0
cogwam-rl compare evals=[$R/event,$R/event_flow40] names=[flow20,flow40] baseline=flow20 \
  out=results/suite_tiny_d300/flow_steps_noise0.md
# the UPDATEs that wrote the state back unchanged (noop_updates, a record field added after the runs
# above): the event evaluations again into a fresh cache; every record equals the committed one but for
# the new field and the timings
for run in suite_tiny_d300 suite_tiny_d300_seed1; do
  cogwam-rl --no-progress evaluate checkpoint=results/$run/checkpoint gate=event episodes=50 workers=10 \
    threads=1 cache=runs/eval_cache_noop noise_scale=0 timelines=false out=results/$run/eval_noise0/event_noop
done
