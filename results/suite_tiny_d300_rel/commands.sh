#!/usr/bin/env bash
# The commands behind results/suite_tiny_d300_rel (2-core CPU machine, 2026-12-18, tasks v2): the
# suite_tiny_d300 recipe (tiny, batch 64, lr 1e-3, 11000 steps, the same 300 DART demos per task) with one
# change, model.relative_slots=true (every slot token also reads its object's offset from both grippers).
# The run had the machine to itself, so it trained with 2 torch threads (suite_tiny_d300: 1 thread, beside
# the no-state run). Evaluation as results/suite_tiny_d300/commands_noise.sh: noise_scale=0, 50 seeds per
# task, workers=10, 1 thread, two evaluations side by side.
set -euo pipefail
D=data/demos-all-std-300-noise0.1   # made by results/suite_tiny_d300/commands.sh
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_d300_rel steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
R=results/suite_tiny_d300_rel/eval_noise0
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel gate=sync $E out=$R/sync &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel gate=oracle $E out=$R/oracle &
wait
# checkpoint copied: runs/suite_tiny_d300_rel/{checkpoint,config.yaml,summary.json,plots/training.png}
O=results/suite_tiny_d300_rel; B=results/suite_tiny_d300/eval_noise0
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$O/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$O/regen_noise0.md
# against the recipe without the option (same data, steps and seeds)
cogwam-rl compare evals=[$B/event,$R/event] names=[d300,d300_rel] baseline=d300 out=$O/vs_d300_noise0.md
cogwam-rl compare evals=[$B/event,$R/event] names=[d300,d300_rel] baseline=d300 metric=ssr out=$O/vs_d300_ssr_noise0.md
cogwam-rl compare evals=[$B/oracle_state,$R/oracle_state] names=[d300,d300_rel] baseline=d300 \
  out=$O/vs_d300_oracle_state_noise0.md
# the first grasp of a cube, replayed from the cached traces
python results/suite_tiny_d300/reach.py $O/reach_noise0.md $R/oracle_state $R/event
# seeds 50-99 (a second seed set; no setting was chosen on it), event only, against suite_tiny_d300's event
# gate on the same seeds (results/suite_tiny_d300/finetune/eval_seed50/event, made with 2 threads)
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel gate=event episodes=50 seed=50 workers=10 \
  threads=1 cache=runs/eval_cache noise_scale=0 out=$O/eval_noise0_seed50/event                # 348 s
B50=results/suite_tiny_d300/finetune/eval_seed50/event
cogwam-rl compare evals=[$B50,$O/eval_noise0_seed50/event] names=[d300,d300_rel] baseline=d300 out=$O/vs_d300_seed50_noise0.md
cogwam-rl compare evals=[$B50,$O/eval_noise0_seed50/event] names=[d300,d300_rel] baseline=d300 metric=ssr \
  out=$O/vs_d300_ssr_seed50_noise0.md
# the no-state and Action-MoT models with the same option, data and steps (one core each, side by side,
# 2026-12-18), for the semantic comparison and the decomposition
P="steps=11000 threads=1 demo_episodes=300 data=[$D] model.relative_slots=true"
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_d300_rel_no_state $P &
cogwam-rl --no-progress pretrain experiment=suite_tiny_action_only name=suite_tiny_d300_rel_action_only $P &
wait
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel_no_state gate=sync $E out=$R/no_state &
cogwam-rl --no-progress evaluate checkpoint=runs/suite_tiny_d300_rel_action_only gate=sync $E out=$R/action_only &
wait
cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,cogwam_event] baseline=no_state out=$O/semantic_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,cogwam_event,cogwam_oracle_state] \
  baseline=no_state metric=ssr out=$O/semantic_ssr_noise0.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=$O/decomposition_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/oracle_state] names=[no_state,cogwam_oracle_state] baseline=no_state \
  out=$O/semantic_oracle_state_noise0.md
# checkpoints copied: runs/suite_tiny_d300_rel_{no_state,action_only}/{checkpoint,config.yaml,summary.json,
# plots/training.png} -> results/suite_tiny_d300_rel_{no_state,action_only}/
# the first grasp of the no-state and Action-MoT models with the option (2026-12-18, 111 s): why the no-state
# model wins fill_box (its first pick is closer: median 0.9 cm against CogWAM's 1.7-1.8)
python results/suite_tiny_d300/reach.py $O/reach_models_noise0.md $R/no_state $R/action_only
# the swap probe (2026-12-18, 85 s): at sequence_press's second transition the planner is right in 15 of 22
# episodes with the policy acting and 22 of 22 with the expert acting; every wrong answer turns right when
# only the idle arm's proprio is taken from the expert-driven run (the policy's idle arm drifts 2-7 cm)
python results/suite_tiny_d300_rel/idle_arm_probe.py results/suite_tiny_d300_rel $O/idle_arm_probe.md 30
