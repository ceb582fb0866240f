"""The training figure of a pretraining run: losses (with a moving average), validation metrics, and the
learning-rate and scheduled-sampling schedules, from ``history.jsonl`` rows."""

from __future__ import annotations

from pathlib import Path

LOSSES = ("total", "action", "world", "decision", "generation")
VALIDATION = ("val/action_mse", "val/reverse_kl", "val/decision_f1", "val/subtask_match")


def _ema(values: list[float], alpha: float = 0.1) -> list[float]:
    out, acc = [], None
    for v in values:
        acc = v if acc is None else (1 - alpha) * acc + alpha * v
        out.append(acc)
    return out


def plot_training(rows: list[dict], path: Path) -> Path | None:
    """Writes ``path`` (PNG, atomically); None when there is nothing to plot yet."""
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from cogwam_rl.atomic import save_figure_atomic

    fig, axes = plt.subplots(1, 3, figsize=(15, 4))
    ax = axes[0]
    for key in LOSSES:
        pts = [(r["step"], r[key]) for r in rows if r.get(key, 0) > 0]
        if pts:
            xs, ys = zip(*pts, strict=True)
            (line,) = ax.plot(xs, ys, alpha=0.25)
            ax.plot(xs, _ema(list(ys)), color=line.get_color(), label=key)
    ax.set(yscale="log", xlabel="step", title="training losses (EMA dark)")
    ax.legend(fontsize=8)
    ax = axes[1]
    for key in VALIDATION:
        pts = [(r["step"], r[key]) for r in rows if key in r]
        if pts:
            ax.plot(*zip(*pts, strict=True), marker="o", label=key.removeprefix("val/"))
    ax.set(xlabel="step", title="validation (held-out episodes)")
    if ax.lines:
        ax.legend(fontsize=8)
    ax = axes[2]
    xs = [r["step"] for r in rows]
    ax.plot(xs, [r.get("lr", 0.0) for r in rows], label="lr (planner)")
    ax.set(xlabel="step", ylabel="learning rate", title="schedules")
    twin = ax.twinx()
    twin.plot(xs, [r.get("rho", 0.0) for r in rows], color="tab:red", label="rho (scheduled sampling)")
    twin.set(ylabel="rho", ylim=(0, 1))
    ax.legend(loc="upper left", fontsize=8)
    twin.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    return save_figure_atomic(fig, path)
