"""1.5x the steps on the same 300 `fill_box` demonstrations, training seed 1, pooled over the two seed
sets: each 6000-step model against the 4000-step model of the same recipe and seed, and CogWAM `event`
against the no-state model at each budget.

    python results/fill_box_tiny_v3_s6000_seed1/pooled_s6000.py OUT.md

Reads results/fill_box_tiny_v3_s6000_seed1 and results/fill_box_tiny_v3_seed1. Intervals: the paired
bootstrap over the 100 episode pairs; they cover the evaluation seeds, not another training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_d600_seed1"))
from pooled_d600 import table  # noqa: E402
from pooled_training_seeds import episodes  # noqa: E402

FOLDERS = {4000: "results/fill_box_tiny_v3_seed1", 6000: "results/fill_box_tiny_v3_s6000_seed1"}


def main(out: Path) -> None:
    arms = {
        f"{name}, {steps}": [r for first in (0, 50) for r in episodes(f"{f}/eval_noise0_seed{first}/{m}", 1)]
        for steps, f in FOLDERS.items()
        for name, m in (("CogWAM `event`", "event"), ("no-state", "no_state"))
    }
    rows = [
        ("CogWAM `event`: 6000 - 4000 steps", "CogWAM `event`, 6000", "CogWAM `event`, 4000"),
        ("no-state: 6000 - 4000 steps", "no-state, 6000", "no-state, 4000"),
        ("4000 steps: CogWAM - no-state", "CogWAM `event`, 4000", "no-state, 4000"),
        ("6000 steps: CogWAM - no-state", "CogWAM `event`, 6000", "no-state, 6000"),
    ]
    out.write_text(table("pooled (training seed 1; seeds 0-99)", arms, rows))
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
