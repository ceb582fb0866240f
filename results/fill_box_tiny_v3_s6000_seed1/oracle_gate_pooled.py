"""How much of what the predicted Semantic State costs is in the gate's decisions: each 6000-step CogWAM
checkpoint's `event` gate against the `oracle` gate (decisions at the sim's true stage changes, the
planner's own states) and the true state, pooled over the two seed sets and the training seeds given.

    python results/fill_box_tiny_v3_s6000_seed1/oracle_gate_pooled.py OUT.md [TRAINING_SEED ...]  # 0 1 2

Reads results/fill_box_tiny_v3_s6000_seed<t>/eval_noise0_seed{0,50}/{event,oracle,oracle_state} (the
`oracle` gate by `SEED=<t> bash results/fill_box_tiny_v3_s6000_seed1/oracle_gate.sh`). Intervals: the paired
bootstrap over the episode pairs (training seed in the episode key).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_s6000_seed3"))
from true_state_s6000 import main  # noqa: E402

ARMS = {"CogWAM `event`": "event", "`oracle` gate": "oracle", "CogWAM, true state": "oracle_state"}
ROWS = [
    ("`oracle` gate - `event`", "`oracle` gate", "CogWAM `event`"),
    ("true state - `event`", "CogWAM, true state", "CogWAM `event`"),
    ("true state - `oracle` gate", "CogWAM, true state", "`oracle` gate"),
]

if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    try:
        training_seeds = [int(a) for a in sys.argv[2:]] or [0, 1, 2]
    except ValueError:
        raise SystemExit(f"training seeds must be integers, got {sys.argv[2:]}\n{__doc__}") from None
    main(Path(sys.argv[1]), training_seeds, ARMS, ROWS)
