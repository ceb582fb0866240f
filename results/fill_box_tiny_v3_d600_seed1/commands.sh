#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_d600_seed1 and (SEED=0) results/fill_box_tiny_v3_d600_seed0
# (2-core CPU machine, 2026-12-23, tasks v3): is the single-task fill_box miss of a training seed one of
# data? The pairs of results/fill_box_tiny_v3 (seed 0) and results/fill_box_tiny_v3_seed1 (CogWAM with
# separate_semantic against the no-state model, 4000 steps, side by side, 1 thread each) on twice the
# fill_box demonstrations at the same steps: 600 DART episodes (the first 300 are the episodes of the v3
# data, the same frames; the same noise and rest jitter), 87,460 training frames against 43,446.
# Evaluated on the same two seed sets (0-49 and 50-99), 1 core per evaluation, so every difference against
# the 300-demonstration pair of the same training seed is paired by evaluation seed.
# On 2026-12-23: demonstrations 207.7 s (2 workers). Seed 1: CogWAM 2724.5 s, no-state 1716.8 s of training,
# side by side; the no-state model's evaluations one after the other beside the CogWAM training (435.5 s,
# 430.1 s), CogWAM's two side by side afterwards (590.8 s, 577.6 s); its oracle_state evaluation beside the
# seed-0 trainings (930.5 s). Seed 0: CogWAM 3309.6 s, no-state 2375.5 s (their first ~15 min beside that
# evaluation); no-state evaluations beside the CogWAM training (444.0 s, 423.0 s), CogWAM's side by side
# (470.0 s, 437.5 s), its oracle_state alone (468.2 s).
set -euo pipefail
SEED=${SEED:-1}
D=data/demos-fill_box-std-600-noise0.1-rest0.02-v3
[ -d $D ] || cogwam-rl --no-progress demos tasks=[fill_box] episodes=600 workers=2 noise_std=0.1 rest_jitter=0.02 out=$D
P="tasks=[fill_box] steps=4000 threads=1 data=[$D] model.relative_slots=true seed=$SEED"
cogwam-rl --no-progress pretrain experiment=suite_tiny name=fill_box_tiny_v3_d600_sep_seed$SEED $P model.separate_semantic=true &
cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=fill_box_tiny_v3_d600_no_state_seed$SEED $P &
wait
S=results/fill_box_tiny_v3_d600_seed$SEED; CS=runs/fill_box_tiny_v3_d600_sep_seed$SEED
CN=runs/fill_box_tiny_v3_d600_no_state_seed$SEED
E="tasks=[fill_box] episodes=50 workers=1 threads=1 cache=runs/eval_cache noise_scale=0"   # one core each
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  # the 300-demonstration pair of the same training seed (seed 0's folders are named without the seed)
  if [ "$SEED" = 0 ]; then O=results/fill_box_tiny_v3/eval_noise0$([ $first = 0 ] || echo _seed50)
  else O=results/fill_box_tiny_v3_seed$SEED/eval_noise0_seed$first; fi
  cogwam-rl --no-progress evaluate checkpoint=$CN gate=sync $E seed=$first out=$R/no_state &
  cogwam-rl --no-progress evaluate checkpoint=$CS gate=event $E seed=$first out=$R/event &
  wait
  cogwam-rl compare evals=[$R/no_state,$R/event] names=[no_state,event] baseline=no_state \
    out=$S/vs_no_state_seed${first}_noise0.md
  for m in event no_state; do   # against 300 demonstrations, paired by evaluation seed
    cogwam-rl compare evals=[$O/$m,$R/$m] names=[${m}_d300,${m}_d600] baseline=${m}_d300 \
      out=$S/${m}_vs_d300_seed${first}_noise0.md
  done
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed${first}_noise0.md \
    no_state=$R/no_state event=$R/event
done
# the true state on seeds 0-49 (is the loss the Semantic State's or the state-conditioned actions'?)
R=$S/eval_noise0_seed0
cogwam-rl --no-progress evaluate checkpoint=$CS gate=oracle_state $E seed=0 out=$R/oracle_state
cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
  baseline=no_state out=$S/vs_no_state_seed0_noise0.md
python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed0_noise0.md \
  no_state=$R/no_state event=$R/event oracle_state=$R/oracle_state
for m in sep no_state; do
  mkdir -p $S/$m/checkpoint && cp runs/fill_box_tiny_v3_d600_${m}_seed$SEED/checkpoint/* $S/$m/checkpoint/
  cp runs/fill_box_tiny_v3_d600_${m}_seed$SEED/{config.yaml,summary.json} $S/$m/
  cp runs/fill_box_tiny_v3_d600_${m}_seed$SEED/plots/training.png $S/$m/
done
