#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_sep_seed1 (2-core CPU machine, 2026-12-22, tasks v3: fill_box
# ends with "both arms: go back to rest", so that a policy must know when the N-th item is in): the recipe
# of results/suite_tiny_d300_rest02_sep_seed1 (model.separate_semantic=true, training seed 1, the run that
# met every target but fill_box on tasks v2) on the v3 demonstrations, against the no-state model
# results/suite_tiny_v3_no_state on the same data. The run had the machine to itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_sep_seed1 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=1
C=runs/suite_tiny_v3_sep_seed1; S=results/suite_tiny_v3_sep_seed1; R=$S/eval_noise0
N=results/suite_tiny_v3_no_state; V2=results/suite_tiny_d300_rest02_sep_seed1
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E out=$R/event &
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle_state $E out=$R/oracle_state &
wait
cogwam-rl --no-progress evaluate checkpoint=$C gate=oracle $E out=$R/oracle &
cogwam-rl --no-progress evaluate checkpoint=$C gate=sync $E out=$R/sync &
wait
cogwam-rl compare evals=[$R/sync,$R/event,$R/oracle,$R/oracle_state] names=[sync,event,oracle,oracle_state] \
  baseline=sync out=$S/gates_noise0.md
cogwam-rl compare evals=[$R/oracle,$R/event,$R/sync] names=[oracle,event,sync] baseline=oracle metric=regen \
  out=$S/regen_noise0.md
cogwam-rl compare evals=[$N/eval_noise0/sync,$R/event,$R/oracle_state] names=[no_state,event,oracle_state] \
  baseline=no_state out=$S/vs_no_state_noise0.md
# the same recipe and seed on the v2 data (fill_box there is task v2: a different task on the same seeds)
cogwam-rl compare evals=[$V2/eval_noise0/event,$R/event] names=[v2_event,v3_event] baseline=v2_event \
  out=$S/vs_v2_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_noise0.md no_state=$N/eval_noise0/sync event=$R/event \
  oracle_state=$R/oracle_state sync=$R/sync
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
# Do the models leave the rest pose at the start, and go back to it before the first item is in?
# (1 thread per probe, the two side by side: about 4.5 min)
P=$S/fill_box_start_probe.py
python $P /tmp/probe_a.md 50 $S/checkpoint:oracle_state &
python $P /tmp/probe_b.md 50 $N/checkpoint:sync &
wait
{ cat /tmp/probe_a.md; tail -1 /tmp/probe_b.md; } > $S/fill_box_start_noise0.md
# Seeds 50-99: event and the no-state model (the fill_box and sequence_press differences on other seeds)
T=$S/eval_noise0_seed50; E50="episodes=50 seed=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$S/checkpoint gate=event $E50 out=$T/event &
cogwam-rl --no-progress evaluate checkpoint=$N/checkpoint gate=sync $E50 out=$T/no_state &
wait
cogwam-rl compare evals=[$T/no_state,$T/event] names=[no_state,event] baseline=no_state out=$S/vs_no_state_seed50_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_seed50_noise0.md no_state=$T/no_state event=$T/event
# What the arms do before the N-th item is in (the start probe's "back at rest" turned out to be hands
# passing near rest between items): the expert, the true-state model and the no-state model on the same
# 50 seeds (1 thread per probe, the two side by side: 4.3 min; 2026-12-22)
P=$S/fill_box_arm_probe.py
python $P /tmp/arm_a.md 50 expert $S/checkpoint:oracle_state &
python $P /tmp/arm_b.md 50 $N/checkpoint:sync &
wait
{ cat /tmp/arm_a.md; tail -1 /tmp/arm_b.md; } > $S/fill_box_arms_noise0.md
# The same roles offline, on held-out demonstration frames (33 s, 1 thread)
python $S/fill_box_offline_arms.py $S/fill_box_offline_arms.md $D 1024 $S/checkpoint $N/checkpoint
