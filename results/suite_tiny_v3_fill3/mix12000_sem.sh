#!/usr/bin/env bash
# phase2_sem.sh's correction without the second training phase: semantic-path DAgger on all five tasks
# straight from the first mix12000 draw (SR 52.0 / 49.2, SSR 65.0 / 63.3, sequence_press 70 / 60, handover
# 46 / 46 with semantic accuracy 38.8 there, which phase2 lifted to 56.1 and handover to 72). The first phase
# took 2764.2 s = 46.1 min, which leaves 835.8 s of the 60-minute cap: 15 iterations x 240 updates (about
# 49 s each on this day's machine, plus about 12 s of loading: about 750 s). First the diagnostic: mix12000
# with the true state (oracle_state, seeds 0-49). Then event on seeds 0-49 and 50-99 against mix12000's own
# no-state model, the gates on seeds 0-49, and event on seeds 100-149 against mix12000 and phase2_sem there.
# Written 2026-12-25 afternoon, after phase2_sem (SSR 69.8 / 70.0 / 69.3), before this ran. Alone.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; B=mix12000; N=mix12000_sem; P=runs/suite_tiny_v3_fill3_$N
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
R=$S/eval_noise0_seed0
cogwam-rl --no-progress evaluate checkpoint=$S/$B gate=oracle_state $E out=$R/${B}_oracle_state
cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/$B algo.train=semantic algo.decision_labels=stage \
  algo.data=[$D] algo.beta=0 algo.beta_end=0 algo.iterations=15 algo.updates=240 noise_scale=0 threads=2 out=$P
mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  X=; XN=; [ $first = 0 ] && X=",$R/${B}_oracle_state" && XN=",true_state"
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/phase2_sem_event,$R/${N}_event$X] \
    names=[${B}_no_state,$B,phase2_sem,$N$XN] baseline=${B}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $P $N
R=$S/select_seed100
cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=100 out=$R/${N}_event
# (mix12000 was evaluated there on two tasks only, mix12000_select.sh: the comparison is with phase2_sem)
cogwam-rl compare evals=[$R/phase2_sem_event,$R/${N}_event] names=[phase2_sem,$N] baseline=phase2_sem \
  out=$S/$N/vs_phase2_sem_seed100_noise0.md
