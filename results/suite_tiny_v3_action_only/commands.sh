#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_action_only (2-core CPU machine, 2026-12-23, tasks v3): the
# Action-MoT ablation (model.world=false, model.semantic=false) with the recipe, seed (0) and data of the
# no-state model results/suite_tiny_v3_no_state, for the stepwise decomposition on tasks v3: Action-MoT ->
# world-action model without the Semantic State -> CogWAM, same data and budget (11000 steps). The run
# had the machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh (246.2 s on this day)
cogwam-rl --no-progress pretrain experiment=suite_tiny_action_only name=suite_tiny_v3_action_only steps=11000 \
  threads=2 demo_episodes=300 data=[$D] model.relative_slots=true       # 2665.4 s (44.4 min; 246.2 s for the data in this session, against 138.9 s in the one before: a slower machine)
C=runs/suite_tiny_v3_action_only; A=results/suite_tiny_v3_action_only; N=results/suite_tiny_v3_no_state
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$A/eval_noise0/sync       # 432.8 s
mkdir -p $A/checkpoint && cp $C/checkpoint/* $A/checkpoint/ && cp $C/{config.yaml,summary.json} $A/ && cp $C/plots/training.png $A/
# The decomposition: the no-state model (seed 0) and every CogWAM checkpoint on tasks v3 (the shared
# planner, seed 0; separate_semantic, seeds 0, 1 and 2), each against the Action-MoT model on the same seeds
cogwam-rl compare evals=[$A/eval_noise0/sync,$N/eval_noise0/sync,results/suite_tiny_v3_shared_seed0/eval_noise0/event,\
results/suite_tiny_v3_sep_seed0/eval_noise0/event,results/suite_tiny_v3_sep_seed1/eval_noise0/event,\
results/suite_tiny_v3_sep_seed2/eval_noise0/event] \
  names=[action_mot,world_action_no_state,cogwam_shared_seed0,cogwam_separate_seed0,cogwam_separate_seed1,cogwam_separate_seed2] \
  baseline=action_mot out=$A/decomposition_noise0.md
# the same with the SSR (each compare also writes the per-task table)
cogwam-rl compare evals=[$A/eval_noise0/sync,$N/eval_noise0/sync,results/suite_tiny_v3_shared_seed0/eval_noise0/event,\
results/suite_tiny_v3_sep_seed0/eval_noise0/event,results/suite_tiny_v3_sep_seed1/eval_noise0/event,\
results/suite_tiny_v3_sep_seed2/eval_noise0/event] \
  names=[action_mot,world_action_no_state,cogwam_shared_seed0,cogwam_separate_seed0,cogwam_separate_seed1,cogwam_separate_seed2] \
  baseline=action_mot metric=ssr out=$A/decomposition_ssr_noise0.md
