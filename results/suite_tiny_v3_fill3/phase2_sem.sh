#!/usr/bin/env bash
# Semantic-path DAgger on all five tasks for the best tasks-v3 checkpoint (phase2: SR 56.8 / 54.4, SSR 68.8 /
# 67.7, sequence_press met, gates met, fill_box missed), to ask whether its own states cost it the SSR target.
# First the diagnostic: phase2 with the true state (gate oracle_state, seeds 0-49). Then exposure_sem.sh's
# recipe (algo.train=semantic, stage labels, beta 0, lr 1e-4, noise 0; the action stream untouched) on the
# five tasks (10 envs, 2 each; the offline half rehearses all five tasks' demonstrations) with the update
# count of sem_press_lr5_dense.sh (240 per iteration). The 60-minute cap: the two phases took 2764.2 + 595.8 s
# = 56.0 min, which leaves 240 s; 5 x 240 updates took 251.8 s on this day's machine, so 4 iterations (about
# 205 s). Written 2026-12-25 afternoon, before it ran; then event on both seed sets against phase2's own
# no-state model and the gates on seeds 0-49. Alone on the machine, one job at a time.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; B=phase2; N=phase2_sem; P=runs/suite_tiny_v3_fill3_$N
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
R=$S/eval_noise0_seed0
cogwam-rl --no-progress evaluate checkpoint=$S/$B gate=oracle_state $E out=$R/${B}_oracle_state
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/$B algo.train=semantic algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=4 algo.updates=240 noise_scale=0 threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  T=; [ $first = 0 ] && T=",$R/${B}_oracle_state" && TN=",true_state"
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/${N}_event$T] names=[${B}_no_state,$B,$N${TN:-}] \
    baseline=${B}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
  TN=
done
bash $S/gates.sh $P $N
