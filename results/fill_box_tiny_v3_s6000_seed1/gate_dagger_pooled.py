"""The gate DAgger runs on the 6000-step seed-1 fill_box checkpoint against its `event` gate, pooled over
seeds 0-99: the semantic path with state labels (exposure_semantic.sh) and with the `oracle` gate's labels
(exposure_sem_stage.sh), the decision head alone with the `oracle` gate's labels (exposure_decision.sh),
and the `oracle` gate itself (oracle_gate.sh), what better decisions alone could win.

    python results/fill_box_tiny_v3_s6000_seed1/gate_dagger_pooled.py OUT.md

Intervals: the paired bootstrap over the 100 episode pairs.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_s6000_seed3"))
from true_state_s6000 import main  # noqa: E402

ARMS = {
    "CogWAM `event`": "event",
    "semantic path, state labels": "exposure_sem",
    "semantic path, oracle labels": "exposure_sem_stage",
    "decision head, oracle labels": "exposure_decision",
    "`oracle` gate": "oracle",
}
ROWS = [(f"{name} - `event`", name, "CogWAM `event`") for name in list(ARMS)[1:]]

if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]), [1], ARMS, ROWS)
