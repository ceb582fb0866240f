#!/usr/bin/env bash
# press_errors.sh's table for the fill_box x3 checkpoint's continuations (2026-12-25): its second phases at 2e-4
# (phase2_fill3) and 5e-4 (phase2_fill3_lr5), and the sequence_press DAgger (exposure_press), with the first
# phase (sep_seed0) again for reference; first 50 evaluation seeds, noise 0. Two processes side by side
# (1 thread each), alone on the machine; then one table.
set -euo pipefail
S=results/suite_tiny_v3_fill3
python $S/press_errors.py /tmp/pp_A.md 50 $S/phase2_fill3/checkpoint:event $S/phase2_fill3_lr5/checkpoint:event &
python $S/press_errors.py /tmp/pp_B.md 50 $S/exposure_press/checkpoint:event $S/sep_seed0/checkpoint:event &
wait
{ cat /tmp/pp_A.md; grep -h '^| results' /tmp/pp_B.md; } > $S/press_errors_phase2.md
