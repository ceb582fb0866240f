"""1.5x the steps on the same 300 `fill_box` demonstrations, pooled over the two seed sets (and over the
training seeds given): each 6000-step model against the 4000-step model of the same recipe and training
seed, and CogWAM `event` against the no-state model at each budget.

    python results/fill_box_tiny_v3_s6000_seed1/pooled_s6000.py OUT.md [TRAINING_SEED ...]   # default: 1

Reads results/fill_box_tiny_v3_s6000_seed<t> and the 4000-step pair of the same training seed
(results/fill_box_tiny_v3_seed<t>, or results/fill_box_tiny_v3 for seed 0). Intervals: the paired
bootstrap over the episode pairs (training seed in the episode key); they cover the evaluation seeds,
not another training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_d600_seed1"))
from pooled_d600 import table  # noqa: E402
from pooled_training_seeds import RUNS, episodes  # noqa: E402  (the 4000-step folders)

SETS = {"0-49": 0, "50-99": 50}
ARMS = (("CogWAM `event`", "event", 1), ("no-state", "no_state", 0))  # name, folder, index in RUNS


def _path(steps: int, t: int, s: str, m: str, i: int) -> str:
    if steps == 4000:
        return RUNS[t][s][i]
    return f"results/fill_box_tiny_v3_s6000_seed{t}/eval_noise0_seed{SETS[s]}/{m}"


def main(out: Path, seeds: list[int]) -> None:
    arms = {
        f"{name}, {steps}": [r for t in seeds for s in SETS for r in episodes(_path(steps, t, s, m, i), t)]
        for steps in (4000, 6000)
        for name, m, i in ARMS
    }
    rows = [
        ("CogWAM `event`: 6000 - 4000 steps", "CogWAM `event`, 6000", "CogWAM `event`, 4000"),
        ("no-state: 6000 - 4000 steps", "no-state, 6000", "no-state, 4000"),
        ("4000 steps: CogWAM - no-state", "CogWAM `event`, 4000", "no-state, 4000"),
        ("6000 steps: CogWAM - no-state", "CogWAM `event`, 6000", "no-state, 6000"),
    ]
    which = "training seed" + ("s " if len(seeds) > 1 else " ") + ", ".join(map(str, seeds))
    out.write_text(table(f"pooled ({which}; seeds 0-99)", arms, rows))
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    try:
        training_seeds = [int(a) for a in sys.argv[2:]] or [1]
    except ValueError:
        raise SystemExit(f"training seeds must be integers, got {sys.argv[2:]}\n{__doc__}") from None
    if unknown := sorted(set(training_seeds) - set(RUNS)):
        raise SystemExit(f"no 4000-step runs for training seed(s) {unknown}; known: {sorted(RUNS)}")
    main(Path(sys.argv[1]), training_seeds)
