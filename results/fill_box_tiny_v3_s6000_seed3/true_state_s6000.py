"""What the predicted Semantic State costs at 6000 steps: each 6000-step CogWAM checkpoint's `event` gate
against the same checkpoint with the true state (`gate=oracle_state`), and both against the no-state
model, pooled over the two seed sets and the training seeds given.

    python results/fill_box_tiny_v3_s6000_seed3/true_state_s6000.py OUT.md [TRAINING_SEED ...]  # 0-3 if none

Reads results/fill_box_tiny_v3_s6000_seed<t>/eval_noise0_seed{0,50}/{no_state,event,oracle_state} (the true
state by `SEED=<t> bash results/fill_box_tiny_v3_s6000_seed0/oracle_state.sh`). Intervals: the paired
bootstrap over the episode pairs (training seed in the episode key); they cover the evaluation seeds, not
another training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_d600_seed1"))
from pooled_d600 import table  # noqa: E402
from pooled_training_seeds import episodes  # noqa: E402

ARMS = {"no-state": "no_state", "CogWAM `event`": "event", "CogWAM, true state": "oracle_state"}
ROWS = [
    ("true state - `event`", "CogWAM, true state", "CogWAM `event`"),
    ("`event` - no-state", "CogWAM `event`", "no-state"),
    ("true state - no-state", "CogWAM, true state", "no-state"),
]


def _folder(t: int, first: int, arm: str) -> Path:
    return Path(f"results/fill_box_tiny_v3_s6000_seed{t}/eval_noise0_seed{first}/{arm}")


def main(out: Path, seeds: list[int], arms_of: dict = ARMS, rows: list = ROWS) -> None:
    """Writes one table per training seed and one pooled over ``seeds``: ``arms_of`` maps a row name to
    its evaluation folder name, ``rows`` the differences (as ``ROWS``)."""
    folders = [_folder(t, f, a) for t in seeds for f in (0, 50) for a in arms_of.values()]
    if missing := [str(p) for p in folders if not p.is_dir()]:
        raise SystemExit(
            "missing evaluations (run the seed's commands.sh / oracle_state.sh):\n" + "\n".join(missing)
        )
    sections = []
    for group in [[t] for t in seeds] + ([seeds] if len(seeds) > 1 else []):
        arms = {
            name: [r for t in group for f in (0, 50) for r in episodes(str(_folder(t, f, arm)), t)]
            for name, arm in arms_of.items()
        }
        which = "training seed" + ("s " if len(group) > 1 else " ") + ", ".join(map(str, group))
        sections.append(table(f"6000 steps, {which}; seeds 0-99", arms, rows))
    out.write_text("\n".join(sections))
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    try:
        training_seeds = [int(a) for a in sys.argv[2:]] or [0, 1, 2, 3]
    except ValueError:
        raise SystemExit(f"training seeds must be integers, got {sys.argv[2:]}\n{__doc__}") from None
    main(Path(sys.argv[1]), training_seeds)
