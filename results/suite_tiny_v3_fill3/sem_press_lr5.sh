#!/usr/bin/env bash
# DAgger for the Semantic State alone on sequence_press, on the higher-LR second phase of the fill_box x3
# checkpoint (phase2_fill3_lr5: event sequence_press 12 / 20, but 70 with the true state, fill_box 66 / 60 and
# 70 with the true state; true_state_press.md): there the loss is its planner's (press_errors_phase2.md: a
# wrong subtask in 36 of 50 episodes). exposure_sem.sh's recipe (algo.train=semantic, stage labels, beta 0, lr
# 1e-4, noise 0) with all ten envs on sequence_press and the offline half rehearsing all five tasks'
# demonstrations (algo.demo_tasks); the action stream stays as it is. The 60-minute cap: the two phases took
# 2156.3 + 1172.8 s = 55.5 min, which leaves about 270 s: 7 iterations x 360 replanning steps (about 33 s
# each on this day's machine, exposure_press.sh). Written 2026-12-25 after true_state_press.sh; then event on
# both seed sets against the second phase's own no-state model, and the gates on seeds 0-49. Alone.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=lr5_sem_press; P=runs/suite_tiny_v3_fill3_$N; B=phase2_fill3_lr5
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/$B tasks=[sequence_press] \
  algo.demo_tasks=[sequence_press,fill_box,drawer,stack,handover] algo.train=semantic algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=7 noise_scale=0 threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/${N}_event] names=[${B}_no_state,$B,$N] \
    baseline=${B}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $P $N
