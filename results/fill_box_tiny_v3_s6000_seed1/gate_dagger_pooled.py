"""The gate DAgger runs on 6000-step fill_box checkpoints against their `event` gate, pooled over seeds
0-99: the semantic path with state labels (exposure_semantic.sh) and with the `oracle` gate's labels
(exposure_sem_stage.sh), the decision head alone with the `oracle` gate's labels (exposure_decision.sh),
and the `oracle` gate itself (oracle_gate.sh), what better decisions alone could win.

    python results/fill_box_tiny_v3_s6000_seed1/gate_dagger_pooled.py OUT.md               # seed 1, all runs
    python results/fill_box_tiny_v3_s6000_seed1/gate_dagger_pooled.py OUT.md 0 1 2         # oracle labels

Without training seeds: every run on training seed 1. With them: the runs made on each of them (the
semantic path with the `oracle` gate's labels, `SEED=<t> bash .../exposure_sem_stage.sh`), per seed and
pooled. Intervals: the paired bootstrap over the episode pairs (training seed in the episode key).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_s6000_seed3"))
from true_state_s6000 import main  # noqa: E402

EVENT = "CogWAM `event`"
ARMS = {
    EVENT: "event",
    "semantic path, state labels": "exposure_sem",
    "semantic path, oracle labels": "exposure_sem_stage",
    "decision head, oracle labels": "exposure_decision",
    "`oracle` gate": "oracle",
}
SEEDED = ("semantic path, oracle labels", "`oracle` gate")


def rows(names) -> list[tuple[str, str, str]]:
    return [(f"{name} - `event`", name, EVENT) for name in names]


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    try:
        seeds = [int(a) for a in sys.argv[2:]]
    except ValueError:
        raise SystemExit(f"training seeds must be integers, got {sys.argv[2:]}\n{__doc__}") from None
    if not seeds:
        main(Path(sys.argv[1]), [1], ARMS, rows(list(ARMS)[1:]))
    else:
        main(Path(sys.argv[1]), seeds, {n: ARMS[n] for n in (EVENT, *SEEDED)}, rows(SEEDED))
