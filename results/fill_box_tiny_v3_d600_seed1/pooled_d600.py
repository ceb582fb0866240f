"""Twice the `fill_box` demonstrations at the same 4000 steps, pooled over training seeds 0 and 1 and the
two seed sets: each 600-demonstration model against the 300-demonstration model of the same recipe and
training seed, and CogWAM `event` against the no-state model on each data set.

    python results/fill_box_tiny_v3_d600_seed1/pooled_d600.py OUT.md

Reads results/fill_box_tiny_v3_d600_seed{0,1} and the 300-demonstration pairs of results/fill_box_tiny_v3
(seed 0) and results/fill_box_tiny_v3_seed1. Intervals: the paired bootstrap over the 200 episode pairs
(training seed in the episode key); they cover the evaluation seeds, not a third training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

from cogwam_rl.algos.eval.metrics import paired_difference
from cogwam_rl.algos.eval.report import format_difference

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
from pooled_training_seeds import RUNS, _sr, episodes  # noqa: E402  (the 300-demonstration folders)

D600 = {
    t: {
        s: f"results/fill_box_tiny_v3_d600_seed{t}/eval_noise0_seed{first}"
        for s, first in (("0-49", 0), ("50-99", 50))
    }
    for t in (0, 1)
}


def _pool(paths: list[tuple[str, int]]) -> list[dict]:
    return [r for path, t in paths for r in episodes(path, t)]


def main(out: Path) -> None:
    keys = [(t, s) for t in D600 for s in D600[t]]
    arms = {
        "CogWAM `event`, 300": _pool([(RUNS[t][s][1], t) for t, s in keys]),
        "CogWAM `event`, 600": _pool([(f"{D600[t][s]}/event", t) for t, s in keys]),
        "no-state, 300": _pool([(RUNS[t][s][0], t) for t, s in keys]),
        "no-state, 600": _pool([(f"{D600[t][s]}/no_state", t) for t, s in keys]),
    }
    rows = [
        ("CogWAM `event`: 600 - 300 demonstrations", "CogWAM `event`, 600", "CogWAM `event`, 300"),
        ("no-state: 600 - 300 demonstrations", "no-state, 600", "no-state, 300"),
        ("300 demonstrations: CogWAM - no-state", "CogWAM `event`, 300", "no-state, 300"),
        ("600 demonstrations: CogWAM - no-state", "CogWAM `event`, 600", "no-state, 600"),
    ]
    out.write_text(table("pooled (training seeds 0, 1; seeds 0-99)", arms, rows))
    print(out.read_text())


def table(title: str, arms: dict[str, list[dict]], rows: list[tuple[str, str, str]]) -> str:
    """A markdown table, one row per ``(name, arm, baseline arm)``: both SRs and the paired difference."""
    lines = [f"| {title} | SR | baseline SR | difference [95% CI] |", "|---|---|---|---|"]
    for name, a, b in rows:
        d = paired_difference(arms[a], arms[b])
        sr_a, sr_b = _sr(arms[a]), _sr(arms[b])
        lines.append(f"| {name} | {sr_a:.1f} | {sr_b:.1f} | {format_difference(d)} (n={d['n']}) |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
