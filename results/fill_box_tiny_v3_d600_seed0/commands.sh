#!/usr/bin/env bash
# results/fill_box_tiny_v3_d600_seed0: training seed 0 of the 600-demonstration fill_box pairs; the commands
# and timings are in results/fill_box_tiny_v3_d600_seed1/commands.sh.
set -euo pipefail
SEED=0 bash results/fill_box_tiny_v3_d600_seed1/commands.sh
