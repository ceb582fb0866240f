#!/usr/bin/env bash
# The commands behind results/suite_tiny_v3_sep_seed0 (2-core CPU machine, 2026-12-23, tasks v3): the
# separate_semantic recipe of results/suite_tiny_v3_sep_seed1 with training seed 0 (the seed of
# results/suite_tiny_d300_rest02_sep on tasks v2), on the v3 demonstrations: a second training seed of
# the best recipe, against the no-state model results/suite_tiny_v3_no_state. Then two probes of the
# handover drop on v3 (offline per stage, and the transfer in closed loop). The run had the machine to
# itself (2 threads).
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh (138.9 s on this day)
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_sep_seed0 steps=11000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0   # 2891.0 s
C=runs/suite_tiny_v3_sep_seed0; S=results/suite_tiny_v3_sep_seed0; R=$S/eval_noise0
N=results/suite_tiny_v3_no_state; P=results/suite_tiny_v3_sep_seed1; V2=results/suite_tiny_d300_rest02_sep
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"     # 3.8-5.0 min per gate, two side by side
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
cogwam-rl compare evals=[$P/eval_noise0/event,$R/event] names=[seed1,seed0] baseline=seed1 out=$S/vs_seed1_noise0.md
# the same recipe and seed on the v2 data (fill_box there is task v2: a different task on the same seeds)
cogwam-rl compare evals=[$V2/eval_noise0/event,$R/event] names=[v2_event,v3_event] baseline=v2_event \
  out=$S/vs_v2_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_noise0.md no_state=$N/eval_noise0/sync event=$R/event \
  oracle_state=$R/oracle_state sync=$R/sync
mkdir -p $S/checkpoint && cp $C/checkpoint/* $S/checkpoint/ && cp $C/{config.yaml,summary.json} $S/ && cp $C/plots/training.png $S/
# Seeds 50-99: event (the no-state model's run on these seeds is in results/suite_tiny_v3_sep_seed1)
T=$S/eval_noise0_seed50; E50="episodes=50 seed=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
cogwam-rl --no-progress evaluate checkpoint=$S/checkpoint gate=event $E50 out=$T/event
cogwam-rl compare evals=[$P/eval_noise0_seed50/no_state,$T/event] names=[no_state,event] baseline=no_state \
  out=$S/vs_no_state_seed50_noise0.md
python $N/fill_box_outcomes.py $S/fill_box_outcomes_seed50_noise0.md no_state=$P/eval_noise0_seed50/no_state event=$T/event
# fill_box: the arms before the N-th item, in closed loop with the true state (probe of
# results/suite_tiny_v3_sep_seed1), then every held-out handover frame per stage offline, v2 against v3
# checkpoints of the same recipes (the handover demonstrations are the same in both datasets); 1 thread
H=$S/handover_transfer_probe.py; O=$S/handover_offline_stages.py
python $P/fill_box_arm_probe.py $S/fill_box_arms_noise0.md 50 $S/checkpoint:oracle_state
python $O $S/handover_offline_stages.md $D $S/checkpoint $V2/checkpoint $P/checkpoint \
  results/suite_tiny_d300_rest02_sep_seed1/checkpoint results/suite_tiny_v3_shared_seed0/checkpoint \
  results/suite_tiny_d300_rest02/checkpoint $N/checkpoint results/suite_tiny_d300_rest02_no_state/checkpoint
# the handover transfer in closed loop with the true state: the three v3 checkpoints and, for reference,
# separate_semantic seed 1 on v2 (handover 86 there); two probes side by side, 1 thread each
python $H /tmp/transfer_a.md 50 $S/checkpoint:oracle_state $P/checkpoint:oracle_state &
python $H /tmp/transfer_b.md 50 results/suite_tiny_v3_shared_seed0/checkpoint:oracle_state \
  results/suite_tiny_d300_rest02_sep_seed1/checkpoint:oracle_state &
wait
{ cat /tmp/transfer_a.md; tail -2 /tmp/transfer_b.md; } > $S/handover_transfer_noise0.md
