#!/usr/bin/env bash
# The semantic-path DAgger of sem_press_lr5.sh with more optimisation per collected step, inside the cap.
# sem_press_lr5.sh (7 iterations x 60 updates, 192.6 s, 58.7 min in all) gave sequence_press 16 / 14, and the
# same run resumed to 24 iterations (sem_press_lr5_long.sh, 66.3 min, over the cap) 22 / 28: the correction
# keeps paying with more updates. On 2026-12-25 (afternoon) one iteration costs about 21 s of collection and
# 0.084 s per update (a 1-iteration probe at 60 and 300 updates: 26.2 s and 46.3 s), so 5 iterations x 240
# updates (about 205 s + 11 s of loading) fit the 270 s the two phases (2156.3 + 1172.8 s) leave. Two
# candidates, fixed before either ran: A at the earlier runs' lr 1e-4, B at 3e-4. The choice between them is
# made on evaluation seeds 100-149, which no report uses: the larger sum of `event` SR on sequence_press and
# fill_box (ties: A). The chosen one is then evaluated on seeds 0-49 and 50-99 (all five tasks, against the
# second phase's own no-state model) and its gates on seeds 0-49. Alone on the machine, one job at a time.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; B=phase2_fill3_lr5
E="episodes=50 workers=10 threads=1 cache=runs/eval_cache noise_scale=0"
T5=[sequence_press,fill_box,drawer,stack,handover]
declare -A LR=([A]=1e-4 [B]=3e-4)
for c in A B; do
  N=lr5_sem_dense$c; P=runs/suite_tiny_v3_fill3_$N
  cogwam-rl --no-progress finetune algo=exposure checkpoint=$S/$B tasks=[sequence_press] algo.demo_tasks=$T5 \
    algo.train=semantic algo.decision_labels=stage algo.data=[$D] algo.beta=0 algo.beta_end=0 \
    algo.iterations=5 algo.updates=240 algo.lr=${LR[$c]} noise_scale=0 threads=2 out=$P
  mkdir -p $S/$N/checkpoint && cp $P/checkpoint/* $S/$N/checkpoint/
  cp $P/{config.yaml,summary.json,history.jsonl} $S/$N/ && cp $P/plots/exposure.png $S/$N/
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event tasks=[sequence_press,fill_box] $E seed=100 \
    out=$S/eval_noise0_seed100/${N}_event
done
R=$S/eval_noise0_seed100
cogwam-rl compare evals=[$R/lr5_sem_denseA_event,$R/lr5_sem_denseB_event] names=[A,B] baseline=A \
  out=$S/lr5_sem_dense_select_seed100_noise0.md
pick=$(python3 - "$R" <<'PY'
import json, sys
def score(c):
    g = json.load(open(f"{sys.argv[1]}/lr5_sem_dense{c}_event/metrics.json"))["metrics"]["groups"]
    return g["sequence_press/std"]["sr"] + g["fill_box/std"]["sr"]
print("B" if score("B") > score("A") else "A")
PY
)
echo "chosen on seeds 100-149: $pick"
N=lr5_sem_dense$pick; P=runs/suite_tiny_v3_fill3_$N
echo "$pick" > $S/lr5_sem_dense_chosen.txt
for first in 0 50; do
  R=$S/eval_noise0_seed$first
  cogwam-rl --no-progress evaluate checkpoint=$P gate=event $E seed=$first out=$R/${N}_event
  cogwam-rl compare evals=[$R/${B}_no_state,$R/${B}_event,$R/lr5_sem_press_event,$R/${N}_event] \
    names=[${B}_no_state,$B,lr5_sem_press,$N] baseline=${B}_no_state out=$S/$N/vs_own_no_state_seed${first}_noise0.md
done
bash $S/gates.sh $P $N
