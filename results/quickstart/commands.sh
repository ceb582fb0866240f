#!/usr/bin/env bash
# The quickstart of the README (2-core CPU, 2026-12-15, sequence_press v2): 877.8 s wall.
# These arguments are exactly the defaults, so `make quickstart` runs the same job into runs/quickstart.
set -euo pipefail
cogwam-rl quickstart out=runs/qs_tiny model=tiny steps=3000 batch_size=64
# copied here: runs/qs_tiny/{compare.md,metrics.json}, {cogwam,no_state}/{checkpoint,config.yaml}
