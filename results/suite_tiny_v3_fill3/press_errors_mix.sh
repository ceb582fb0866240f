#!/usr/bin/env bash
# press_errors.sh's table for the frame-sized runs: mix12000 (training seed 0, its rerun on another machine
# from mix12000_steps.sh, seeds 1 and 2) and mix13000, first 50 evaluation seeds, noise 0. Two processes side
# by side (1 thread each), alone on the machine (2026-12-25 morning); then one table.
set -euo pipefail
S=results/suite_tiny_v3_fill3
python $S/press_errors.py /tmp/pm_A.md 50 $S/mix12000/checkpoint:event $S/mix12000_steps/checkpoint:event &
python $S/press_errors.py /tmp/pm_B.md 50 $S/mix12000_seed1/checkpoint:event $S/mix12000_seed2/checkpoint:event &
wait
python $S/press_errors.py /tmp/pm_C.md 50 $S/mix13000/checkpoint:event
{ cat /tmp/pm_A.md; grep -h '^| results' /tmp/pm_B.md /tmp/pm_C.md; } > $S/press_errors_mix.md
