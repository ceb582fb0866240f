#!/usr/bin/env bash
# The commands behind results/fill_box_tiny_v3_seed3 (2-core CPU machine, 2026-12-24 morning, tasks v3): the
# single-task fill_box pair of results/fill_box_tiny_v3{,_seed1,_seed2} with training seed 3, the same
# commands (results/fill_box_tiny_v3_seed1/commands.sh, without its oracle_state probe): a fourth training
# seed of the 4000-step pair, for the pooled estimate over training seeds.
# On this day: CogWAM 3087.8 s (51.5 min; 1.2-1.3 steps/s beside the no-state run, its last ~10 min alone),
# no-state 2150.9 s (35.8 min) of training, side by side, 1 thread each, the machine otherwise to itself;
# then the evaluations two side by side, 1 core each (no-state 512.3 s and 453.0 s, CogWAM 573.6 s and
# 527.0 s); 70.2 min in all.
# Afterwards, the machine to itself: the true state (582.5 s, 586.1 s, side by side), gate PPO on this
# checkpoint (990.5 s, 2 threads) and its gate's evaluations (577.4 s, 579.4 s, side by side).
set -euo pipefail
SEED=3 bash results/fill_box_tiny_v3_seed1/commands.sh
# the four training seeds pooled (400 episode pairs; the interval covers the evaluation seeds)
python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py results/fill_box_tiny_v3_seed3/pooled_training_seeds.md 0 1 2 3
# The true state on both seed sets (1 core each, side by side)
S=results/fill_box_tiny_v3_seed3
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$S/sep/checkpoint gate=oracle_state tasks=[fill_box] episodes=50 \
    workers=1 threads=1 cache=runs/eval_cache noise_scale=0 seed=$first out=$R/oracle_state &
done
wait
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
    baseline=no_state out=$S/vs_no_state_seed${first}_noise0.md
  python results/suite_tiny_v3_no_state/fill_box_outcomes.py $S/fill_box_outcomes_seed${first}_noise0.md \
    no_state=$R/no_state event=$R/event oracle_state=$R/oracle_state
done
# On-policy correction of the gate (those UPDATEs without a boundary) on this checkpoint: gate PPO with
# the costs of the simulator's true stages (the v2 recipe that met the gate targets there: needless 1,
# late 0.6, no per-UPDATE cost, lr 3e-3, KL 0.02; 40 iterations x 360 steps), fill_box only, collected at
# noise 0, 2 threads, alone (990.5 s); then its gate on both seed sets, 1 core each, side by side, paired with the pretrained gate.
S=$S P=runs/ppo_gate_fill_box_seed3 bash results/fill_box_tiny_v3_seed3/ppo_gate.sh
# Where the generated state goes wrong: UPDATEs without a stage boundary, training seeds 0-3 and the PPO gate
# (seeds 0-49)
python results/fill_box_tiny_v3_seed3/false_updates.py results/fill_box_tiny_v3_seed3/false_updates_noise0.md
