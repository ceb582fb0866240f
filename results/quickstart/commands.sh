#!/usr/bin/env bash
# The quickstart of the README (2-core CPU, sequence_press v2, fused attention since 8b1953a).
set -euo pipefail
# 2026-12-17 08:27: trained both models and evaluated at noise_scale=1 (then the default) in 1096.8 s wall:
# compare_noise1.md, metrics_noise1.json (+60.0 [+40, +80]). The run of 2026-12-15 (explicit attention
# kernel, 877.8 s) gave +55.0 [+30, +80].
cogwam-rl quickstart out=runs/quickstart_sdpa model=tiny steps=3000 batch_size=64 noise_scale=1
# 2026-12-17 13:03, code at the commit that made noise_scale=0 the quickstart's default: the same command
# with the defaults re-used both trained models and evaluated again, 64.3 s: compare.md, metrics.json, the
# video (+75.0 [+55, +90]). `make quickstart` (= `cogwam-rl quickstart`) runs this job into runs/quickstart.
cogwam-rl quickstart out=runs/quickstart_sdpa
# copied here: runs/quickstart_sdpa/{compare.md,metrics.json,videos/*.mp4},
# {cogwam,no_state}/{checkpoint,config.yaml}; plots and the timeline to docs/quickstart/
# deterministic sampling on the same checkpoints and the quickstart's 20 held-out seeds, event and the
# baseline only (2026-12-17 10:19; the same episodes as the quickstart's own noise-0 evaluation)
E="episodes=20 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=results/quickstart/cogwam/checkpoint gate=event $E \
  out=results/quickstart/eval_noise0/event
cogwam-rl --no-progress evaluate checkpoint=results/quickstart/no_state/checkpoint gate=sync $E \
  out=results/quickstart/eval_noise0/no_state
cogwam-rl compare evals=[results/quickstart/eval_noise0/no_state,results/quickstart/eval_noise0/event] \
  names=[no_state,cogwam_event] baseline=no_state out=results/quickstart/compare_noise0.md
# other training seeds: results/quickstart_seeds/commands.sh
