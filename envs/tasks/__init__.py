"""Task registry: one module per task, each a :class:`~cogwam_rl.envs.tasks.base.Task` subclass."""

from __future__ import annotations

from .base import Slot, Task
from .drawer import Drawer
from .fill_box import FillBox
from .handover import Handover
from .sequence_press import SequencePress
from .stack import Stack

TASKS: dict[str, type[Task]] = {cls.name: cls for cls in (SequencePress, Handover, Stack, FillBox, Drawer)}

__all__ = ["TASKS", "Drawer", "FillBox", "Handover", "SequencePress", "Slot", "Stack", "Task"]
