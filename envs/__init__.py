"""Dual-arm multi-stage MuJoCo tasks with stage checklists, scripted experts and TorchRL adapters.

Public API (later issues and users rely on these names):

- :func:`list_tasks` -> task names
- :func:`make` -> a ``gymnasium.Env`` (also registered as ``cogwam/<Task>-v0``)
- :func:`make_expert` -> the scripted expert of an env's task

``MUJOCO_GL`` defaults to ``egl`` (CPU rendering through Mesa) unless the user set it; it must be set
before ``mujoco`` is first imported, so this package sets it on import.
"""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")
if os.environ["MUJOCO_GL"] == "egl":
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

import gymnasium as gym  # noqa: E402

from .base import CogWAMEnv, EnvSnapshot  # noqa: E402
from .control import ACTION_DIM  # noqa: E402
from .experts import Expert, make_expert  # noqa: E402
from .tasks import TASKS  # noqa: E402


def list_tasks() -> list[str]:
    """Names of every task in the suite, in registration order."""
    return list(TASKS)


def task_versions(tasks=None) -> dict[str, int]:
    """``{task: version}``: a task's version is bumped whenever what its episodes show or do changes, so
    demonstrations and cached evaluations recorded with an older version are not mixed with new ones."""
    return {name: _task_class(name).version for name in (list_tasks() if tasks is None else tasks)}


def stale_task_versions(recorded: dict[str, int] | None, tasks) -> dict[str, tuple[int, int]]:
    """``{task: (recorded, current)}`` for every task of ``tasks`` whose recorded version (1 when the
    record predates versions) is not the current one."""
    recorded = recorded or {}
    return {t: (recorded.get(t, 1), v) for t, v in task_versions(tasks).items() if recorded.get(t, 1) != v}


def check_task_versions(recorded: dict[str, int] | None, tasks, where: str) -> None:
    """Raises ``ValueError`` naming every task of ``tasks`` whose recorded version (1 when the record
    predates versions) is not the current one."""
    stale = stale_task_versions(recorded, tasks)
    if stale:
        detail = ", ".join(f"{t} v{old} (now v{new})" for t, (old, new) in stale.items())
        raise ValueError(f"{where} was recorded with older tasks: {detail}; regenerate it")


def task_variants(task: str) -> tuple[str, ...]:
    return _task_class(task).variants


def _task_class(task: str):
    if task not in TASKS:
        raise ValueError(f"unknown task {task!r}; valid tasks: {', '.join(TASKS)}")
    return TASKS[task]


def make(
    task: str,
    *,
    variant: str = "std",
    obs_mode: str = "state",
    image_size: int = 64,
    reward_mode: str = "stage",
    render_mode: str | None = None,
    **kwargs,
) -> CogWAMEnv:
    """Builds a task env.

    Args:
        task: one of :func:`list_tasks`.
        variant: ``"std"`` (the later task issue adds ``"rand"``).
        obs_mode: ``"state"``, ``"pixels"`` or ``"state+pixels"``.
        image_size: side of each camera image (pixels).
        reward_mode: ``"sparse"``, ``"stage"`` or ``"dense"``.
        render_mode: ``None`` or ``"rgb_array"`` (head camera at ``render_size``).
        **kwargs: ``render_size``, ``max_episode_steps``, ``home_noise`` (see :class:`CogWAMEnv`).
    """
    options = dict(obs_mode=obs_mode, image_size=image_size, reward_mode=reward_mode, render_mode=render_mode)
    env = CogWAMEnv(_task_class(task)(variant), **options, **kwargs)
    env.spec = gym.envs.registration.EnvSpec(
        id=gym_id(task),
        entry_point="cogwam_rl.envs:make",
        kwargs={"task": task, "variant": variant, **options, **kwargs},
    )
    return env


def suite_texts(tasks: list[str] | None = None) -> list[str]:
    """Every instruction and stage text the suite (or ``tasks``) can produce, plus the done marker:
    the corpus the tokenizer's vocabulary is built from."""
    from .stages import SUBTASK_DONE

    texts = [SUBTASK_DONE]
    for name in tasks or list_tasks():
        cls = _task_class(name)
        for variant in cls.variants:
            texts += cls.all_texts(variant)
    return list(dict.fromkeys(texts))


def gym_id(task: str) -> str:
    """The gymnasium id of a task: ``sequence_press`` -> ``cogwam/SequencePress-v0``."""
    return "cogwam/" + "".join(part.capitalize() for part in task.split("_")) + "-v0"


for _name in TASKS:
    if gym_id(_name) not in gym.registry:
        gym.register(id=gym_id(_name), entry_point="cogwam_rl.envs:make", kwargs={"task": _name})


def __getattr__(name: str):
    if name == "GateEnv":  # imported on use: it loads the policy stack (torch, torchrl)
        from .gate_env import GateEnv

        return GateEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "ACTION_DIM",
    "CogWAMEnv",
    "check_task_versions",
    "stale_task_versions",
    "EnvSnapshot",
    "Expert",
    "GateEnv",
    "gym_id",
    "list_tasks",
    "make",
    "make_expert",
    "suite_texts",
    "task_versions",
]
