#!/usr/bin/env bash
# Gate PPO from the v2 checkpoint results/suite_tiny_long (2-core CPU machine, 2026-12-15, tasks v2), one
# run at a time with 2 threads; evaluation over 50 held-out seeds per task, paired with the pretrained gate.
set -euo pipefail
C=results/suite_tiny_long
F=results/suite_tiny_long/finetune
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$C out=runs/v2_ppo_gate            # 295 s
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$C out=runs/v2_ppo_gate_budget_fast \
  algo.budget=1.5 algo.kl_coef=0.01 algo.lr=3e-3 algo.iterations=30 algo.lagrange_max=4.0      # 411 s
D=data/demos-all-std-100-noise0.1   # results/suite_tiny/commands.sh
cogwam-rl --no-progress finetune algo=exposure checkpoint=$C algo.data=[$D] out=runs/v2_exposure   # 224 s
E="gate=event episodes=50 workers=10 cache=runs/eval_cache"
cogwam-rl --no-progress evaluate checkpoint=runs/v2_ppo_gate $E threads=1 out=$F/eval/ppo_gate
cogwam-rl --no-progress evaluate checkpoint=runs/v2_ppo_gate_budget_fast $E threads=2 \
  out=$F/eval/ppo_gate_budget_fast
cogwam-rl --no-progress evaluate checkpoint=runs/v2_exposure $E threads=2 out=$F/eval/exposure
R=$C/eval   # results/suite_tiny_long/commands.sh
cogwam-rl compare evals=[$R/event,$R/oracle,$F/eval/ppo_gate,$F/eval/ppo_gate_budget_fast,$F/eval/exposure] \
  names=[event,oracle,event@ppo_gate,event@ppo_gate_budget_fast,event@exposure] baseline=event out=$F/compare.md
# runs/<run>/{checkpoint,config.yaml,summary.json,history.jsonl,plots} -> $F/<run without v2_>/
