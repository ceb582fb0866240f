"""Per-task closed-loop SR of the tasks-v3 suite runs against the batch-frames each task got in training
(steps x the task's share of the physical batch), seeds 0-49: does a task's SR follow its frames?

    python results/suite_tiny_v3_fill3/frames_vs_sr.py OUT_STEM       # writes OUT_STEM.png and OUT_STEM.md

Every run here uses the same 300 demonstrations per task and `model.relative_slots=true`; the CogWAM runs are
`separate_semantic` (`event` gate), the no-state ones `model.semantic=false` (`sync`). A run's shares are
the ones its checkpoint recorded (`policy.json` extra.task_shares); runs made without task weights recorded
none, and their shares are the frame-proportional ones, derived from a weighted checkpoint as share / weight
(the same dataset). The error bars are the bootstrap 95% interval of each SR (`bootstrap_interval`, 50
episodes).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from cogwam_rl.algos.eval.compare_runs import load_evaluation
from cogwam_rl.algos.eval.metrics import bootstrap_interval

TASKS = ("drawer", "fill_box", "handover", "sequence_press", "stack")
R = Path("results")
F = R / "suite_tiny_v3_fill3"
E0 = F / "eval_noise0_seed0"

NS = R / "suite_tiny_v3_no_state"


def _sep(t: int) -> Path:
    return R / f"suite_tiny_v3_sep_seed{t}"


# (label, checkpoint folder, seeds 0-49 evaluation, CogWAM?)
RUNS = [
    *((f"unweighted, seed {t}", _sep(t), _sep(t) / "eval_noise0/event", True) for t in (0, 1, 2)),
    ("unweighted 7000 steps, seed 0", F / "unweighted_s7000", E0 / "unweighted_s7000_event", True),
    ("fill_box x3, seed 0", F / "sep_seed0", E0 / "event", True),
    ("fill_box x3, seed 1", F / "sep_seed1", E0 / "seed1_event", True),
    ("fill_box x3, seed 2", F / "sep_seed2", E0 / "seed2_event", True),
    ("fill_box x3 + sequence_press x3, seed 0", F / "press3_seed0", E0 / "press3_event", True),
    ("mix12000, seed 0", F / "mix12000", E0 / "mix12000_event", True),
    ("mix12000, seed 1", F / "mix12000_seed1", E0 / "mix12000_seed1_event", True),
    ("mix12000, seed 2", F / "mix12000_seed2", E0 / "mix12000_seed2_event", True),
    ("mix13000, seed 0", F / "mix13000", E0 / "mix13000_event", True),
    ("no-state, unweighted", NS, NS / "eval_noise0/sync", False),
    ("no-state, fill_box x3", F / "no_state", E0 / "no_state", False),
    ("no-state, x3 + x3", F / "press3_no_state", E0 / "press3_no_state", False),
    ("no-state, mix12000", F / "mix12000_no_state", E0 / "mix12000_no_state", False),
    ("no-state, mix13000", F / "mix13000_no_state", E0 / "mix13000_no_state", False),
]


def _meta(checkpoint: Path) -> dict:
    return json.loads((checkpoint / "checkpoint" / "policy.json").read_text())["extra"]


def _uniform_shares() -> dict[str, float]:
    extra = _meta(F / "mix12000")
    weights = extra["config"]["task_weights"]
    mass = {t: s / weights.get(t, 1.0) for t, s in extra["task_shares"].items()}
    total = sum(mass.values())
    return {t: m / total for t, m in mass.items()}


def _rows() -> list[dict]:
    uniform = _uniform_shares()
    rows = []
    for label, checkpoint, evaluation, cogwam in RUNS:
        if not evaluation.is_dir():
            print(f"skipped {label}: no evaluation at {evaluation}", file=sys.stderr)
            continue
        extra = _meta(checkpoint)
        shares = extra.get("task_shares") or uniform
        records = load_evaluation(evaluation)["episodes"]
        row = {"label": label, "cogwam": cogwam, "steps": int(extra["step"])}
        for task in TASKS:
            hits = np.array([float(r["success"]) for r in records if r["task"] == task])
            lo, hi = bootstrap_interval(hits)
            row[task] = (extra["step"] * shares[task], 100 * hits.mean(), 100 * lo, 100 * hi)
        rows.append(row)
    return rows


def _table(rows: list[dict]) -> str:
    head = "| run (seeds 0-49) | steps | " + " | ".join(f"`{t}` frames: SR" for t in TASKS) + " |"
    lines = [head, "|" + "---|" * (len(TASKS) + 2)]
    for row in rows:
        cells = [f"{row[t][0]:,.0f}: {row[t][1]:.0f}" for t in TASKS]
        lines.append(f"| {row['label']} | {row['steps']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _plot(rows: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(TASKS), figsize=(3.2 * len(TASKS), 3.4), sharey=True)
    cogwam = [r for r in rows if r["cogwam"]]
    markers = "osD^v<>ph*d8H"  # no x-like marker: the no-state models are crosses
    colors = [c for i, c in enumerate(plt.cm.tab20.colors) if i not in (14, 15)]  # no greys: no-state's
    colors = colors[::2] + colors[1::2]
    for ax, task in zip(axes, TASKS, strict=True):
        for i, row in enumerate(cogwam):
            x, y, lo, hi = row[task]
            ax.errorbar(
                x,
                y,
                yerr=[[y - lo], [hi - y]],
                fmt=markers[i % len(markers)],
                ms=5,
                capsize=2,
                color=colors[i % len(colors)],
                label=row["label"],
            )
        for row in (r for r in rows if not r["cogwam"]):
            x, y, _, _ = row[task]
            ax.plot(x, y, "x", color="0.45", ms=7, label="no-state models" if row is rows[-1] else None)
        ax.set_title(task)
        ax.set_xlabel("batch-frames in training")
        ax.set_ylim(-4, 104)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("closed-loop SR (%), seeds 0-49")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=7, frameon=False)
    fig.tight_layout(rect=(0, 0.16, 1, 1))
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    tmp.replace(path)
    plt.close(fig)


def main(stem: Path) -> None:
    rows = _rows()
    md = stem.with_suffix(".md")
    tmp = md.with_suffix(".tmp")
    tmp.write_text(_table(rows))
    tmp.replace(md)
    _plot(rows, stem.with_suffix(".png"))
    print(f"written: {md}, {stem.with_suffix('.png')}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
