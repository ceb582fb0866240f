"""Offline check of ``handover`` per stage: on every held-out demonstration frame of the task, how well
does each model's chunk (zero start noise, as in the evaluations) match the demonstrated one, stage by
stage and arm by arm?

On tasks v3 the models with the Semantic State lose ``handover`` episodes at the transfer ("right arm:
take the ... block from the left arm") that the same recipes won on v2, although the ``handover``
demonstrations are the same. This asks whether the v3 models already fit that stage worse on the
demonstrations' own states (the ``fill_box`` v3 frames competing in the fit) or fit it as well and lose
it only on the states they reach themselves. The v2 and v3 checkpoints differ in vocabulary (v3 adds
"back", and ids follow the sorted words), so the instruction and the annotated Semantic State are
re-encoded with each checkpoint's own tokenizer. Usage:

    python handover_offline_stages.py OUT.md DATA CHECKPOINT ...
"""

from __future__ import annotations

import sys
from pathlib import Path

import torch

from cogwam_rl import keys
from cogwam_rl.algos.bc.validate import sample_chunks
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.policy import load_policy
from cogwam_rl.tokenizer import Tokenizer

PER_ARM = 6
STAGES = ("left arm: pick up", "right arm: take", "left arm: let go", "right arm: put")
TEXT_KEYS = (
    (keys.INSTRUCTION, keys.INSTRUCTION_LEN_KEY, keys.INSTRUCTION_LEN),
    (keys.SEM_MEMORY, keys.SEM_MEMORY_LEN, keys.MEMORY_LEN),
    (keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN, keys.SUBTASK_LEN),
)


def stage_of(data: DemoDataset, idx: torch.Tensor) -> torch.Tensor:
    """``[B]`` index in ``STAGES`` of each frame's annotated subtask (-1: none of them)."""
    out = []
    for i in idx.tolist():
        text = data._text(("text", "subtask"), i)
        out.append(next((k for k, s in enumerate(STAGES) if text.startswith(s)), -1))
    return torch.tensor(out)


def retokenize(batch, source: Tokenizer, target: Tokenizer) -> None:
    """Re-encode the text-id keys of ``batch`` from ``source``'s ids to ``target``'s, in place."""
    if source.hash == target.hash:
        return
    for key, len_key, length in TEXT_KEYS:
        ids, lens = batch.get(key), batch.get(len_key)
        texts = [source.decode(row[:n].tolist()) for row, n in zip(ids, lens, strict=True)]
        new = [target.encode_padded(text, length) for text in texts]
        batch.set(key, torch.stack([torch.as_tensor(a) for a, _ in new]))
        batch.set(len_key, torch.tensor([n for _, n in new]))


@torch.no_grad()
def measure(policy, data: DemoDataset, frames: torch.Tensor, stages: torch.Tensor) -> dict:
    model = policy.model.eval()
    spec = BatchSpec(horizon=model.cfg.horizon)
    sums = torch.zeros(len(STAGES), 3, dtype=torch.float64)  # [stage, (left, right, steps)]
    for start in range(0, len(frames), 64):
        idx = frames[start : start + 64]
        batch = data.physical_at(idx, spec)
        retokenize(batch, data.tokenizer, policy.tokenizer)
        target, real = batch.get(keys.ACTION), ~batch.get("action_is_pad")
        pred = sample_chunks(model, batch, torch.zeros_like(target))
        err = (pred - target) ** 2  # [B, H, 12]
        for arm in (0, 1):
            per_step = err[..., arm * PER_ARM : (arm + 1) * PER_ARM].mean(-1) * real  # [B, H]
            sums[:, arm].index_add_(0, stages[start : start + 64], per_step.sum(-1).double())
        sums[:, 2].index_add_(0, stages[start : start + 64], real.sum(-1).double())
    return {"mse": sums[:, :2] / sums[:, 2:].clamp_min(1), "steps": sums[:, 2]}


def main(out: str, data_path: str, checkpoints: list[str]) -> None:
    torch.manual_seed(0)
    data = DemoDataset(data_path, "val", tasks=["handover"])
    frames = torch.arange(len(data))
    stages = stage_of(data, frames)
    frames, stages = frames[stages >= 0], stages[stages >= 0]
    counts = torch.bincount(stages, minlength=len(STAGES)).tolist()
    lines = [
        f"# `handover` held-out frames per stage ({len(frames)} frames of {data_path}, zero start noise)",
        "",
        "Action MSE over each arm's 6 entries per chunk step (left / right), over the real steps of the "
        "chunks of every held-out frame of the stage; frames per stage: "
        + ", ".join(f"{s} {n}" for s, n in zip(STAGES, counts, strict=True)),
        "",
        "| checkpoint | " + " | ".join(f"{s} (L / R)" for s in STAGES) + " | all (L / R) |",
        "|---|" + "---|" * (len(STAGES) + 1),
    ]
    for ckpt in checkpoints:
        m = measure(load_policy(ckpt), data, frames, stages)
        mse, steps = m["mse"], m["steps"]
        overall = (mse * steps[:, None]).sum(0) / steps.sum()
        cells = [f"{a:.4f} / {b:.4f}" for a, b in mse.tolist()] + [f"{overall[0]:.4f} / {overall[1]:.4f}"]
        lines.append(f"| {ckpt} | " + " | ".join(cells) + " |")
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
