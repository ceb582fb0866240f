"""``plots/finetune.png``: what a gate fine-tuning run did, iteration by iteration."""

from __future__ import annotations

from pathlib import Path

from cogwam_rl.atomic import save_figure_atomic


def plot_finetune(rows: list[dict], path: Path) -> Path | None:
    """Reward, UPDATE share and regenerations per episode, SR / SSR of finished episodes, cost, KL and the
    gate's policy entropy (a head that imitation left near-deterministic explores nothing)."""
    if not rows:
        return None

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    it = [r["iteration"] for r in rows]

    def series(key):
        pts = [(r["iteration"], r[key]) for r in rows if r.get(key) is not None]
        return [p[0] for p in pts], [p[1] for p in pts]

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.4))
    axes[0].plot(it, [r["reward_mean"] for r in rows])
    axes[0].set_title("reward per replanning step")
    axes[1].plot(*series("update_share"), label="UPDATE share")
    axes[1].plot(*series("noop_share"), color="C2", label="no-op UPDATE share")
    if any(r.get("needless_share") is not None for r in rows):
        axes[1].plot(*series("needless_share"), color="C3", label="needless UPDATE share")
    if any(r.get("late_share") is not None for r in rows):
        axes[1].plot(*series("late_share"), color="C4", label="late KEEP share")
    axes[1].legend(loc="upper left", fontsize="small")
    ax2 = axes[1].twinx()
    ax2.plot(*series("regen_per_episode"), color="C1", label="regen / episode")
    axes[1].set_title("UPDATE shares (left), regenerations / episode (right)")
    axes[2].plot(*series("ssr"), label="SSR")
    axes[2].plot(*series("sr"), label="SR")
    axes[2].set_title("finished episodes (%)")
    axes[2].legend()
    axes[3].plot(*series("regen_cost"), label="cost per UPDATE")
    axes[3].plot(*series("kl_ref"), label="KL to pretrained")
    axes[3].plot(*series("entropy"), label="gate entropy (nats)")
    axes[3].set_title("cost (Lagrange multiplier), KL, entropy")
    axes[3].legend()
    for ax in axes:
        ax.set_xlabel("iteration")
    fig.tight_layout()
    return save_figure_atomic(fig, path)
