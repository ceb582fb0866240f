"""The options every ``cogwam-rl finetune algo=...`` run shares (``configs/finetune.yaml``); each algorithm
adds its own ``algo`` node (``configs/algo/<name>.yaml``)."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field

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
    noise_scale: scale of the flow-matching sampler's start noise in the collected rollouts (1 = the
        trained Gaussian, 0 = deterministic chunks; evaluate the result at the same value).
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
    noise_scale: float = 1.0


def check_common(cfg: FinetuneCommon) -> None:
    """The checks every fine-tuning algorithm shares (clear errors before any work)."""
    if not cfg.checkpoint:
        raise ValueError("checkpoint= is required (the pretrained run or checkpoint folder)")
    if not cfg.tasks:
        raise ValueError("tasks= must name at least one task")
    if not cfg.noise_scale >= 0.0:
        raise ValueError(f"noise_scale must be >= 0, got {cfg.noise_scale}")


REWARD_COSTS = ("regen_cost", "stale_cost", "noop_cost", "needless_cost", "late_cost")
"""The gate learners' reward costs (``StageProgressReward``), each ``>= 0``."""


def check_costs(algo, extra: tuple[str, ...] = ()) -> None:
    """Raises a ``ValueError`` naming every reward cost of ``algo`` (and ``extra`` fields) below 0."""
    bad = [f"algo.{k}={getattr(algo, k)}" for k in (*REWARD_COSTS, *extra) if not getattr(algo, k) >= 0]
    if bad:
        raise ValueError(f"{', '.join(bad)}: must be >= 0")


def reward_costs(algo) -> dict[str, float]:
    """``algo``'s reward costs as keyword arguments of ``make_torchrl_env`` / ``GateEnv``: one list
    (:data:`REWARD_COSTS`) for the learners to pass, so that a new cost is not copied into each."""
    return {k: float(getattr(algo, k)) for k in REWARD_COSTS}


def fixed_settings(cfg: FinetuneCommon, algo) -> dict:
    """What a resumed run must share with the run it continues: the base checkpoint, tasks, variant,
    seed, the sampler noise (only where it is not the default 1, so older runs still resume) and every
    ``algo`` field except ``iterations`` and ``checkpoint_every``."""
    a = {k: v for k, v in asdict(algo).items() if k not in ("iterations", "checkpoint_every")}
    keep = {"checkpoint": cfg.checkpoint, "tasks": cfg.tasks, "variant": cfg.variant, "seed": cfg.seed}
    if cfg.noise_scale != 1.0:
        keep["noise_scale"] = cfg.noise_scale
    return json.loads(json.dumps({**keep, "algo": a}))


def check_resumable(stored: dict | None, cfg: FinetuneCommon, algo, folder) -> None:
    """Raises a ``ValueError`` naming the differing settings unless the run in ``folder`` (its stored
    :func:`fixed_settings`) can be continued by ``cfg``. An ``algo`` field the stored run predates counts
    as its default, so runs started before a field was added still resume."""
    current = fixed_settings(cfg, algo)
    if stored is not None:
        defaults = fixed_settings(cfg, type(algo)())["algo"]
        stored = {**stored, "algo": {**defaults, **stored.get("algo", {})}}
    if stored == current:
        return
    old = stored or {}
    names = sorted(
        [k for k in set(old) | set(current) if k != "algo" and old.get(k) != current.get(k)]
        + [
            f"algo.{k}"
            for k in set(old.get("algo", {})) | set(current["algo"])
            if old.get("algo", {}).get(k) != current["algo"].get(k)
        ]
    )
    raise ValueError(
        f"cannot resume from {folder}: the config differs from the run's in {', '.join(names)} "
        f"(the run's settings: {stored})"
    )
