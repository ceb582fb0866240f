#!/usr/bin/env bash
# On-policy correction of the action stream on fill_box (tasks v3), from results/suite_tiny_v3_sep_seed1
# (2-core CPU machine, 2026-12-22, the machine to itself): `cogwam-rl finetune algo=exposure` (DAgger: the
# policy's own rollouts relabelled with the scripted expert's chunks, mixed with demonstrations) with its
# defaults except tasks=[fill_box], the v3 demonstrations, noise_scale=0 (the evaluations' sampler) and
# lambda_sem=0: with separate_semantic the semantic path has its own encoder and planner, so this trains
# only the action side (encoder, planner queries for WORLD / ACTION, world-action MoT) and leaves the gate
# and the generation as pretrained. The question: do the policy's own states, which imitation never shows,
# explain why it moves both arms and puts few items in?
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_sep_seed1; X=$S/exposure_fill_box; C=runs/exposure_v3_fill_box
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/checkpoint tasks=[fill_box] algo.data=[$D] \
  algo.objective.lambda_sem=0 noise_scale=0 out=$C
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0 tasks=[fill_box]"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E out=$X/eval_noise0/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$X/eval_noise0/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=$S/checkpoint gate=event $E out=/tmp/pre_event
cogwam-rl compare evals=[/tmp/pre_event,$X/eval_noise0/event,$X/eval_noise0/oracle_state] \
  names=[pretrained_event,exposure_event,exposure_oracle_state] baseline=pretrained_event out=$X/vs_pretrained_noise0.md
mkdir -p $X/checkpoint && cp $C/checkpoint/{model.safetensors,policy.json,tokenizer.json} $X/checkpoint/ && cp $C/config.yaml $X/
cp $C/plots/*.png $X/ 2>/dev/null || true
python $S/fill_box_arm_probe.py $X/fill_box_arms_noise0.md 50 $X/checkpoint:oracle_state
