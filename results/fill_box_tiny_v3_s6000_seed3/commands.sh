#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_s6000_seed3 (2-core CPU machine, 2026-12-24, tasks v3): the
# 6000-step fill_box pair of results/fill_box_tiny_v3_s6000_seed1 with training seed 3 (whose 4000-step pair
# is results/fill_box_tiny_v3_seed3, the second seed that lost), the same commands with SEED=3. Each
# training alone on the machine (2 threads), one after the other: CogWAM 2885.7 s (48.1 min, 2.1-2.2
# steps/s), no-state 1640.3 s (27.3 min); the evaluations two side by side, 1 core each (seeds 0-49: 342 s
# and 362 s; seeds 50-99: 310 s and 389 s); 89.0 min in all. Then the true state on both seed sets (side by
# side, the machine otherwise to itself: 277 s and 297 s).
set -euo pipefail
SEED=3 bash results/fill_box_tiny_v3_s6000_seed1/commands.sh
SEED=3 bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh
# training seeds 0-3 pooled (400 episode pairs), and the passes plot with seed 3's points (dash-dot)
python results/fill_box_tiny_v3_s6000_seed1/pooled_s6000.py results/fill_box_tiny_v3_s6000_seed3/pooled_s6000_seeds0123.md 0 1 2 3
python results/fill_box_tiny_v3_s6000_seed1/passes.py results/fill_box_tiny_v3_s6000_seed1/passes.png
# The true state on the 6000-step checkpoints of training seeds 1 and 2 as well (one seed after the other,
# its two seed sets side by side, 1 core each, the machine otherwise to itself: 345-387 s and 361-382 s),
# then what the predicted state costs at 6000 steps, per training seed and pooled (400 episode pairs)
SEED=1 bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh
SEED=2 bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh
python results/fill_box_tiny_v3_s6000_seed3/true_state_s6000.py results/fill_box_tiny_v3_s6000_seed3/true_state_s6000.md 0 1 2 3
