#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_s6000_seed0 (2-core CPU machine, 2026-12-24, tasks v3):
# the 6000-step fill_box pair of results/fill_box_tiny_v3_s6000_seed1 with training seed 0 (whose
# 4000-step pair is results/fill_box_tiny_v3), the same commands with SEED=0. Each training alone on the
# machine (2 threads), one after the other: CogWAM 3168.7 s (52.8 min, 1.85-2.07 steps/s), no-state
# 2106.6 s (35.1 min); the evaluations two side by side, 1 core each (seeds 0-49: 366-437 s; seeds 50-99:
# 328-441 s; 15.9 min for both sets with the comparisons). The first try stopped after the trainings:
# the seed-0 branch of that script set O with a command substitution that exits 1 under set -e; fixed
# there, the evaluation part rerun on the same checkpoints.
set -euo pipefail
SEED=0 bash results/fill_box_tiny_v3_s6000_seed1/commands.sh
# training seeds 0, 1 and 2 pooled (300 episode pairs), and the passes plot with seed 0's points (dotted)
python results/fill_box_tiny_v3_s6000_seed1/pooled_s6000.py results/fill_box_tiny_v3_s6000_seed0/pooled_s6000_seeds012.md 0 1 2
python results/fill_box_tiny_v3_s6000_seed1/passes.py results/fill_box_tiny_v3_s6000_seed1/passes.png
