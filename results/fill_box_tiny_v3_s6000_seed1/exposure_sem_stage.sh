#!/usr/bin/env bash
# DAgger for the semantic path with the `oracle` gate's labels on a 6000-step CogWAM checkpoint (SEED,
# default 1: results/fill_box_tiny_v3_s6000_seed$SEED; `SEED=0|2 bash ...` for the other training seeds):
# exposure_semantic.sh's run (algo.train=semantic: sem_encoder + sem_planner, the gate and the states it
# writes; the action stream as pretrained) with algo.decision_labels=stage, so that a decision is labelled
# UPDATE only where the sim's true stage count differs from the one at the policy's last UPDATE (where the
# state labels asked again at every step after a wrong state was written back: 28-31 regenerations an
# episode). The generation target is still the true state. The decision head alone on the same labels
# (exposure_decision.sh) changed no outcome. 16 iterations x 360 replanning steps of 10 fill_box envs, beta 0,
# noise 0, 2 threads, alone. Then its gate on both seed sets, 1 core each, side by side.
set -euo pipefail
SEED=${SEED:-1}; S=results/fill_box_tiny_v3_s6000_seed$SEED; N=exposure_sem_stage
P=runs/exposure_sem_stage_fill_box_s6000_seed$SEED
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep tasks=[fill_box] algo.train=semantic \
  algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=16 noise_scale=0 threads=2 out=$P
bash results/fill_box_tiny_v3_s6000_seed1/eval_exposure.sh $S $P $N
