#!/usr/bin/env bash
# Which half of `decoupled` misses (written 2026-12-25 evening after its event tables: SR 44.4 / 44.0,
# sequence_press 16 / 8, fill_box 44 / 52). Diagnostics, not results runs (the grafts hold two runs' work):
# its action stream with the true state (gate oracle_state), mix12000_sem's planner on its action stream, and
# its planner on phase2_fill3_lr5's action stream (the one graft_mix12000_sem used); seeds 0-49, one at a time.
set -euo pipefail
S=results/suite_tiny_v3_fill3; N=decoupled; R=$S/eval_noise0_seed0; B=phase2_fill3_lr5
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$S/$N gate=oracle_state $E out=$R/${N}_oracle_state
cogwam-rl graft semantic=$S/mix12000_sem action=$S/$N out=$S/$N/graft_mix12000_sem_planner/checkpoint overwrite=true
cogwam-rl graft semantic=$S/$N action=$S/$B out=$S/$N/graft_on_lr5_actions/checkpoint overwrite=true
cogwam-rl --no-progress evaluate checkpoint=$S/$N/graft_mix12000_sem_planner gate=event $E out=$R/${N}_mix12000_sem_planner
cogwam-rl --no-progress evaluate checkpoint=$S/$N/graft_on_lr5_actions gate=event $E out=$R/${N}_planner_on_lr5
cogwam-rl compare evals=[$R/${B}_no_state,$R/${N}_event,$R/${N}_oracle_state,$R/${N}_mix12000_sem_planner,$R/${N}_planner_on_lr5,$R/graft_mix12000_sem_event,$R/${B}_oracle_state] \
  names=[${B}_no_state,$N,${N}_true_state,${N}_actions+mix12000_sem_planner,${N}_planner+lr5_actions,graft_mix12000_sem,lr5_true_state] \
  baseline=${B}_no_state out=$S/$N/halves_seed0_noise0.md
