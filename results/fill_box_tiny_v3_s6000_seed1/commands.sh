#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_s6000_seed1 (2-core CPU machine, 2026-12-23, tasks v3): does
# the state-conditioned action stream need more passes over each demonstration? The single-task pair of
# results/fill_box_tiny_v3_seed1 (training seed 1, the seed that lost: CogWAM with separate_semantic against
# the no-state model on the 300 fill_box demonstrations of the v3 data) with 6000 steps instead of 4000
# (1.5x the passes; 8000 would not fit the 60-minute cap on 2 cores), each training alone on the machine
# (2 threads), one after the other. Evaluated on the same two seed sets (0-49 and 50-99), 1 core per
# evaluation, so every difference against the 4000-step pair is paired by evaluation seed.
# On 2026-12-23 (the machine to itself throughout): CogWAM 3025.8 s (50.4 min), no-state 2112.4 s (35.2 min) of
# training; the evaluations two side by side, 1 core each (seeds 0-49: 433 s; seeds 50-99: 459 s).
# Other training seeds: SEED=2 bash results/fill_box_tiny_v3_s6000_seed1/commands.sh (results/..._seed2).
set -euo pipefail
SEED=${SEED:-1}
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
P="tasks=[fill_box] steps=6000 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=$SEED"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=fill_box_tiny_v3_s6000_sep_seed$SEED $P model.separate_semantic=true
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=fill_box_tiny_v3_s6000_no_state_seed$SEED $P
S=results/fill_box_tiny_v3_s6000_seed$SEED; CS=runs/fill_box_tiny_v3_s6000_sep_seed$SEED
CN=runs/fill_box_tiny_v3_s6000_no_state_seed$SEED
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"   # one core each
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  O=results/fill_box_tiny_v3_seed$SEED/eval_noise0_seed$first        # the 4000-step pair of the same seed
  if [ "$SEED" = 0 ]; then   # seed 0's 4000-step pair predates the _seed0 suffix
    O=results/fill_box_tiny_v3/eval_noise0; if [ $first = 50 ]; then O=${O}_seed50; fi
  fi
  cogwam-rl --no-progress evaluate checkpoint=$CN gate=sync $E seed=$first out=$R/no_state &
  cogwam-rl --no-progress evaluate checkpoint=$CS gate=event $E seed=$first out=$R/event &
  wait
  cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,event] baseline=no_state \
    out=$S/vs_no_state_seed${first}_noise0.md
  for m in event no_state; do   # against 4000 steps, paired by evaluation seed
    cogwam-rl compare evals=[$O/$m,$R/$m] names=[${m}_s4000,${m}_s6000] baseline=${m}_s4000 \
      out=$S/${m}_vs_s4000_seed${first}_noise0.md
  done
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed${first}_noise0.md \
    no_state=$R/no_state event=$R/event
done
H=results/fill_box_tiny_v3_s6000_seed1                 # the scripts
python $H/pooled_s6000.py $S/pooled_s6000.md $SEED     # the two seed sets pooled (100 episode pairs)
if [ "$SEED" = 1 ]; then python $H/passes.py $S/passes.png; fi   # SR against passes per demonstration (with the d600 pair)
for m in sep no_state; do
  mkdir -p $S/$m/checkpoint && cp runs/fill_box_tiny_v3_s6000_${m}_seed$SEED/checkpoint/* $S/$m/checkpoint/
  cp runs/fill_box_tiny_v3_s6000_${m}_seed$SEED/{config.yaml,summary.json} $S/$m/
  cp runs/fill_box_tiny_v3_s6000_${m}_seed$SEED/plots/training.png $S/$m/
done
