"""Choose one of a run's saved steps on selection seeds, by its margin over a no-state model on two tasks.

    python results/suite_tiny_v3_fill3/select_steps.py SELECT_DIR NO_STATE_EVAL OUT.md [TASK ...]

SELECT_DIR holds one `cogwam-rl evaluate` folder per candidate, named `step_<N>`; NO_STATE_EVAL is the
no-state model's evaluation on the same seeds and tasks. TASKS default to `sequence_press fill_box`. The
rule, fixed before any candidate was evaluated: the step with the largest smallest point margin (`event` SR
- no-state SR) over the tasks; a tie goes to the later step (the nearer to the full budget). Writes the table
to OUT.md, the rule's inputs to OUT.json, the SR against the step to OUT.png, and prints the chosen step
last (`chosen: <N>`), for the script that reports it on other seeds.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from cogwam_rl.algos.eval.compare_runs import load_evaluation
from cogwam_rl.algos.eval.metrics import group_metrics, paired_difference
from cogwam_rl.algos.eval.report import format_difference

DEFAULT_TASKS = ("sequence_press", "fill_box")


def _by_task(path: Path, tasks: tuple[str, ...]) -> dict[str, list[dict]]:
    records = load_evaluation(path)["episodes"]
    out = {t: [r for r in records if r["task"] == t] for t in tasks}
    missing = [t for t, rs in out.items() if not rs]
    if missing:
        raise SystemExit(f"{path} has no episodes of {missing}")
    return out


def select(select_dir: Path, no_state: Path, tasks: tuple[str, ...]) -> tuple[int, list[dict]]:
    """The chosen step and one row per candidate (step, per-task SR, margin and its paired interval)."""
    steps = sorted(int(p.name.removeprefix("step_")) for p in select_dir.glob("step_*") if p.is_dir())
    if not steps:
        raise SystemExit(f"no step_<N> evaluations in {select_dir}")
    base = _by_task(no_state, tasks)
    rows = []
    for step in steps:
        ev = _by_task(select_dir / f"step_{step}", tasks)
        row = {"step": step, "tasks": {}}
        for t in tasks:
            d = paired_difference(ev[t], base[t])
            sr, base_sr = group_metrics(ev[t])["sr"], group_metrics(base[t])["sr"]
            row["tasks"][t] = {"sr": sr, "no_state_sr": base_sr, "margin": d}
        row["min_margin"] = min(v["margin"]["mean"] for v in row["tasks"].values())
        rows.append(row)
    best = max(rows, key=lambda r: (round(r["min_margin"], 6), r["step"]))
    return best["step"], rows


def plot(rows: list[dict], chosen: int, tasks: tuple[str, ...], out: Path) -> None:
    """Each task's `event` SR against the step (the paired interval of its margin, moved to the SR), the
    no-state model's SR dashed, the chosen step marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    steps = [r["step"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 3.6))
    for t, colour in zip(tasks, ("tab:blue", "tab:orange", "tab:green", "tab:red"), strict=False):
        cells = [r["tasks"][t] for r in rows]
        sr = [c["sr"] for c in cells]
        base = cells[0]["no_state_sr"]
        lo = [c["sr"] - (c["margin"]["mean"] - c["margin"]["lo"]) for c in cells]
        hi = [c["sr"] + (c["margin"]["hi"] - c["margin"]["mean"]) for c in cells]
        ax.plot(steps, sr, "o-", color=colour, label=f"{t} (CogWAM event)")
        ax.fill_between(steps, lo, hi, color=colour, alpha=0.15)
        ax.axhline(base, color=colour, ls="--", lw=1, label=f"{t} (no-state model)")
    ax.axvline(chosen, color="grey", ls=":", lw=1)
    ax.set_xlabel("training step")
    ax.set_ylabel("SR on the selection seeds (%)")
    ax.set_ylim(0, 100)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def main(select_dir: Path, no_state: Path, out: Path, tasks: tuple[str, ...]) -> None:
    chosen, rows = select(select_dir, no_state, tasks)
    first = rows[0]["tasks"]
    lines = [
        f"Candidates of `{select_dir}` against `{no_state}` (no-state SR "
        + ", ".join(f"{t} {first[t]['no_state_sr']:.1f}" for t in tasks)
        + "): `event` SR and its paired difference to the no-state model [95% CI]; the rule takes the "
        "largest smallest point margin, ties to the later step.",
        "",
        "| step | " + " | ".join(tasks) + " | smallest margin |",
        "|---|" + "---|" * (len(tasks) + 1),
    ]
    for r in rows:
        cells = [f"{r['tasks'][t]['sr']:.1f} ({format_difference(r['tasks'][t]['margin'])})" for t in tasks]
        mark = " **chosen**" if r["step"] == chosen else ""
        lines.append(f"| {r['step']}{mark} | " + " | ".join(cells) + f" | {r['min_margin']:+.1f} |")
    text = "\n".join(lines) + "\n"
    out.write_text(text)
    plot(rows, chosen, tasks, out.with_suffix(".png"))
    record = {"chosen": chosen, "tasks": list(tasks), "rows": rows}
    out.with_suffix(".json").write_text(json.dumps(record, indent=2))
    print(text)
    print(f"chosen: {chosen}")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]), tuple(sys.argv[4:]) or DEFAULT_TASKS)
