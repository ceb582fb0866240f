"""The single-task `fill_box` pairs of three training seeds pooled: CogWAM `event` against the no-state
model, each episode paired with the same training seed's no-state episode on the same evaluation seed.

    python results/fill_box_tiny_v3_seed2/pooled_training_seeds.py OUT.md

Reads the six pairs of evaluations of results/fill_box_tiny_v3{,_seed1,_seed2} (seeds 0-49 and 50-99).
The interval is the paired bootstrap of `cogwam_rl.algos.eval.metrics.paired_difference` over the 300 episode pairs
(training seed taken into the episode key): it covers the evaluation seeds, not a fourth training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path

from cogwam_rl.algos.eval.compare_runs import load_evaluation
from cogwam_rl.algos.eval.metrics import paired_difference

RUNS = {  # training seed -> {seed set -> (no-state eval, event eval)}
    0: {
        "0-49": ("results/fill_box_tiny_v3/eval_noise0/no_state", "results/fill_box_tiny_v3/eval_noise0/event"),
        "50-99": (
            "results/fill_box_tiny_v3/eval_noise0_seed50/no_state",
            "results/fill_box_tiny_v3/eval_noise0_seed50/event",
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


def main(out: Path) -> None:
    lines = [
        "| training seed | seeds | no-state SR | CogWAM `event` SR | difference [95% CI] | no-state early ends | CogWAM early ends |",
        "|---|---|---|---|---|---|---|",
    ]
    pooled_a, pooled_b = [], []
    for t, sets in RUNS.items():
        for s, (ns, ev) in sets.items():
            a, b = episodes(ev, t), episodes(ns, t)
            d = paired_difference(a, b)
            sr = [100.0 * sum(bool(r["success"]) for r in x) / len(x) for x in (b, a)]
            early = [sum(1 for r in x if not r["success"] and int(r["length"]) < 700) for x in (b, a)]
            lines.append(
                f"| {t} | {s} | {sr[0]:.1f} | {sr[1]:.1f} | {d['mean']:+.1f} [{d['lo']:+.1f}, {d['hi']:+.1f}] "
                f"| {early[0]} | {early[1]} |"
            )
            pooled_a += a
            pooled_b += b
    d = paired_difference(pooled_a, pooled_b)
    sr = [100.0 * sum(bool(r["success"]) for r in x) / len(x) for x in (pooled_b, pooled_a)]
    early = [sum(1 for r in x if not r["success"] and int(r["length"]) < 700) for x in (pooled_b, pooled_a)]
    lines.append(
        f"| all three | both | {sr[0]:.1f} | {sr[1]:.1f} | **{d['mean']:+.1f} [{d['lo']:+.1f}, {d['hi']:+.1f}]** "
        f"(n={d['n']}) | {early[0]} | {early[1]} |"
    )
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
