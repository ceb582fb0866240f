#!/usr/bin/env bash
# On-policy correction of the gate on the 6000-step seed-1 CogWAM checkpoint, the training seed whose
# predicted state still costs the most at 6000 steps (true state +7.0 [+2, +12] over `event`,
# results/fill_box_tiny_v3_s6000_seed3/true_state_s6000.md): gate PPO with the recipe run on the 4000-step
# seed-3 checkpoint (needless 1, late 0.6, no per-UPDATE cost, lr 3e-3, KL 0.02, 40 iterations, fill_box
# only, noise 0; results/fill_box_tiny_v3_seed3/ppo_gate.sh), 2 threads, alone (1048.5 s, 2026-12-24);
# its gate's evaluations 440.6 s and 502.3 s, side by side. Run after commands.sh and
# SEED=1 bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1 P=runs/ppo_gate_fill_box_s6000_seed1 bash results/fill_box_tiny_v3_seed3/ppo_gate.sh
