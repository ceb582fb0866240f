#!/usr/bin/env bash
# Gate PPO with a cost per no-op UPDATE (an UPDATE that wrote the carried state back unchanged) from the
# 300-demonstration checkpoint results/suite_tiny_d300 (2-core CPU machine, 2026-12-17). Collection and
# evaluation at noise_scale=0, the setting of the checkpoint's best figures; one job at a time, 2 threads.
# Evaluation: the same 50 seeds per task as results/suite_tiny_d300/eval_noise0, paired with the
# pretrained gate's event_noop records (the same records as eval_noise0/event, with the no-op field).
set -euo pipefail
C=results/suite_tiny_d300
F=$C/finetune
P="algo=ppo_gate checkpoint=$C noise_scale=0 algo.regen_cost=0.0"
cogwam-rl --no-progress finetune $P algo.noop_cost=0.5 algo.lr=1e-3 out=runs/d300_ppo_noop       # 635 s
cogwam-rl --no-progress finetune $P algo.noop_cost=1.0 algo.stale_cost=0.2 algo.lr=3e-3 algo.kl_coef=0.02 \
  out=runs/d300_ppo_noop_fast                                                                    # 439 s
cp -r runs/d300_ppo_noop_fast runs/d300_ppo_noop_fast_it40   # the 40-iteration checkpoint (ppo_noop_fast)
cogwam-rl --no-progress finetune $P algo.noop_cost=1.0 algo.stale_cost=0.2 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=80 resume=true out=runs/d300_ppo_noop_fast                                     # +414 s
cogwam-rl --no-progress finetune $P algo.noop_cost=1.0 algo.stale_cost=0.2 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=80 algo.regen_cost=0.1 out=runs/d300_ppo_noop_regen                          # 942 s
cp -r runs/d300_ppo_noop_fast runs/d300_ppo_noop_fast_it80   # the 80-iteration checkpoint (ppo_noop_fast80)
cogwam-rl --no-progress finetune $P algo.noop_cost=1.0 algo.stale_cost=0.2 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=120 resume=true out=runs/d300_ppo_noop_fast                                    # +430 s
E="gate=event episodes=50 workers=10 threads=2 cache=runs/eval_cache_noop noise_scale=0 timelines=false"
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop $E out=$F/eval/ppo_noop
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop_fast_it40 $E out=$F/eval/ppo_noop_fast
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop_fast_it80 $E out=$F/eval/ppo_noop_fast80
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop_fast $E out=$F/eval/ppo_noop_fast120
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop_regen $E out=$F/eval/ppo_noop_regen
R=$C/eval_noise0
for m in success regen; do  # compare.md, compare_regen.md
  sfx=$([ $m = regen ] && echo _regen || echo "")
  cogwam-rl compare evals=[$R/event_noop,$F/eval/ppo_noop,$F/eval/ppo_noop_fast,$F/eval/ppo_noop_fast80,$F/eval/ppo_noop_regen,$F/eval/ppo_noop_fast120,$R/oracle,$R/sync] \
    names=[event,ppo_noop,ppo_noop_fast,ppo_noop_fast80,ppo_noop_regen,ppo_noop_fast120,oracle,sync] baseline=event metric=$m out=$F/compare$sfx.md
done
# the chosen run (ppo_noop_fast80) on 50 more seeds per task, 50-99, that no setting was compared on
S="episodes=50 seed=50 workers=10 threads=2 cache=runs/eval_cache_noop noise_scale=0 timelines=false"
cogwam-rl --no-progress evaluate checkpoint=$C/checkpoint gate=event $S out=$F/eval_seed50/event
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop_fast_it80 gate=event $S out=$F/eval_seed50/ppo_noop_fast80
cogwam-rl --no-progress evaluate checkpoint=$C/checkpoint gate=oracle $S out=$F/eval_seed50/oracle
for m in success regen; do
  sfx=$([ $m = regen ] && echo _regen || echo "")
  cogwam-rl compare evals=[$F/eval_seed50/event,$F/eval_seed50/ppo_noop_fast80,$F/eval_seed50/oracle] \
    names=[event,ppo_noop_fast80,oracle] baseline=event metric=$m out=$F/compare_seed50$sfx.md
done
# runs/d300_<run>/{checkpoint,config.yaml,summary.json,history.jsonl,plots} -> $F/<run>/
# (ppo_noop_fast = runs/d300_ppo_noop_fast_it40, ppo_noop_fast80 = runs/d300_ppo_noop_fast_it80,
# ppo_noop_fast120 = runs/d300_ppo_noop_fast). The evaluations ran into runs/ft_eval/ and were copied here.
# the pretrained gate's baseline ran with threads=1, the fine-tuned gates with threads=2: the baseline again
# with 2 threads, into a fresh cache (the cache key leaves out the thread count)
cogwam-rl --no-progress evaluate checkpoint=$C/checkpoint gate=event episodes=50 workers=10 threads=2 \
  cache=runs/eval_cache_t2 noise_scale=0 timelines=false out=$F/eval/event_threads2
cogwam-rl compare evals=[$F/eval/event_threads2,$R/event_noop,$F/eval/ppo_noop_fast80] \
  names=[event_threads2,event_threads1,ppo_noop_fast80] baseline=event_threads2 metric=regen out=$F/compare_threads_regen.md

