#!/usr/bin/env bash
# Deterministic flow-matching sampling on the suite_tiny_d300 checkpoints (2-core CPU machine, 2026-12-17,
# fused attention kernel): the evaluations of commands.sh again with noise_scale=0,
# the same 50 seeds per task. Each evaluation ran once into runs/noise/ and was then re-summarised here from the
# episode cache (same records).
set -euo pipefail
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache"
C=results/suite_tiny_d300
R=$C/eval_noise0
for gate in event sync oracle oracle_state; do
  cogwam-rl --no-progress evaluate checkpoint=$C/checkpoint gate=$gate $E noise_scale=0 out=$R/$gate
done
cogwam-rl --no-progress evaluate checkpoint=results/suite_tiny_d300_no_state/checkpoint gate=sync $E noise_scale=0 \
  out=$R/no_state
cogwam-rl --no-progress evaluate checkpoint=results/suite_tiny_d300_action_only/checkpoint gate=sync $E \
  noise_scale=0 out=$R/action_only
O=$C/eval  # noise_scale=1, from commands.sh
cogwam-rl compare evals=[$O/event,$R/event,$O/oracle_state,$R/oracle_state] \
  names=[event,event_noise0,oracle_state,oracle_state_noise0] baseline=event out=$C/noise_sweep.md
for m in no_state action_only sync oracle oracle_state; do  # each model or gate against itself at noise_scale=1
  cogwam-rl compare evals=[$O/$m,$R/$m] names=[$m,${m}_noise0] baseline=$m out=$C/noise_$m.md
done
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$C/gates_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,cogwam_event,cogwam_oracle_state] \
  baseline=no_state out=$C/semantic_noise0.md
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,cogwam_event,cogwam_oracle_state] \
  baseline=no_state metric=ssr out=$C/semantic_ssr_noise0.md
cogwam-rl compare evals=[$R/action_only,$R/no_state,$R/event] names=[action_mot,world_action_no_state,cogwam] \
  baseline=action_mot out=$C/decomposition_noise0.md
# where acting fails (2026-12-18): the first pick of stack / fill_box / handover, replayed from the cached
# traces of the evaluations above (reach.py; the traces are in the episode cache, so run those first)
R=results/suite_tiny_d300/eval_noise0
python results/suite_tiny_d300/reach.py results/suite_tiny_d300/reach_noise0.md \
  $R/oracle_state $R/event $R/no_state $R/action_only                                          # 227 s
