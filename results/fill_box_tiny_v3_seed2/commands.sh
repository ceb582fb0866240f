#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_seed2 (2-core CPU machine, 2026-12-23, tasks v3): the
# single-task fill_box pair of results/fill_box_tiny_v3 and results/fill_box_tiny_v3_seed1 with training
# seed 2, the same commands (results/fill_box_tiny_v3_seed1/commands.sh, without its oracle_state probe).
# On this day: CogWAM 2897.4 s, no-state 1926.4 s of training, side by side (1 thread each; the first ~10 min
# beside the seed-1 oracle_state evaluation); the no-state model's two evaluations ran beside the CogWAM
# training (485.0 s, 478.1 s), CogWAM's two side by side afterwards.
set -euo pipefail
SEED=2 bash results/fill_box_tiny_v3_seed1/commands.sh
# the three training seeds pooled (300 episode pairs; the interval covers the evaluation seeds)
python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py results/fill_box_tiny_v3_seed2/pooled_training_seeds.md
