#!/usr/bin/env bash
# The quickstart of the README (2-core CPU, 2026-12-17, sequence_press v2, fused attention since 8b1953a):
# 1096.8 s wall. These arguments are exactly the defaults, so `make quickstart` runs the same job into
# runs/quickstart. (The run of 2026-12-15, explicit attention kernel, 877.8 s, gave +55.0 [+30, +80].)
set -euo pipefail
cogwam-rl quickstart out=runs/quickstart_sdpa model=tiny steps=3000 batch_size=64
# copied here: runs/quickstart_sdpa/{compare.md,metrics.json,videos/*.mp4},
# {cogwam,no_state}/{checkpoint,config.yaml}; plots and the timeline to docs/quickstart/
