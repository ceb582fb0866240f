#!/usr/bin/env bash
# exposure_fill_box with three times the iterations (24 instead of 8; beta still 0.5 -> 0, linear over
# the run; everything else as there): does a longer on-policy correction of the action side fix fill_box?
# 2-core CPU machine, 2026-12-22, the machine to itself.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3
S=results/suite_tiny_v3_sep_seed1; X=$S/exposure_fill_box_long; C=runs/exposure_v3_fill_box_long
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/checkpoint tasks=[fill_box] algo.data=[$D] \
  algo.objective.lambda_sem=0 algo.iterations=24 noise_scale=0 out=$C
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0 tasks=[fill_box]"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E out=$X/eval_noise0/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$X/eval_noise0/oracle_state &
wait
cogwam-rl compare evals=[$S/exposure_fill_box/eval_noise0/event,$X/eval_noise0/event,$X/eval_noise0/oracle_state] \
  names=[exposure8_event,exposure24_event,exposure24_oracle_state] baseline=exposure8_event out=$X/vs_exposure8_noise0.md
mkdir -p $X/checkpoint && cp $C/checkpoint/{model.safetensors,policy.json,tokenizer.json} $X/checkpoint/ && cp $C/config.yaml $X/
cp $C/plots/*.png $X/ 2>/dev/null || true
python $S/fill_box_arm_probe.py $X/fill_box_arms_noise0.md 50 $X/checkpoint:oracle_state
# against the pretrained checkpoint's event evaluation (/tmp/pre_event: made in ../exposure_fill_box/commands.sh)
cogwam-rl compare evals=[/tmp/pre_event,$X/eval_noise0/event,$X/eval_noise0/oracle_state] \
  names=[pretrained_event,exposure24_event,exposure24_oracle_state] baseline=pretrained_event out=$X/vs_pretrained_noise0.md
