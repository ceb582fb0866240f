#!/usr/bin/env bash
# The graft's two halves (graft_sem.sh: mix12000_sem's semantic path on phase2_fill3_lr5's action stream,
# every target met on seeds 0-49 and 50-99, but two runs' work, about 113 min) trained in one capped lineage,
# each path on its own data weights (pretrain train=semantic / train=action, new; separate_semantic models
# share no parameter between the paths):
#   1. the semantic path alone from a fresh draw, mix12000's weights on the semantic batch, NS steps at the
#      suite_tiny learning rate (the action stream stays at its initial draw);
#   2. the action stream alone from (1), the fill_box x3 first phase (11000 steps, the paper's rho ramp:
#      scheduled sampling on the frozen planner's greedy predictions);
#   3. the action stream alone again, phase2_fill3_lr5's second phase (5e-4, its weights, rho 0.5) for the
#      steps the cap leaves: (CAP s - the time since the start) / 0.28 s, at most 3000;
# then the margins against a no-state model with the same physical batches' weights, steps and learning rates
# (results/suite_tiny_v3_fill3/no_state + the same second phase; phase2_fill3_lr5_no_state when it is 3000
# steps). Written 2026-12-25 evening, before it ran. The speed probe of that day (2 threads, alone): a
# train=semantic step 0.047 s, train=action 0.215 s (rho 0; 0.270 at rho 0.5, greedy), a joint step 0.246 s:
# (1) ~7 min at NS=9000, (2) ~41.5 min, which leaves (3) about 2000 steps of the 3000. Alone on the machine.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; N=${N:-decoupled}; NS=${NS:-9000}; CAP=${CAP:-3510}; T0=$(date +%s)
C=runs/suite_tiny_v3_$N
COMMON="experiment=suite_tiny threads=2 demo_episodes=300 data=[$D] model.relative_slots=true"
COMMON="$COMMON model.separate_semantic=true seed=0"
cogwam-rl --no-progress pretrain $COMMON name=suite_tiny_v3_${N}_sem train=semantic steps=$NS \
  'task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
cogwam-rl --no-progress pretrain $COMMON name=suite_tiny_v3_${N}_act1 train=action steps=11000 \
  init=runs/suite_tiny_v3_${N}_sem/checkpoint 'task_weights={fill_box:3}'
LR=5e-4; P2=$(python -c "print(max(0, min(3000, int(($CAP - ($(date +%s) - $T0)) / 0.28))))")
echo "decoupled: $(( $(date +%s) - T0 )) s so far; the second action phase gets $P2 steps"
[ "$P2" -ge 500 ] || { echo "decoupled: no time left for the second phase" >&2; exit 1; }
cogwam-rl --no-progress pretrain $COMMON name=suite_tiny_v3_$N train=action steps=$P2 \
  init=runs/suite_tiny_v3_${N}_act1/checkpoint rho=[[0.0,0.5],[1.0,0.5]] optim.lr_planner=$LR \
  optim.lr_queries=$LR optim.lr_world_action=$LR \
  'task_weights={sequence_press:3.5,fill_box:2,drawer:0.3,stack:0.3,handover:0.8}'
echo "decoupled: $(( $(date +%s) - T0 )) s for the three phases"
mkdir -p $S/$N/checkpoint && cp $C/checkpoint/* $S/$N/checkpoint/
for part in ${N}_sem ${N}_act1 $N; do
  mkdir -p $S/$N/$part && cp runs/suite_tiny_v3_$part/{config.yaml,summary.json} $S/$N/$part/
  cp runs/suite_tiny_v3_$part/plots/training.png $S/$N/$part/
done
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"; B=phase2_fill3_lr5
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$C gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/graft_mix12000_sem_event,$R/${N}_event] \
    names=[${B}_no_state,$B,graft_mix12000_sem,$N] baseline=${B}_no_state out=$S/$N/vs_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $C $N
# a second phase shorter than phase2_fill3_lr5's 3000 steps: the no-state model gets the same one (not in the
# cap: its own run), and the margins are taken against it as well
if [ "$P2" -lt 3000 ]; then
  NB=runs/suite_tiny_v3_${N}_no_state
  cogwam-rl --no-progress pretrain experiment=suite_tiny_no_state name=suite_tiny_v3_${N}_no_state \
    init=$S/no_state/checkpoint steps=$P2 threads=2 demo_episodes=300 data=[$D] model.relative_slots=true seed=0 \
    optim.lr_planner=$LR optim.lr_queries=$LR optim.lr_world_action=$LR \
    'task_weights={sequence_press:3.5,fill_box:2,drawer:0.3,stack:0.3,handover:0.8}'
  mkdir -p $S/${N}_no_state/checkpoint && cp $NB/checkpoint/* $S/${N}_no_state/checkpoint/
  cp $NB/{config.yaml,summary.json} $S/${N}_no_state/
  for first in 0 50; do
    R=$S/eval_noise0_seed$first
    cogwam-rl --no-progress evaluate checkpoint=$NB gate=sync $E seed=$first out=$R/${N}_no_state
    cogwam-rl compare evals=[$R/${N}_no_state,$R/${B}_no_state,$R/${N}_event] names=[${N}_no_state,${B}_no_state,$N] \
      baseline=${N}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
  done
fi
