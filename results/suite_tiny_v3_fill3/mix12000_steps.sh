#!/usr/bin/env bash
# Checkpoint selection, step 1 of 2: the mix12000.sh training (same data, weights, 12000 steps, training seed
# 0) again, keeping every 500-step checkpoint from 8500 on (checkpoint_every and keep_checkpoints touch
# neither the data order nor the optimiser), then a check that its step 12000 is the committed mix12000
# checkpoint, bit for bit. Step 2, the selection on evaluation seeds 100-149 and the report on 0-99:
# mix12000_select.sh. Ran 2026-12-25 (3.4-3.7 steps/s, 3588.5 s = 59.8 min, the machine to itself): step
# 12000 is NOT the committed checkpoint (weights 33% apart in relative norm, validation close: action MSE
# 0.0492 against 0.0490, subtask match 0.958 against 0.979). The same seed on another day's machine is
# another draw of the recipe: CPU float rounding differs between machines and grows over 12000 steps.
set -euo pipefail
D=data/demos-all-std-300-noise0.1-rest0.02-v3          # made in results/suite_tiny_v3_no_state/commands.sh
S=results/suite_tiny_v3_fill3; C=runs/suite_tiny_v3_mix12000_steps; W='task_weights={fill_box:1.8,drawer:0.5,stack:0.7}'
cogwam-rl --no-progress pretrain experiment=suite_tiny name=suite_tiny_v3_mix12000_steps steps=12000 threads=2 \
  demo_episodes=300 data=[$D] model.relative_slots=true model.separate_semantic=true seed=0 "$W" \
  checkpoint_every=500 keep_checkpoints=8
python - "$C/checkpoints/step_12000/model.safetensors" "$S/mix12000/checkpoint/model.safetensors" <<'PY'
import sys
from safetensors.torch import load_file
a, b = (load_file(p) for p in sys.argv[1:])
same = a.keys() == b.keys() and all(a[k].equal(b[k]) for k in a)
print(f"step 12000 {'is' if same else 'is NOT'} the committed mix12000 checkpoint ({len(a)} tensors)")
PY
