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
python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py results/fill_box_tiny_v3_seed2/pooled_training_seeds.md 0 1 2
# The true state, added afterwards (1 core each, side by side: 394.1 s and 396.6 s): seed 2 on seeds 0-49,
# seed 1 on seeds 50-99
for spec in "2 0" "1 50"; do
  set -- $spec; S=results/fill_box_tiny_v3_seed$1; R=$S/eval_noise0_seed$2
  cogwam-rl --no-progress evaluate checkpoint=$S/sep/checkpoint gate=oracle_state tasks=[fill_box] episodes=50 \
    workers=1 threads=1 cache=runs/eval_cache noise_scale=0 seed=$2 out=$R/oracle_state
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
    baseline=no_state out=$S/vs_no_state_seed$2_noise0.md
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed$2_noise0.md \
    no_state=$R/no_state event=$R/event oracle_state=$R/oracle_state
done
