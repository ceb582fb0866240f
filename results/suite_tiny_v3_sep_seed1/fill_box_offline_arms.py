"""Offline check of the arm roles in ``fill_box`` (task v3): on held-out demonstration frames of the
stages that name an arm, how well does each model's chunk (zero start noise, as in the evaluations)
match the demonstrated chunk, for the arm the stage names and for the other one?

The closed-loop probe (``fill_box_arm_probe.py``) finds the model with the true state moving both arms
most of the time. This asks whether that is already in its predictions on the demonstrations' own
states (a fit problem) or appears only on the states it visits itself (compounding). Per role: the
action MSE (all 6 entries of the arm, over the real steps of the chunk), and the mean end-effector step
(norm of the position delta, in action units) predicted and demonstrated. Usage:

    python fill_box_offline_arms.py OUT.md DATA FRAMES CHECKPOINT ...
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from cogwam_rl import keys
from cogwam_rl.algos.bc.validate import sample_chunks
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.policy import load_policy

PER_ARM = 6


def role_rows(data: DemoDataset, idx: torch.Tensor) -> torch.Tensor:
    """``[B]`` named arm per frame: 0 left, 1 right, -1 a stage that names no single arm."""
    named = []
    for i in idx.tolist():
        text = data._text(("text", "subtask"), i)
        named.append(0 if text.startswith("left arm") else 1 if text.startswith("right arm") else -1)
    return torch.tensor(named)


@torch.no_grad()
def measure(model, data: DemoDataset, frames: int, seed: int = 0) -> dict[str, float]:
    model.eval()
    g = torch.Generator().manual_seed(seed)
    spec = BatchSpec(horizon=model.cfg.horizon)
    sums = {
        k: 0.0 for k in ("named_mse", "other_mse", "named_pred", "named_true", "other_pred", "other_true")
    }
    count = 0
    for start in range(0, frames, 64):
        batch = data.physical_batch(min(64, frames - start), spec, generator=g)
        named = role_rows(data, batch.get("index"))
        keep = named >= 0
        batch, named = batch[keep], named[keep]
        target, real = batch.get(keys.ACTION), ~batch.get("action_is_pad")
        pred = sample_chunks(model, batch, torch.zeros_like(target))
        for role, arm_of in (("named", named), ("other", 1 - named)):
            cols = arm_of[:, None] * PER_ARM + torch.arange(PER_ARM)[None]  # [B, 6]
            p = torch.gather(pred, 2, cols[:, None, :].expand(-1, pred.shape[1], -1))
            t = torch.gather(target, 2, cols[:, None, :].expand(-1, target.shape[1], -1))
            sums[f"{role}_mse"] += float(((p - t) ** 2).mean(-1)[real].sum())
            sums[f"{role}_pred"] += float(p[..., :3].norm(dim=-1)[real].sum())
            sums[f"{role}_true"] += float(t[..., :3].norm(dim=-1)[real].sum())
        count += int(real.sum())
    return {k: v / max(count, 1) for k, v in sums.items()} | {"steps": count}


def main(out: str, data_path: str, frames: int, checkpoints: list[str]) -> None:
    torch.manual_seed(0)
    data = DemoDataset(data_path, "val", tasks=["fill_box"])
    lines = [
        f"# `fill_box` v3 held-out frames of the stages that name an arm ({frames} frames drawn, "
        "zero start noise)",
        "",
        "MSE over the arm's 6 action entries per chunk step; step: mean norm of the predicted (pred) and "
        "demonstrated (demo) end-effector position delta, in action units (1 = 2 cm per control step).",
        "",
        "| checkpoint | chunk steps | named arm MSE | other arm MSE | named step pred / demo | "
        "other step pred / demo |",
        "|---|---|---|---|---|---|",
    ]
    for ckpt in checkpoints:
        m = measure(load_policy(ckpt).model, data, frames)
        lines.append(
            f"| {ckpt} | {m['steps']} | {m['named_mse']:.4f} | {m['other_mse']:.4f} | "
            f"{m['named_pred']:.3f} / {m['named_true']:.3f} | {m['other_pred']:.3f} / {m['other_true']:.3f} |"
        )
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 5:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:])
