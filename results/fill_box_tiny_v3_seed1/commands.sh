#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_seed1 (2-core CPU machine, 2026-12-23, tasks v3): the
# single-task pair of results/fill_box_tiny_v3 (CogWAM with separate_semantic against the no-state model,
# trained on the fill_box episodes of the v3 data only, 4000 steps, side by side, 1 thread each) with
# training seed 1 instead of 0 (SEED=2 bash results/fill_box_tiny_v3_seed1/commands.sh makes
# results/fill_box_tiny_v3_seed2): is the Semantic State's fill_box gain of a single-task run robust to the
# training seed? Evaluated on the same two seed sets (0-49 and 50-99), 1 core per evaluation.
# On 2026-12-23 (seed 1): CogWAM 2412.5 s, no-state 1604.5 s (27.0 min) of training; the no-state model's two
# evaluations ran one after the other beside the CogWAM training (294.2 s, 318.3 s), CogWAM's two side by
# side afterwards (437.3 s, 440.5 s), its oracle_state evaluation beside the seed-2 trainings.
set -euo pipefail
SEED=${SEED:-1}
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
P="tasks=[fill_box] steps=4000 threads=1 demo_episodes=300 data=[$D] model.relative_slots=true seed=$SEED"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=fill_box_tiny_v3_sep_seed$SEED $P model.separate_semantic=true &
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=fill_box_tiny_v3_no_state_seed$SEED $P &
wait
S=results/fill_box_tiny_v3_seed$SEED; CS=runs/fill_box_tiny_v3_sep_seed$SEED; CN=runs/fill_box_tiny_v3_no_state_seed$SEED
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"   # one core each
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$CN gate=sync $E seed=$first out=$R/no_state &
  cogwam-rl --no-progress evaluate checkpoint=$CS gate=event $E seed=$first out=$R/event &
  wait
  cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,event] baseline=no_state \
    out=$S/vs_no_state_seed${first}_noise0.md
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed${first}_noise0.md \
    no_state=$R/no_state event=$R/event
done
# the true state on seeds 0-49 (is the miss the Semantic State's or the state-conditioned actions'?); seed 1 only
if [ "$SEED" = 1 ]; then
  R=$S/eval_noise0_seed0
  cogwam-rl --no-progress evaluate checkpoint=$CS gate=oracle_state $E seed=0 out=$R/oracle_state   # 594.4 s
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
    baseline=no_state out=$S/vs_no_state_seed0_noise0.md
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed0_noise0.md \
    no_state=$R/no_state event=$R/event oracle_state=$R/oracle_state
fi
for m in sep no_state; do
  mkdir -p $S/$m/checkpoint && cp runs/fill_box_tiny_v3_${m}_seed$SEED/checkpoint/* $S/$m/checkpoint/
  cp runs/fill_box_tiny_v3_${m}_seed$SEED/{config.yaml,summary.json} $S/$m/
  cp runs/fill_box_tiny_v3_${m}_seed$SEED/plots/training.png $S/$m/
done
