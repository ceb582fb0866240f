"""``plots/exposure.png``: beta, rho, closed-loop semantic accuracy, SSR, agreement with the ``oracle`` gate
and the losses per iteration."""

from __future__ import annotations

from pathlib import Path

from cogwam_rl.atomic import save_figure_atomic


def plot_exposure(rows: list[dict], path: Path) -> Path | None:
    if not rows:
        return None
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def series(key):
        pts = [(r["iteration"], r[key]) for r in rows if r.get(key) is not None]
        return [p[0] for p in pts], [p[1] for p in pts]

    fig, axes = plt.subplots(1, 3, figsize=(14, 3.4))
    for key in ("beta", "rho", "onpolicy_share", "expert_executed", "late_share", "needless_share"):
        axes[0].plot(*series(key), label=key)
    axes[0].set_title("schedules and shares")
    axes[0].legend(fontsize=8)
    for key in ("sem_acc", "ssr", "sr", "oracle_agree"):
        axes[1].plot(*series(key), label=key)
    axes[1].set_title("collected episodes (%)")
    axes[1].legend(fontsize=8)
    for key in ("action", "world", "decision", "generation"):
        axes[2].plot(*series(key), label=key)
    axes[2].set_title("training losses")
    axes[2].set_yscale("log")
    axes[2].legend(fontsize=8)
    for ax in axes:
        ax.set_xlabel("iteration")
    fig.tight_layout()
    return save_figure_atomic(fig, path)
