"""The single-task `fill_box` pairs (4000 steps) of several training seeds pooled: CogWAM `event` against
the no-state model, each episode paired with the same training seed's no-state episode on the same
evaluation seed.

    python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py OUT.md [TRAINING_SEED ...]

Without seeds, all of `RUNS` (0-3); `0 1 2` makes the committed pooled_training_seeds.md. Reads two pairs
of evaluations per training seed, results/fill_box_tiny_v3 (seed 0) and results/fill_box_tiny_v3_seed<t>
(seeds 0-49 and 50-99). The interval is the paired bootstrap of
`cogwam_rl.algos.eval.metrics.paired_difference` over the episode pairs (training seed taken into the
episode key): it covers the evaluation seeds, not another training seed.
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
        for t in (1, 2, 3)
    },
}


def episodes(path: str, training_seed: int) -> list[dict]:
    records = load_evaluation(path)["episodes"]
    return [r | {"variant": f"{r['variant']}/train{training_seed}"} for r in records]


def _early_ends(records: list[dict]) -> int:
    return sum(1 for r in records if not r["success"] and int(r["length"]) < LIMIT)


def _sr(records: list[dict]) -> float:
    return 100.0 * sum(bool(r["success"]) for r in records) / len(records)


def main(out: Path, seeds: list[int]) -> None:
    lines = [
        "| training seed | seeds | no-state SR | CogWAM `event` SR | difference [95% CI] "
        "| no-state early ends | CogWAM early ends |",
        "|---|---|---|---|---|---|---|",
    ]
    pooled_a, pooled_b = [], []
    for t in seeds:
        for s, (ns, ev) in RUNS[t].items():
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
    label = {1: "one", 2: "both", 3: "all three", 4: "all four"}.get(len(seeds), f"all {len(seeds)}")
    lines.append(
        f"| {label} | both | {_sr(b):.1f} | {_sr(a):.1f} | **{format_difference(d)}** (n={d['n']}) "
        f"| {_early_ends(b)} | {_early_ends(a)} |"
    )
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    chosen = [int(t) for t in sys.argv[2:]] or list(RUNS)
    unknown = sorted(set(chosen) - set(RUNS))
    if unknown:
        raise SystemExit(f"training seeds {unknown} have no 4000-step pair here (known: {sorted(RUNS)})")
    main(Path(sys.argv[1]), chosen)
