"""``cogwam-rl envs``: the task suite with stage checklists, as a person reads it."""

from __future__ import annotations

from dataclasses import dataclass, field

from .base import CONTROL_HZ, N_SUBSTEPS
from .control import ACTION_DIM
from .layout import STATE_DIM


@dataclass
class EnvsConfig:
    """Attributes:
    tasks: tasks to describe (default: all).
    seed: episode whose instruction and checklist are shown (orders and colours vary per episode).
    """

    tasks: list[str] = field(default_factory=list)
    seed: int = 0


def describe_tasks(cfg: EnvsConfig) -> str:
    from . import TASKS, list_tasks, make

    lines = [
        f"Control {CONTROL_HZ} Hz ({N_SUBSTEPS} physics substeps of 2 ms); "
        f"action dim {ACTION_DIM} in [-1, 1]; state dim {STATE_DIM}.",
        "",
    ]
    for name in cfg.tasks or list_tasks():
        env = make(name)
        _, info = env.reset(seed=cfg.seed)
        cls = TASKS[name]
        lines.append(
            f"{name}  (gym id {env.spec.id}; variants: {', '.join(cls.variants)}; step limit {cls.max_steps})"
        )
        lines.append(f"  {cls.description}")
        lines.append(f"  instruction (seed {cfg.seed}): {info['instruction']}")
        for k, text in enumerate(info["stage_texts"]):
            lines.append(f"    {k + 1}. {text}")
        lines.append("")
        env.close()
    return "\n".join(lines).rstrip() + "\n"
