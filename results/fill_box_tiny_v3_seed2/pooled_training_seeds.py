"""The single-task `fill_box` pairs of three training seeds pooled: CogWAM `event` against the no-state
model, each episode paired with the same training seed's no-state episode on the same evaluation seed.

    python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py OUT.md

Reads the six pairs of evaluations of results/fill_box_tiny_v3{,_seed1,_seed2} (seeds 0-49 and 50-99).
The interval is the paired bootstrap of `cogwam_rl.algos.eval.metrics.paired_difference` over the 300
episode pairs (training seed taken into the episode key): it covers the evaluation seeds, not a fourth
training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

from cogwam_rl.algos.eval.compare_runs import load_evaluation
from cogwam_rl.algos.eval.metrics import paired_difference
from cogwam_rl.algos.eval.report import format_difference

LIMIT = 700  # FillBox.max_steps in task v3: a failure that ends before it is an early end

BASE = "results/fill_box_tiny_v3"
RUNS = {  # training seed -> {seed set -> (no-state eval, event eval)}
    0: {
        "0-49": (f"{BASE}/eval_noise0/no_state", f"{BASE}/eval_noise0/event"),
        "50-99": (
            f"{BASE}/eval_noise0_seed50/no_state",
            f"{BASE}/eval_noise0_seed50/event",
        ),
    },
    **{
        t: {
            s: (
                f"results/fill_box_tiny_v3_seed{t}/eval_noise0_seed{first}/no_state",
                f"results/fill_box_tiny_v3_seed{t}/eval_noise0_seed{first}/event",
            )
            for s, first in (("0-49", 0), ("50-99", 50))
        }
        for t in (1, 2)
    },
}


def episodes(path: str, training_seed: int) -> list[dict]:
    records = load_evaluation(path)["episodes"]
    return [r | {"variant": f"{r['variant']}/train{training_seed}"} for r in records]


def _early_ends(records: list[dict]) -> int:
    return sum(1 for r in records if not r["success"] and int(r["length"]) < LIMIT)


def _sr(records: list[dict]) -> float:
    return 100.0 * sum(bool(r["success"]) for r in records) / len(records)


def main(out: Path) -> None:
    lines = [
        "| training seed | seeds | no-state SR | CogWAM `event` SR | difference [95% CI] "
        "| no-state early ends | CogWAM early ends |",
        "|---|---|---|---|---|---|---|",
    ]
    pooled_a, pooled_b = [], []
    for t, sets in RUNS.items():
        for s, (ns, ev) in sets.items():
            a, b = episodes(ev, t), episodes(ns, t)
            d = paired_difference(a, b)
            lines.append(
                f"| {t} | {s} | {_sr(b):.1f} | {_sr(a):.1f} | {format_difference(d)} "
                f"| {_early_ends(b)} | {_early_ends(a)} |"
            )
            pooled_a += a
            pooled_b += b
    d = paired_difference(pooled_a, pooled_b)
    a, b = pooled_a, pooled_b
    lines.append(
        f"| all three | both | {_sr(b):.1f} | {_sr(a):.1f} | **{format_difference(d)}** (n={d['n']}) "
        f"| {_early_ends(b)} | {_early_ends(a)} |"
    )
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
