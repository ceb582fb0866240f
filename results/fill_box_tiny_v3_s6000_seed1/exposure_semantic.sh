#!/usr/bin/env bash
# DAgger for the Semantic State alone on the 6000-step seed-1 CogWAM checkpoint: the `oracle` gate shows
# that better decisions alone would win +8.0 and +2.0 there (oracle_gate.sh), which gate PPO does not find
# (ppo_gate.sh, ppo_gate_t3.sh: the head stays or becomes again near-deterministic). `algo=exposure
# algo.train=semantic` rolls the policy out with its own gate and states (beta 0: the expert never
# executes), labels every visited decision point with the sim's truth, and trains only the semantic path
# (sem_encoder + sem_planner: the gate and the state it writes) on half on-policy, half demonstration
# samples; the action stream stays as pretrained. 16 iterations x 360 replanning steps of 10 fill_box envs,
# noise 0, 2 threads, alone. Then its gate on both seed sets, 1 core each, side by side.
set -euo pipefail
S=results/fill_box_tiny_v3_s6000_seed1; P=runs/exposure_sem_fill_box_s6000_seed1; N=exposure_sem
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep tasks=[fill_box] algo.train=semantic \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=16 noise_scale=0 threads=2 out=$P
bash results/fill_box_tiny_v3_s6000_seed1/eval_exposure.sh $S $P $N
