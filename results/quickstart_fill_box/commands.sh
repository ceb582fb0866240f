#!/usr/bin/env bash
# The quickstart recipe on fill_box instead of sequence_press (2026-12-17, 2-core AMD EPYC, CPU only,
# commit 34ce3c5 + README edits). Only compare.md and metrics.json are kept; the checkpoints solve nothing.
set -euo pipefail
cogwam-rl --no-progress quickstart tasks=[fill_box] out=runs/quickstart_fill_box
cp runs/quickstart_fill_box/{compare.md,metrics.json} results/quickstart_fill_box/
# the action stream with the true Semantic State, on the same 20 held-out seeds
cogwam-rl --no-progress evaluate checkpoint=runs/quickstart_fill_box/cogwam gate=oracle_state episodes=20 \
  workers=10 threads=2 noise_scale=0 cache=runs/quickstart_fill_box/eval_cache \
  out=results/quickstart_fill_box/oracle_state timelines=false
