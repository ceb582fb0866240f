"""Per-task SR and SSR of several evaluations (their ``metrics.json`` episodes), as one markdown table.

Usage: python per_task.py OUT.md NAME=EVAL_DIR ...
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path


def per_task(folder: str) -> dict[str, tuple[float, float]]:
    episodes = json.loads((Path(folder) / "metrics.json").read_text())["episodes"]
    groups: dict[str, list[dict]] = defaultdict(list)
    for ep in episodes:
        if not ep["unstable"]:
            groups[ep["task"]].append(ep)
    return {
        t: (100 * sum(e["success"] for e in eps) / len(eps), 100 * sum(e["ssr"] for e in eps) / len(eps))
        for t, eps in sorted(groups.items())
    }


def main(out: str, *pairs: str) -> None:
    rows = [(p.split("=", 1)[0], per_task(p.split("=", 1)[1])) for p in pairs]
    tasks = list(rows[0][1])
    lines = [
        "SR / SSR per task (50 seeds each, `noise_scale=0`); mean over the tasks last.",
        "",
        "| model | " + " | ".join(f"`{t}`" for t in tasks) + " | mean |",
        "|---|" + "---|" * (len(tasks) + 1),
    ]
    for name, res in rows:
        cells = [f"{res[t][0]:.0f} / {res[t][1]:.0f}" for t in tasks]
        sr = sum(res[t][0] for t in tasks) / len(tasks)
        ssr = sum(res[t][1] for t in tasks) / len(tasks)
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {sr:.1f} / {ssr:.1f} |")
    Path(out).write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main(*sys.argv[1:])
