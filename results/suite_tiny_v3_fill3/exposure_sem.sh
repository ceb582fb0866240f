#!/usr/bin/env bash
# DAgger for the Semantic State alone on the fill_box-weighted checkpoint (sep_seed0: fill_box met, +46.0
# [+30, +60], but sequence_press 10, its semantic accuracy 91.5 -> 58.5 under the weights, and SSR 63.2 while
# the true state gives 70.9 on the same action stream). `algo=exposure algo.train=semantic` rolls the policy
# out with its own gate and states on all five tasks (10 envs, 2 per task; beta 0: the expert never executes),
# labels every visited decision point with the sim's truth and the `oracle` gate's decisions
# (decision_labels=stage), and trains only the semantic path (sem_encoder + sem_planner) on half on-policy,
# half unweighted demonstration samples of all five tasks; the action stream stays as pretrained, so what
# fill_box's weights gave it is kept. 24 iterations x 360 replanning steps, noise 0, 2 threads, alone.
# Then its gates on both seed sets, against the weighted no-state model and the checkpoint before.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; P=runs/suite_tiny_v3_fill3_exposure_sem; N=exposure_sem
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/sep_seed0 algo.train=semantic \
  algo.decision_labels=stage algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=24 noise_scale=0 \
  threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/no_state,$R/event,$R/${N}_event] names=[no_state,fill3,fill3_$N] \
    baseline=no_state out=$S/${N}_vs_no_state_seed${first}_noise0.md
done
R=$S/eval_noise0_seed0
for gate in oracle sync; do
  cogwam-rl --no-progress evaluate checkpoint=$P gate=$gate $E out=$R/${N}_$gate
done
cogwam-rl compare evals=[$R/${N}_sync,$R/${N}_event,$R/${N}_oracle,$R/oracle_state] \
  names=[sync,event,oracle,oracle_state] baseline=sync out=$S/${N}_gates_noise0.md
cogwam-rl compare evals=[$R/${N}_oracle,$R/${N}_event,$R/${N}_sync] names=[oracle,event,sync] baseline=oracle \
  metric=regen out=$S/${N}_regen_noise0.md
