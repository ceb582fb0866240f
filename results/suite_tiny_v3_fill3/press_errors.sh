#!/usr/bin/env bash
# press_errors.md: the first wrong subtask on sequence_press and which arm moved first, for the unweighted
# seed-0 checkpoint, the fill_box-weighted one, the graft (graft.sh) and sem_blind (sem_blind.sh), first 50
# evaluation seeds, noise 0. Two processes side by side (1 thread each), alone; then one table. Then the
# unweighted runs of training seeds 1 and 2 (sequence_press 46 and 16) and the weighted ones (4 and 0), the
# same way, appended.
set -euo pipefail
S=results/suite_tiny_v3_fill3
python $S/press_errors.py /tmp/pe_A.md 50 results/suite_tiny_v3_sep_seed0/checkpoint:event $S/graft/checkpoint:event &
python $S/press_errors.py /tmp/pe_B.md 50 $S/sep_seed0/checkpoint:event $S/sem_blind/checkpoint:event &
wait
{ cat /tmp/pe_A.md; grep '^| results' /tmp/pe_B.md; } > $S/press_errors.md
{ grep -v '^| results' /tmp/pe_B.md; grep '^| results.*sem_blind' /tmp/pe_B.md; } > $S/sem_blind/press_errors.md
python $S/press_errors.py /tmp/pe_C.md 50 results/suite_tiny_v3_sep_seed1/checkpoint:event &
python $S/press_errors.py /tmp/pe_D.md 50 results/suite_tiny_v3_sep_seed2/checkpoint:event &
wait
grep -h '^| results' /tmp/pe_C.md /tmp/pe_D.md >> $S/press_errors.md
python $S/press_errors.py /tmp/pe_E.md 50 $S/sep_seed1/checkpoint:event &
python $S/press_errors.py /tmp/pe_F.md 50 $S/sep_seed2/checkpoint:event &
wait
grep -h '^| results' /tmp/pe_E.md /tmp/pe_F.md >> $S/press_errors.md
