#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_s6000_seed2 (2-core CPU machine, 2026-12-23/24, tasks v3):
# the 6000-step fill_box pair of results/fill_box_tiny_v3_s6000_seed1 with training seed 2 (whose
# 4000-step pair is results/fill_box_tiny_v3_seed2), the same commands with SEED=2. Each training alone on
# the machine (2 threads), one after the other, on a slower day than seed 1's: CogWAM 3433.2 s (57.2 min,
# 1.9-2.1 steps/s), no-state 1831.8 s (30.5 min); the evaluations two side by side, 1 core each (seeds
# 0-49: 401-403 s; seeds 50-99: 429-451 s; 15.3 min for both sets with the comparisons).
set -euo pipefail
SEED=2 bash results/fill_box_tiny_v3_s6000_seed1/commands.sh
# training seeds 1 and 2 pooled (200 episode pairs), and the passes plot with seed 2's points (dashed)
python results/fill_box_tiny_v3_s6000_seed1/pooled_s6000.py results/fill_box_tiny_v3_s6000_seed2/pooled_s6000_seeds12.md 1 2
python results/fill_box_tiny_v3_s6000_seed1/passes.py results/fill_box_tiny_v3_s6000_seed1/passes.png
