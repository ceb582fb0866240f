"""The options every ``cogwam-rl finetune algo=...`` run shares (``configs/finetune.yaml``); each algorithm
adds its own ``algo`` node (``configs/algo/<name>.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass, field

SUITE = ["sequence_press", "handover", "stack", "fill_box", "drawer"]


@dataclass
class FinetuneCommon:
    """Attributes:
    name: run name; ``out`` defaults to ``runs/<name>``.
    checkpoint: the pretrained policy (a run folder or a checkpoint folder); required.
    tasks: tasks collected from (a multi-task batch: env ``i`` runs ``tasks[i % len(tasks)]``).
    variant: task variant of every env.
    max_steps: control-step limit of an episode (0 = the task's).
    out: run folder: ``config.yaml``, ``history.jsonl``, ``logs/``, ``plots/``, ``checkpoint/``.
    seed: torch and env seed (env RNGs start in the ``finetune`` seed range, disjoint from evaluation).
    threads: torch threads (0 = torch's default; one process on 2 cores: 2).
    logger: ``csv``, ``tensorboard``, ``wandb`` or ``""``.
    resume: continue from ``out/checkpoint`` (trained weights, optimizer, iteration).
    """

    name: str = "finetune"
    checkpoint: str = ""
    tasks: list[str] = field(default_factory=lambda: list(SUITE))
    variant: str = "std"
    max_steps: int = 0
    out: str = ""
    seed: int = 0
    threads: int = 2
    logger: str = "csv"
    resume: bool = False
