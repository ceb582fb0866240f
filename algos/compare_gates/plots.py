"""Plots of ``compare-gates``: bars per metric, the SR / SSR vs regenerations frontier, and per-episode
timelines with one row per gate."""

from __future__ import annotations

from pathlib import Path

from cogwam_rl.atomic import save_figure_atomic


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    return save_figure_atomic(fig, path, dpi=100)


def plot_bars(rows: list[dict], path: Path) -> Path | None:
    """SR, SSR, regenerations / episode and latency / step per gate, with the paired interval of the
    difference to the baseline drawn on SR and SSR."""
    if not rows:
        return None
    plt = _plt()
    labels = [r["label"] for r in rows]
    panels = [
        ("sr", "SR (%)", "success"),
        ("ssr", "SSR (%)", "ssr"),
        ("regen_per_episode", "regenerations / episode", "regen"),
        ("latency_ms", "latency / replanning step (ms)", None),
    ]
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8))
    for ax, (key, title, diff) in zip(axes, panels, strict=True):
        vals = [r["overall"].get(key) or 0.0 for r in rows]
        ax.bar(range(len(rows)), vals, color=[f"C{i % 10}" for i in range(len(rows))])
        if diff:
            for i, r in enumerate(rows):
                d = r["vs_baseline"].get(diff)
                if d and d["n"]:  # the interval of the difference, drawn around the row's value
                    lo, hi = vals[i] + (d["lo"] - d["mean"]), vals[i] + (d["hi"] - d["mean"])
                    ax.plot([i, i], [lo, hi], color="k", lw=1)
        ax.set_xticks(range(len(rows)), labels, rotation=45, ha="right", fontsize=8)
        ax.set_title(title, fontsize=10)
    return _save(fig, path)


def plot_frontier(rows: list[dict], path: Path) -> Path | None:
    """SR and SSR against regenerations per episode, every gate a labelled point (the frontier gate
    policies are compared on)."""
    pts = [r for r in rows if r["overall"].get("regen_per_episode") is not None]
    if not pts:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, key, name in ((axes[0], "sr", "SR (%)"), (axes[1], "ssr", "SSR (%)")):
        for i, r in enumerate(pts):
            x, y = r["overall"]["regen_per_episode"], r["overall"].get(key) or 0.0
            ax.scatter([x], [y], color=f"C{i % 10}", s=40)
            ax.annotate(r["label"], (x, y), fontsize=8, xytext=(4, 3), textcoords="offset points")
        ax.set_xscale("symlog", linthresh=1.0)
        ax.set_xlabel("regenerations per episode (log)")
        ax.set_ylabel(name)
        ax.grid(alpha=0.3)
    fig.suptitle("success vs semantic regenerations: one point per gate", fontsize=10)
    return _save(fig, path)


def plot_timelines(results: dict[str, dict], folder: Path, per_task: int = 1) -> list[Path]:
    """``<task>_<seed>.png`` for the first ``per_task`` seeds of each task and variant: one row per gate
    (UPDATE ticks red, KEEP grey), true stage boundaries as dashed lines."""
    if not results:
        return []
    plt = _plt()
    first = next(iter(results.values()))
    keys = []
    for task in first["tasks"]:
        for variant in first["variants"]:
            keys += [(task, variant, s) for s in first["seeds"][:per_task]]
    written = []
    for task, variant, seed in keys:
        recs = {}
        for label, res in results.items():
            for rec in res["episodes"]:
                if (rec["task"], rec["variant"], rec["seed"]) == (task, variant, seed):
                    recs[label] = rec
        fig, ax = plt.subplots(figsize=(11, 0.5 + 0.45 * len(recs)))
        length = 1
        for i, rec in enumerate(recs.values()):
            y = len(recs) - 1 - i
            upd = [t for t, d in zip(rec["ticks"], rec["decisions"], strict=True) if d]
            keep = [t for t, d in zip(rec["ticks"], rec["decisions"], strict=True) if not d]
            ax.scatter(keep, [y] * len(keep), marker="|", s=60, c="0.65")
            ax.scatter(upd, [y] * len(upd), marker="|", s=160, c="tab:red", linewidths=2)
            for b in rec["boundaries"]:
                ax.plot([b, b], [y - 0.4, y + 0.4], color="tab:blue", ls="--", lw=1)
            status = "S" if rec["success"] else f"{100 * rec['ssr']:.0f}%"
            ax.text(rec["length"] + 3, y, status, fontsize=7, va="center")
            length = max(length, int(rec["length"]))
        ax.set_yticks(range(len(recs)), list(reversed(list(recs))), fontsize=8)
        ax.set_xlim(-2, length + 25)
        ax.set_xlabel("control step (UPDATE red, KEEP grey, true stage boundary dashed; right: SSR or S)")
        ax.set_title(f"{task}/{variant} seed {seed}", fontsize=9)
        written.append(_save(fig, folder / f"{task}_{variant}_{seed}.png"))
    return written