# --- 2026-12-18: costs from the sim's true stages (algo.needless_cost, algo.late_cost) ---
# ppo_needless: from the pretrained checkpoint, needless_cost + stale_cost, 80 iterations      # 804 s
cogwam-rl --no-progress finetune $P algo.needless_cost=1.0 algo.stale_cost=0.5 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=80 out=runs/d300_ppo_needless
# ppo_noop80_needless: a second stage on ppo_noop_fast80 (its checkpoint is the base; the KL is to its gate)
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.noop_cost=1.0 algo.stale_cost=0.2 algo.needless_cost=0.5 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 out=runs/d300_ppo_noop80_needless                                         # 396 s, tests beside it
# ppo_noop80_oracle: the same second stage with late_cost in place of stale_cost (killed at iteration 5 while
# an evaluation starved it, then resumed with resume=true; 331 s of the resumed part)
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.noop_cost=1.0 algo.needless_cost=0.5 algo.late_cost=0.3 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 out=runs/d300_ppo_noop80_oracle
# ppo_noop80_oracle_nonoop: the second stage with the two oracle costs only (no noop_cost)       # 451 s
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.needless_cost=1.0 algo.late_cost=0.3 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 out=runs/d300_ppo_noop80_oracle_nonoop
# the same with training seed 1 (the run-to-run spread)
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.needless_cost=1.0 algo.late_cost=0.3 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 seed=1 out=runs/d300_ppo_noop80_oracle_nonoop_seed1                      # 476 s
# ppo_noop80_oracle_late06 (2026-12-18): the same second stage with twice the late cost          # 663 s
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.needless_cost=1.0 algo.late_cost=0.6 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 out=runs/d300_ppo_noop80_oracle_late06
for r in ppo_needless ppo_noop80_needless ppo_noop80_oracle ppo_noop80_oracle_nonoop ppo_noop80_oracle_nonoop_seed1 \
  ppo_noop80_oracle_late06; do
  cogwam-rl --no-progress evaluate checkpoint=runs/d300_$r $E out=$F/eval/$r
done
# seeds 50-99 (held out): the second-stage runs, and sync for the SR comparison
for r in ppo_noop80_needless ppo_noop80_oracle ppo_noop80_oracle_nonoop ppo_noop80_oracle_nonoop_seed1 \
  ppo_noop80_oracle_late06; do
  cogwam-rl --no-progress evaluate checkpoint=runs/d300_$r gate=event $S out=$F/eval_seed50/$r
done
cogwam-rl --no-progress evaluate checkpoint=$C/checkpoint gate=sync $S out=$F/eval_seed50/sync
# the tables: per seed set, against the pretrained gate (SR and regenerations), oracle (regenerations)
# and sync (SR); on seeds 0-49 the pretrained gate is eval_noise0/event_noop, on 50-99 eval_seed50/event
RUNS="ppo_noop_fast80 ppo_needless ppo_noop80_needless ppo_noop80_oracle ppo_noop80_oracle_nonoop ppo_noop80_oracle_nonoop_seed1
  ppo_noop80_oracle_late06"
for set in eval eval_seed50; do
  if [ $set = eval ]; then base=$R/event_noop; ref=$R; sfx=""; else base=$F/eval_seed50/event; ref=$F/eval_seed50; sfx=_seed50; fi
  evals=$base; names=event
  for r in $RUNS; do
    [ -d $F/$set/$r ] && { evals=$evals,$F/$set/$r; names=$names,$r; }
  done
  cogwam-rl compare evals=[$evals,$ref/oracle,$ref/sync] names=[$names,oracle,sync] baseline=event metric=success out=$F/compare_needless$sfx.md
  cogwam-rl compare evals=[$evals,$ref/oracle,$ref/sync] names=[$names,oracle,sync] baseline=event metric=regen out=$F/compare_needless${sfx}_regen.md
  cogwam-rl compare evals=[$ref/oracle,$evals] names=[oracle,$names] baseline=oracle metric=regen out=$F/compare_needless${sfx}_vs_oracle.md
  cogwam-rl compare evals=[$ref/sync,$evals] names=[sync,$names] baseline=sync metric=success out=$F/compare_needless${sfx}_vs_sync.md
done
# ppo_noop80_oracle_late06_seed1 (2026-12-18, after the tables above; not in the compare tables): training seed 1
cogwam-rl --no-progress finetune algo=ppo_gate checkpoint=$F/ppo_noop_fast80 noise_scale=0 algo.regen_cost=0.0 \
  algo.needless_cost=1.0 algo.late_cost=0.6 algo.lr=3e-3 algo.kl_coef=0.02 \
  algo.iterations=40 seed=1 out=runs/d300_ppo_noop80_oracle_late06_seed1                      # 447 s
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop80_oracle_late06_seed1 $E out=$F/eval/ppo_noop80_oracle_late06_seed1
cogwam-rl --no-progress evaluate checkpoint=runs/d300_ppo_noop80_oracle_late06_seed1 gate=event $S \
  out=$F/eval_seed50/ppo_noop80_oracle_late06_seed1
