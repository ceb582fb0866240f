#!/usr/bin/env bash
# DAgger for the gate's timing alone on the 6000-step seed-1 CogWAM checkpoint. The `oracle` gate (UPDATE
# exactly when the sim's stage count changes; the content still the model's) wins +8.0 and +2.0 over
# `event` here (oracle_gate.sh): the event gate answers a transition 4.5 ticks late. Neither gate PPO
# (ppo_gate*.sh) nor semantic-path DAgger with state labels (exposure_semantic.sh: 28-31 regenerations an
# episode, most no-ops) finds that. `algo.train=decision algo.decision_labels=stage` rolls the policy out
# with its own gate and states (beta 0), labels every visited decision with the oracle gate's (UPDATE iff
# the true stage count differs from the one at the policy's last UPDATE) and trains the decision head alone
# (LayerNorm + linear on the decision slot's features) on the decision cross-entropy, half on-policy, half
# demonstration rows; states, generation and actions stay exactly as pretrained. 16 iterations x 360
# replanning steps of 10 fill_box envs, noise 0, 2 threads, alone. Then its gate on both seed sets, 1 core
# each, side by side.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1; P=runs/exposure_decision_fill_box_s6000_seed1; N=exposure_decision
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep tasks=[fill_box] algo.train=decision \
  algo.decision_labels=stage algo.lr=1e-3 algo.updates=100 algo.batch_size=64 \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=16 noise_scale=0 threads=2 out=$P
bash results/fill_box_tiny_v3_s6000_seed1/eval_exposure.sh $S $P $N
