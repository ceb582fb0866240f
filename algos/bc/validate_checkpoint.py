"""``cogwam-rl validate``: the pretraining validation metrics of a finished checkpoint, per task and split.

During pretraining, :func:`~cogwam_rl.algos.bc.validate.validate` runs on the held-out episodes of
every task together. After the run, the question is often narrower: which task's planner generalises,
and which one has memorised its training episodes? This command answers it. It measures the same
metrics (action MSE, reverse KL, decision precision / recall / F1, subtask match) for each task on
each split; ``train`` against ``val`` shows the gap.

A subtask match near 1 on ``train`` and well below it on ``val`` means memorisation: the planner
reproduces its training episodes but not new ones. A ``val`` match well above the closed-loop semantic
accuracy of ``cogwam-rl evaluate`` points instead to the states the policy itself visits; ``cogwam-rl
evaluate expert_beta=1`` measures the same gate on the expert's states.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import torch

from cogwam_rl.atomic import write_json_atomic, write_text_atomic
from cogwam_rl.dataset import DemoDataset
from cogwam_rl.device import resolve_device

from ..runlog import progress_bar
from .validate import ValidationConfig, validate

SPLITS = ("train", "val")


@dataclass
class ValidateConfig:
    """Attributes:
    checkpoint: run folder or checkpoint folder (required).
    data: dataset folders; empty = the folders the checkpoint was trained on (its metadata).
    tasks: empty = the checkpoint's trained tasks.
    splits: any of ``train`` and ``val``.
    frames / samples / sigma / decision_points / generations / batch_size: see
        :class:`~cogwam_rl.algos.bc.validate.ValidationConfig`. Each (task, split) gets these budgets.
    seed: frames, decision points and noise drawn with this seed (the same for every task and split).
    threads: torch threads (0 = torch's default).
    device: where the model runs (``cpu``, ``cuda``, ``cuda:<i>``, ``mps``); the draws stay on the CPU, so
        the frames and noise are the same on any device.
    out: folder for ``validation.json`` and ``validation.md`` ("" = print only).
    """

    checkpoint: str = ""
    data: list[str] = field(default_factory=list)
    tasks: list[str] = field(default_factory=list)
    splits: list[str] = field(default_factory=lambda: list(SPLITS))
    frames: int = 128
    samples: int = 4
    sigma: float = 0.1
    decision_points: int = 512
    generations: int = 200
    batch_size: int = 64
    seed: int = 0
    threads: int = 0
    device: str = "cpu"
    out: str = ""


def _check(cfg: ValidateConfig) -> None:
    if not cfg.checkpoint:
        raise ValueError("checkpoint= is required (a run folder or a checkpoint folder)")
    bad = [s for s in cfg.splits if s not in SPLITS]
    if bad or not cfg.splits:
        raise ValueError(f"splits must be a non-empty subset of {list(SPLITS)}, got {cfg.splits}")
    if min(cfg.frames, cfg.decision_points, cfg.generations, cfg.batch_size) < 1 or cfg.samples < 2:
        raise ValueError("frames, decision_points, generations and batch_size must be >= 1, samples >= 2")
    resolve_device(cfg.device)


def _folders(cfg: ValidateConfig, meta: dict) -> list[Path]:
    trained_on = meta.get("extra", {}).get("data", [])
    folders = [Path(p) for p in (cfg.data or trained_on)]
    if not folders:
        raise ValueError(f"{cfg.checkpoint} does not record its data; pass data=[DIR,...]")
    missing = [str(p) for p in folders if not (p / "metadata.json").is_file()]
    if missing:
        hint = " (the checkpoint's training data: make it with `cogwam-rl demos` or pass data=)"
        hint = "" if cfg.data else hint
        raise FileNotFoundError(f"no dataset at {', '.join(missing)}{hint}")
    return folders


def _dataset(folders: list[Path], split: str, task: str, vocab_hash: str) -> DemoDataset:
    from cogwam_rl.envs.demos import check_demo_versions

    holding = [f for f in folders if task in _recorded_tasks(f)]
    if not holding:
        raise ValueError(f"no episodes of {task!r} in {', '.join(map(str, folders))}")
    for folder in holding:
        check_demo_versions(folder, [task])  # stale task versions are refused, as in pretraining
    parts = [DemoDataset(f, split, tasks=[task], allow_update_share=True) for f in holding]
    for part in parts:
        if part.tokenizer.hash != vocab_hash:
            raise ValueError(
                f"{part.path} has another vocabulary than the checkpoint "
                f"({part.tokenizer.hash[:12]} vs {vocab_hash[:12]}); its token ids would be misread"
            )
    return DemoDataset.concat(parts)


def _recorded_tasks(folder: Path) -> set[str]:
    """The tasks a dataset folder holds episodes of (from its ``metadata.json`` shards)."""
    meta = json.loads((folder / "metadata.json").read_text())
    return {shard["task"] for shard in meta.get("shards", [])}


def validate_checkpoint(cfg: ValidateConfig, progress: bool = True) -> dict:
    """Per-(task, split) validation metrics of a checkpoint; written to ``cfg.out`` when set.

    Returns:
        ``{"checkpoint", "data", "config", "rows": [{"task", "split", "frames", "update_points", <metric>:
        value, ...}, ...]}``.

    Raises:
        ValueError / FileNotFoundError: a bad config value, a missing checkpoint or dataset, a task the
        data lacks, or data with another vocabulary than the checkpoint.
    """
    from cogwam_rl.checkpoint import META, resolve
    from cogwam_rl.policy import load_policy

    _check(cfg)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    meta = json.loads((resolve(cfg.checkpoint) / META).read_text())
    folders = _folders(cfg, meta)
    tasks = list(cfg.tasks) or list(meta.get("extra", {}).get("tasks", []))
    if not tasks:
        raise ValueError(f"{cfg.checkpoint} does not record its tasks; pass tasks=[...]")
    policy = load_policy(cfg.checkpoint, device=resolve_device(cfg.device))
    model, vocab_hash = policy.model, policy.policy_spec.vocab_hash
    shared = {f.name for f in fields(ValidationConfig)} & set(asdict(cfg))  # the budgets, not ``every``
    vcfg = ValidationConfig(**{name: getattr(cfg, name) for name in shared})
    rows = []
    bar = progress_bar(progress, len(tasks) * len(cfg.splits), "validate", unit="set")
    for task in tasks:
        for split in cfg.splits:
            data = _dataset(folders, split, task, vocab_hash)
            row = {"task": task, "split": split, "frames": len(data)}
            row["update_points"] = int(len(data.pools["update"]))
            row.update(validate(model, data, vcfg, seed=cfg.seed))
            rows.append(row)
            if bar is not None:
                bar.update(1)
    if bar is not None:
        bar.close()
    result = {
        "checkpoint": str(cfg.checkpoint),
        "data": [str(f) for f in folders],
        "config": asdict(cfg),
        "rows": rows,
    }
    if cfg.out:
        out = Path(cfg.out)
        write_json_atomic(out / "validation.json", result)
        write_text_atomic(out / "validation.md", format_validation(result) + "\n")
    return result


def _cell(row: dict, key: str) -> str:
    value = row.get(key)
    return "-" if value is None else f"{value:.3f}"


def format_validation(result: dict) -> str:
    """The rows as a markdown table, one line per (task, split); semantic columns are ``-`` for a
    model without the Semantic State."""
    cols = ["action_mse", "reverse_kl", "decision_f1", "subtask_match", "parse_fail"]
    lines = [
        f"Checkpoint `{result['checkpoint']}` on {', '.join(f'`{d}`' for d in result['data'])}",
        "",
        "| task | split | frames | UPDATE points | action MSE | reverse KL | decision F1 | subtask match "
        "| parse fail |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in result["rows"]:
        cells = " | ".join(_cell(row, c) for c in cols)
        head = f"| {row['task']} | {row['split']} | {row['frames']} | {row['update_points']}"
        lines.append(f"{head} | {cells} |")
    return "\n".join(lines)
