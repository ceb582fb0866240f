"""How the `fill_box` (task v3) episodes of evaluations end: success, an early end (a failure: too many
items in the box or an item off the table), or the 700-step limit, split by how far the checklist got.

    python results/suite_tiny_v3_no_state/fill_box_outcomes.py OUT.md NAME=EVAL_DIR [NAME=EVAL_DIR ...]

Reads each evaluation's ``episodes.csv`` (``cogwam-rl evaluate`` output). The stages an episode
completed are its ``boundaries`` (the control steps at which stages completed; the last stage of a
success ends the episode and is not listed); its checklist holds ``done / ssr`` stages: N item stages and
the rest stage. "No item in" = not even the first stage completed.
"""

from __future__ import annotations

import csv
import sys
from pathlib import Path

LIMIT = 700  # FillBox.max_steps in task v3


def outcomes(eval_dir: Path) -> dict[str, int]:
    with open(eval_dir / "episodes.csv") as f:
        rows = [r for r in csv.DictReader(f) if r["task"] == "fill_box"]
    if not rows:
        raise SystemExit(f"{eval_dir}: no fill_box episodes in episodes.csv")
    keys = (
        "episodes",
        "success",
        "early end",
        "limit, all items in",
        "limit, items missing",
        "limit, no item in",
    )
    out = dict.fromkeys(keys, 0)
    for r in rows:
        if r["unstable"] == "True":
            continue
        out["episodes"] += 1
        done = len(r["boundaries"].split())
        n_stages = round(done / float(r["ssr"])) if done else 0
        if r["success"] == "True":
            out["success"] += 1
        elif int(r["length"]) < LIMIT:
            out["early end"] += 1
        elif done and done == n_stages - 1:
            out["limit, all items in"] += 1
        else:
            out["limit, items missing"] += 1
            out["limit, no item in"] += done == 0
    return out


def main(argv: list[str]) -> None:
    if len(argv) < 2 or any("=" not in a for a in argv[1:]):
        raise SystemExit(__doc__)
    table = {name: outcomes(Path(d)) for name, d in (a.split("=", 1) for a in argv[1:])}
    keys = list(next(iter(table.values())))
    lines = ["| run | " + " | ".join(keys) + " |", "|---" * (len(keys) + 1) + "|"]
    lines += [f"| {name} | " + " | ".join(str(v[k]) for k in keys) + " |" for name, v in table.items()]
    text = "\n".join(lines) + "\n"
    Path(argv[0]).write_text(text)
    print(text, end="")


if __name__ == "__main__":
    main(sys.argv[1:])
