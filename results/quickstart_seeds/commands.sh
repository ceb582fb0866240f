#!/usr/bin/env bash
# The quickstart over training seeds (2-core CPU machine, 2026-12-17): the default recipe
# (sequence_press, tiny, 3000 steps, batch 64, lr 1e-3, 100 demos, 20 held-out seeds) with train_seed=1..6;
# training seed 0 is results/quickstart. Seeds 1-4 ran in the morning at code fd1df25, seeds 5-6 in the
# afternoon at 00a6867 (whose changes leave the trained weights bit for bit as they were; README). Each
# quickstart evaluated at noise_scale=0 (now its default); the CogWAM `event` model and the no-state
# baseline were evaluated again at noise_scale=1 on the same seeds.
set -euo pipefail
for s in 1 2 3 4 5 6; do
  R=runs/quickstart_seed$s
  /usr/bin/time -f "quickstart seed $s: %e s wall" \
    cogwam-rl --no-progress quickstart out=$R train_seed=$s noise_scale=0     # wall: README
  for n in 0 1; do      # noise 0 re-uses the quickstart's episodes from its cache
    E="episodes=20 workers=10 threads=1 cache=$R/eval_cache noise_scale=$n"
    cogwam-rl --no-progress evaluate checkpoint=$R/cogwam/checkpoint gate=event $E out=$R/eval_noise$n/event
    cogwam-rl --no-progress evaluate checkpoint=$R/no_state/checkpoint gate=sync $E out=$R/eval_noise$n/no_state
    cogwam-rl compare evals=[$R/eval_noise$n/no_state,$R/eval_noise$n/event] names=[no_state,cogwam_event] \
      baseline=no_state out=results/quickstart_seeds/seed${s}_noise$n.md
  done
done
# copied here: $R/compare.md -> seed<s>/quickstart_compare.md, $R/eval_noise*/{event,no_state}/{metrics.json,metrics.md,episodes.csv}
# training seed 0 (results/quickstart): the same two evaluations on its checkpoints
R=results/quickstart
for n in 0 1; do
  E="episodes=20 workers=10 threads=1 cache=runs/eval_cache noise_scale=$n"
  cogwam-rl --no-progress evaluate checkpoint=$R/cogwam/checkpoint gate=event $E out=runs/qs_seed0_noise$n/event
  cogwam-rl --no-progress evaluate checkpoint=$R/no_state/checkpoint gate=sync $E out=runs/qs_seed0_noise$n/no_state
  cogwam-rl compare evals=[runs/qs_seed0_noise$n/no_state,runs/qs_seed0_noise$n/event] names=[no_state,cogwam_event] \
    baseline=no_state out=results/quickstart_seeds/seed0_noise$n.md
done
# the action stream given the true Semantic State at the true transitions (oracle_state), noise 0, every seed
for s in 1 2 3 4 5 6; do
  R=runs/quickstart_seed$s
  cogwam-rl --no-progress evaluate checkpoint=$R/cogwam/checkpoint gate=oracle_state episodes=20 workers=10 threads=1 \
    cache=$R/eval_cache noise_scale=0 out=$R/eval_noise0/oracle_state
done
cogwam-rl --no-progress evaluate checkpoint=results/quickstart/cogwam/checkpoint gate=oracle_state episodes=20 \
  workers=10 threads=1 cache=runs/eval_cache noise_scale=0 out=runs/qs_seed0_noise0/oracle_state
# copied here: seed<s>/eval_noise0/oracle_state/{metrics.json,metrics.md,episodes.csv}
