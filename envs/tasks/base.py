"""The one base class every task derives from: what a task adds to the scene, randomises per episode,
checks per control step, and shows in the state observation."""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import mujoco
import numpy as np

from ..scene import DualArmScene
from ..stages import Stage

if TYPE_CHECKING:
    from ..base import CogWAMEnv


@dataclass
class Slot:
    """An object in the state observation: one row of the slot block (see ``envs/layout.py``).

    Exactly one of ``body`` / ``geom`` names where the pose is read from.
    """

    name: str
    obj_type: str
    color: str | None
    body: str | None = None
    geom: str | None = None


class Task(abc.ABC):
    """A multi-stage task on the dual-arm scene.

    Lifecycle: ``build(scene)`` once (adds bodies), ``bind(env)`` once after compilation, then per
    episode ``reset(rng)`` (randomises and writes qpos/model colours), ``stages()`` (the checklist of
    this episode), and after every control step ``after_step(t)`` (events, lamps, failure checks).
    """

    name: ClassVar[str]
    variants: ClassVar[tuple[str, ...]] = ("std",)
    max_steps: ClassVar[int] = 300
    description: ClassVar[str] = ""
    version: ClassVar[int] = 1  # bump when episodes change (demos and the evaluation cache record it)

    def __init__(self, variant: str = "std") -> None:
        if variant not in self.variants:
            raise ValueError(
                f"task {self.name!r} has no variant {variant!r}; valid variants: {', '.join(self.variants)}"
            )
        self.variant = variant
        self.instruction = ""
        self.failed = False
        self.failure_reason = ""

    # -- vocabulary --------------------------------------------------------------------------------
    @classmethod
    @abc.abstractmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        """Every instruction and stage text an episode of this task can produce (for the tokenizer)."""

    # -- construction ------------------------------------------------------------------------------
    @abc.abstractmethod
    def build(self, scene: DualArmScene) -> None:
        """Adds the task's objects to the scene."""

    def bind(self, env: CogWAMEnv) -> None:
        """Caches ids of the compiled model. Subclasses extend it; ``self.env`` is set here."""
        self.env = env
        self.model: mujoco.MjModel = env.model
        self.data: mujoco.MjData = env.data

    # -- per episode -------------------------------------------------------------------------------
    @abc.abstractmethod
    def reset(self, rng: np.random.Generator) -> None:
        """Randomises the episode (object poses, colours, orders) and sets ``self.instruction``."""

    @abc.abstractmethod
    def stages(self) -> list[Stage]:
        """The ordered checklist of the current episode."""

    @abc.abstractmethod
    def slots(self) -> list[Slot]:
        """The objects of the current episode in slot order (at most ``layout.NUM_SLOTS``)."""

    def visible(self) -> np.ndarray:
        """``[num_slots]`` bool: which slots are observable now (default: all)."""
        return np.ones(len(self.slots()), dtype=bool)

    def after_step(self, t: int) -> None:  # noqa: B027 - optional hook
        """Called after each control step ``t`` (1-based) before the stage predicates are evaluated."""

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        """Episode parameters and task-side state (copyable, no references into MuJoCo)."""
        return {"instruction": self.instruction, "failed": self.failed, "failure_reason": self.failure_reason}

    def set_state(self, state: dict[str, Any]) -> None:
        """Restores :meth:`get_state`; re-applies anything the task writes into the model."""
        self.instruction = state["instruction"]
        self.failed = state["failed"]
        self.failure_reason = state["failure_reason"]

    # -- helpers for subclasses --------------------------------------------------------------------
    def set_free_pose(self, joint: str, pos, yaw: float = 0.0) -> None:
        adr = self.model.joint(joint).qposadr[0]
        self.data.qpos[adr : adr + 3] = pos
        self.data.qpos[adr + 3 : adr + 7] = (np.cos(yaw / 2), 0.0, 0.0, np.sin(yaw / 2))
        dadr = self.model.joint(joint).dofadr[0]
        self.data.qvel[dadr : dadr + 6] = 0.0

    def fail(self, reason: str) -> None:
        if not self.failed:
            self.failed, self.failure_reason = True, reason
