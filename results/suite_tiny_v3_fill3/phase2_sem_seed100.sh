#!/usr/bin/env bash
# A third seed set for phase2_sem (phase2_sem.sh; SSR 69.8 on seeds 0-49, 70.0 on seeds 50-99, at the target's
# line): evaluation seeds 100-149, on which phase2 was already evaluated (phase2_select.sh: SSR 67.3, SR 54.4).
# Written after the two seed sets above were seen. Alone on the machine.
set -euo pipefail
S=results/suite_tiny_v3_fill3; R=$S/select_seed100; N=phase2_sem
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0 seed=100"
cogwam-rl --no-progress evaluate checkpoint=$S/$N gate=event $E out=$R/${N}_event
cogwam-rl compare evals=[$R/phase2_event,$R/${N}_event] names=[phase2,$N] baseline=phase2 \
  out=$S/$N/vs_phase2_seed100_noise0.md
