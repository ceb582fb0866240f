"""The semantic-weight sweep on the rest02 data, as one figure and one table: per-task SR against
``objective.lambda_sem`` under ``event`` (the generated Semantic State) and ``oracle_state`` (the true one),
with the no-state model as a reference line. It reads only the ``metrics.json`` files of finished
evaluations (seeds 0-49, ``noise_scale=0``). Usage, from the repository root:

    python results/lambda_sem_sweep.py results/lambda_sem_sweep

writes ``results/lambda_sem_sweep.png`` and ``results/lambda_sem_sweep.md``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from cogwam_rl.atomic import save_figure_atomic, write_text_atomic

TASKS = ("drawer", "fill_box", "handover", "sequence_press", "stack")
ROOT = Path("results")
# (lambda_sem, label, run folder); lambda_sem=0 trains no gate, so it has oracle_state only.
RUNS = (
    (0.0, "lambda_sem=0", "suite_tiny_d300_rest02_sem0"),
    (0.1, "lambda_sem=0.1", "suite_tiny_d300_rest02_sem01"),
    (0.3, "lambda_sem=0.3", "suite_tiny_d300_rest02_sem03"),
    (1.0, "lambda_sem=1 seed 0", "suite_tiny_d300_rest02"),
    (1.0, "lambda_sem=1 seed 1", "suite_tiny_d300_rest02_seed1"),
)
NO_STATE = ROOT / "suite_tiny_d300_rest02_no_state" / "eval_noise0" / "sync"
GATES = ("event", "oracle_state")


def load(folder: Path) -> dict[str, float] | None:
    """Per-task SR, with ``mean`` SR and ``ssr`` (mean SSR) of the suite; None when not evaluated."""
    path = folder / "metrics.json"
    if not path.is_file():
        return None
    metrics = json.loads(path.read_text())["metrics"]
    out = {task: metrics["groups"][f"{task}/std"]["sr"] for task in TASKS}
    out["mean"] = metrics["overall"]["sr"]
    out["ssr"] = metrics["overall"]["ssr"]
    return out


def main(stem: str) -> None:
    rows = []  # (lambda, label, gate, metrics)
    for lam, label, run in RUNS:
        for gate in GATES:
            found = load(ROOT / run / "eval_noise0" / gate)
            if found is not None:
                rows.append((lam, label, gate, found))
    reference = load(NO_STATE)
    if not rows or reference is None:
        raise SystemExit(f"no finished evaluations: looked for {NO_STATE} and {ROOT}/<run>/eval_noise0/")

    header = "| run | gate | " + " | ".join(TASKS) + " | mean SR | mean SSR |"
    lines = [header, "|" + "---|" * (len(TASKS) + 4)]
    lines.append(
        "| no-state (`semantic=false`) | sync | "
        + " | ".join(f"{reference[t]:.0f}" for t in TASKS)
        + f" | {reference['mean']:.1f} | {reference['ssr']:.1f} |"
    )
    for _, label, gate, m in rows:
        lines.append(
            f"| `{label}` | {gate} | "
            + " | ".join(f"{m[t]:.0f}" for t in TASKS)
            + f" | {m['mean']:.1f} | {m['ssr']:.1f} |"
        )
    md = write_text_atomic(f"{stem}.md", "\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = ("sequence_press", "fill_box", "handover", "mean")
    fig, axes = plt.subplots(1, len(panels), figsize=(4 * len(panels), 3.6), sharey=True)
    for ax, key in zip(axes, panels, strict=True):
        for gate, marker, colour in (("event", "o", "tab:blue"), ("oracle_state", "s", "tab:orange")):
            pts = sorted((lam, m[key]) for lam, _, g, m in rows if g == gate)
            if pts:
                xs, ys = zip(*pts, strict=True)
                ax.plot(xs, ys, marker=marker, linestyle="none", color=colour, label=gate)
                # the mean over seeds at each weight, joined by a line
                weights = sorted(set(xs))
                means = [sum(y for x, y in pts if x == w) / xs.count(w) for w in weights]
                ax.plot(weights, means, color=colour, alpha=0.5)
        ax.axhline(reference[key], color="grey", linestyle="--", label="no-state (sync)")
        ax.set(
            title=f"{key} SR" if key != "mean" else "suite mean SR",
            xlabel="objective.lambda_sem",
            xlim=(-0.02, 1.3),
        )
        ax.set_xscale("symlog", linthresh=0.1)
        ax.set_xticks([0, 0.1, 0.3, 1.0], ["0", "0.1", "0.3", "1"])
    axes[0].set_ylabel("SR (%), 50 seeds, noise 0")
    axes[0].legend(fontsize=8, loc="best")
    fig.suptitle(
        "semantic weight on the shared planner (tiny, rest02 data, 11000 steps, 1 seed per weight, 2 at 1)"
    )
    fig.tight_layout()
    png = save_figure_atomic(fig, f"{stem}.png")
    print(f"wrote {md} and {png}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
