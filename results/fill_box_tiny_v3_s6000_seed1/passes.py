"""`fill_box` SR against the passes over each demonstration: 600 demonstrations at 4000 steps (0.5x), 300
at 4000 (1x), 300 at 6000 (1.5x), CogWAM `event` and the no-state model, seeds 0-99; training seeds 0
(dotted) and 1 (solid) and, where their runs exist (1x, 1.5x), training seeds 2 (dashed) and 3 (dash-dot).

    python results/fill_box_tiny_v3_s6000_seed1/passes.py OUT.png

Error bars: 95% bootstrap intervals (the project's, 10000 resamples) over the 100 episodes of each point
(evaluation seeds only).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from cogwam_rl.algos.eval.metrics import bootstrap_interval

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
from pooled_training_seeds import RUNS, _sr, episodes  # noqa: E402

POINTS = {0: (0.5, 1.0, 1.5), 1: (0.5, 1.0, 1.5), 2: (1.0, 1.5), 3: (1.0, 1.5)}  # training seed -> its runs
STYLE = {0: (":", -0.06), 1: ("-", -0.02), 2: ("--", 0.02), 3: ("-.", 0.06)}  # style, x offset
SETS = (("0-49", 0), ("50-99", 50))
ARM = {"no_state": 0, "event": 1}  # index in pooled_training_seeds.RUNS


def _evals(x: float, t: int, name: str) -> list[str]:
    """The two evaluation folders (seeds 0-49, 50-99) of one point: passes per demonstration x, relative
    to 300 demonstrations at 4000 steps (the 4000-step pairs' folders from `RUNS`)."""
    if x == 1.0:
        return [RUNS[t][s][ARM[name]] for s, _ in SETS]
    folder = {0.5: "fill_box_tiny_v3_d600_seed", 1.5: "fill_box_tiny_v3_s6000_seed"}[x]
    return [f"results/{folder}{t}/eval_noise0_seed{first}/{name}" for _, first in SETS]


def main(out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.2, 3.6))
    for t, xs_run in POINTS.items():
        line, dx = STYLE[t]
        for label, name, color in (("CogWAM `event`", "event", "C0"), ("no-state", "no_state", "C1")):
            xs, ys, lo, hi = [], [], [], []
            for x in xs_run:
                recs = [r for path in _evals(x, t, name) for r in episodes(path, t)]
                a, b = bootstrap_interval(np.array([100.0 * bool(r["success"]) for r in recs]))
                xs.append(x + dx), ys.append(_sr(recs)), lo.append(a), hi.append(b)
            err = [np.array(ys) - np.array(lo), np.array(hi) - np.array(ys)]
            ax.errorbar(
                xs, ys, yerr=err, marker="o", capsize=3, color=color, linestyle=line,
                label=f"{label.replace('`', '')}, training seed {t}",
            )  # fmt: skip
            for x, y in zip(xs, ys, strict=True):
                ax.annotate(f"{y:.0f}", (x, y), textcoords="offset points", xytext=(6, -4), fontsize=8)
    ticks = ["600 demos\n4000 steps", "300 demos\n4000 steps", "300 demos\n6000 steps"]
    ax.set_xticks(list(POINTS[1]), ticks)
    ax.set_xlabel("passes over each demonstration (0.5x, 1x, 1.5x)")
    ax.set_ylabel("fill_box SR (%), seeds 0-99")
    ax.set_title("fill_box alone, training seeds 0 (dotted), 1 (solid), 2 (dashed), 3 (dash-dot)", fontsize=9)
    ax.set_ylim(0, 80)
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=6)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
