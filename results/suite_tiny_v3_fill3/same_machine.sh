#!/usr/bin/env bash
# The same seed twice on one machine (mix12000.sh's command at 300 steps): identical weights? 2026-12-25, the
# machine of mix12000_steps.sh: "identical 0.0" twice (84-92 s each): the two runs, and the first against a
# third that saves a checkpoint every 100 steps (checkpointing leaves the weights alone). Across machines see
# mix12000_steps.sh.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3; W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
for r in a b; do
cogwam-rl --no-progress pretrain experiment=suite_tiny name=det_$r out=/tmp/det_$r steps=300 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W" | tail -1
done
python - <<'PY'
from safetensors.torch import load_file
a=load_file('/tmp/det_a/checkpoint/model.safetensors'); b=load_file('/tmp/det_b/checkpoint/model.safetensors')
print('identical' if all(a[k].equal(b[k]) for k in a) else 'differ', max((a[k]-b[k]).abs().max().item() for k in a))
PY
cogwam-rl --no-progress pretrain experiment=suite_tiny name=det_c out=/tmp/det_c steps=300 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W" \
  checkpoint_every=100 keep_checkpoints=8 | tail -1
python - <<'PY'
from safetensors.torch import load_file
a=load_file('/tmp/det_a/checkpoint/model.safetensors'); c=load_file('/tmp/det_c/checkpoint/model.safetensors')
print('identical' if all(a[k].equal(c[k]) for k in a) else 'differ', max((a[k]-c[k]).abs().max().item() for k in a))
PY
