#!/usr/bin/env bash
# The quickstart of the README (2-core CPU, 2026-12-17, sequence_press v2, fused attention since 8b1953a):
# 1096.8 s wall. These arguments are exactly the defaults, so `make quickstart` runs the same job into
# runs/quickstart. (The run of 2026-12-15, explicit attention kernel, 877.8 s, gave +55.0 [+30, +80].)
set -euo pipefail
cogwam-rl quickstart out=runs/quickstart_sdpa model=tiny steps=3000 batch_size=64
# copied here: runs/quickstart_sdpa/{compare.md,metrics.json,videos/*.mp4},
# {cogwam,no_state}/{checkpoint,config.yaml}; plots and the timeline to docs/quickstart/
# deterministic sampling on the same checkpoints and the quickstart's 20 held-out seeds (2026-12-17)
E="episodes=20 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=results/quickstart/cogwam/checkpoint gate=event $E \
  out=results/quickstart/eval_noise0/event
cogwam-rl --no-progress evaluate checkpoint=results/quickstart/no_state/checkpoint gate=sync $E \
  out=results/quickstart/eval_noise0/no_state
cogwam-rl compare evals=[results/quickstart/eval_noise0/no_state,results/quickstart/eval_noise0/event] \
  names=[no_state,cogwam_event] baseline=no_state out=results/quickstart/compare_noise0.md
