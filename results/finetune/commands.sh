#!/usr/bin/env bash
# The commands behind results/finetune (issues 7 and 8), on the 2-core CPU machine, from the committed
# pretrained checkpoint results/suite_small. Two lanes ran side by side, one torch thread each (the first
# ppo_gate run had 2 threads and shared the machine with the second lane for most of its time).
set -euo pipefail
C=results/suite_small
D=data/demos-all-std-100-noise0.1   # the pretraining demonstrations (results/suite_small/commands.sh)
F="cogwam-rl --no-progress finetune"
# lane A: gate PPO, fixed cost (default) and budgeted, a regen_cost sweep (20 iterations), SB3
$F algo=ppo_gate checkpoint=$C out=runs/ppo_gate
$F algo=ppo_gate checkpoint=$C threads=1 out=runs/ppo_gate_budget algo.budget=1.5
$F algo=ppo_gate checkpoint=$C threads=1 out=runs/ppo_gate_c0.2 algo.regen_cost=0.2 algo.iterations=20
$F algo=sb3 checkpoint=$C threads=1 out=runs/sb3_ppo
$F algo=ppo_gate checkpoint=$C threads=1 out=runs/ppo_gate_c0.01 algo.regen_cost=0.01 algo.iterations=20
# after the comparison above: a budgeted run with a weak KL and a 10x learning rate (alone, 2 threads)
$F algo=ppo_gate checkpoint=$C out=runs/ppo_gate_budget_fast algo.budget=1.5 algo.kl_coef=0.01 algo.lr=3e-3 algo.iterations=30 algo.lagrange_max=4.0
# lane B: exposure (DAgger), then the two orders of ppo_gate and exposure
$F algo=exposure checkpoint=$C threads=1 algo.data=[$D] out=runs/exposure
$F algo=exposure checkpoint=runs/ppo_gate threads=1 algo.data=[$D] out=runs/ppo_then_exposure
$F algo=ppo_gate checkpoint=runs/exposure threads=1 out=runs/exposure_then_ppo
# the comparison: 5 tasks x 10 evaluation seeds, workers=5 (re-uses the pretraining evaluations' cache)
cogwam-rl --no-progress compare-gates checkpoints=[$C] episodes=10 workers=5 processes=2 \
  out=results/finetune/compare_gates \
  "gates=[sync,async:3,event,oracle,oracle_state,event@runs/ppo_gate,event@runs/ppo_gate_budget,event@runs/ppo_gate_c0.2,event@runs/ppo_gate_c0.01,saved@runs/sb3_ppo,event@runs/exposure,event@runs/ppo_then_exposure,event@runs/exposure_then_ppo,event@runs/ppo_gate_budget_fast,sync@results/suite_small_no_state]"
