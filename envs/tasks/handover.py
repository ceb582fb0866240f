"""``handover``: the left arm picks a block, hands it to the right arm, the right arm puts it on a pad.

The block is an elongated box lying along x, so that both grippers can hold it at once (the left at
its -x end, the right at its +x end) during the exchange, as in bimanual handover benchmarks
(robosuite TwoArmHandover, NOTES s.4).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..layout import RGBA
from ..scene import DualArmScene
from ..stages import Stage
from .base import Slot, Task

BLOCK_HALF = (0.07, 0.016, 0.016)
BLOCK_COLORS = ("red", "blue", "yellow")
PAD_COLOR = "green"
PAD_HALF = (0.09, 0.06, 0.001)
PAD_POS = (0.25, -0.15)
BLOCK_START = (-0.25, 0.05)
LIFT = 0.04
INSTRUCTIONS = (
    "hand the {c} block from the left arm to the right arm and put it on the {p} pad",
    "pass the {c} block to the right arm, then place it on the {p} pad",
    "use both arms to move the {c} block onto the {p} pad with a handover",
)


class Handover(Task):
    name = "handover"
    max_steps = 300
    description = "left arm picks a block, hands it to the right arm, which puts it on a pad"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        texts = []
        for c in BLOCK_COLORS:
            texts += [t.format(c=c, p=PAD_COLOR) for t in INSTRUCTIONS]
            texts += [
                f"left arm: pick up the {c} block",
                f"right arm: take the {c} block from the left arm",
                f"left arm: let go of the {c} block",
                f"right arm: put the {c} block on the {PAD_COLOR} pad",
            ]
        return texts

    def build(self, scene: DualArmScene) -> None:
        scene.add_free_box("block", BLOCK_HALF, BLOCK_COLORS[0], (*BLOCK_START, BLOCK_HALF[2]))
        scene.add_pad("pad", PAD_HALF, PAD_COLOR, (*PAD_POS, PAD_HALF[2]))

    def bind(self, env) -> None:
        super().bind(env)
        self.block_geom = self.model.geom("block").id
        self.block_body = self.model.body("block").id
        self.pad_geom = self.model.geom("pad").id
        self.color = BLOCK_COLORS[0]
        self.block_xy = np.array(BLOCK_START)
        self.block_yaw = 0.0

    # -- episode -----------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        self.color = BLOCK_COLORS[int(rng.integers(len(BLOCK_COLORS)))]
        self.block_xy = np.array(BLOCK_START) + rng.uniform(-0.04, 0.04, 2)
        self.block_yaw = float(rng.uniform(-0.25, 0.25))
        self.instruction = INSTRUCTIONS[int(rng.integers(len(INSTRUCTIONS)))].format(
            c=self.color, p=PAD_COLOR
        )
        self.set_free_pose("block", (*self.block_xy, BLOCK_HALF[2] + 1e-4), self.block_yaw)
        self._apply_model()

    def _apply_model(self) -> None:
        self.model.geom_rgba[self.block_geom] = RGBA[self.color]

    # -- predicates --------------------------------------------------------------------------------
    def block_pos(self) -> np.ndarray:
        return self.data.xpos[self.block_body].copy()

    def lifted(self) -> bool:
        return bool(self.data.xpos[self.block_body][2] > BLOCK_HALF[2] + LIFT)

    def on_pad(self) -> bool:
        pos = self.data.xpos[self.block_body]
        pad = self.data.geom_xpos[self.pad_geom]
        inside = np.all(np.abs(pos[:2] - pad[:2]) < np.array(PAD_HALF[:2]))
        return bool(inside and pos[2] < BLOCK_HALF[2] + 0.01)

    def stages(self) -> list[Stage]:
        env, g, c = self.env, self.block_geom, self.color

        def dist(arm: str, offset: float) -> float:
            target = self.block_pos() + self.grasp_offset(offset)
            return float(np.linalg.norm(env.arms[arm].ee_pos(self.data) - target))

        return [
            Stage(
                f"left arm: pick up the {c} block",
                lambda: env.grasped("left", g) and self.lifted(),
                shaping=lambda: dist("left", -1.0),
            ),
            Stage(
                f"right arm: take the {c} block from the left arm",
                lambda: env.grasped("right", g) and env.grasped("left", g) and self.lifted(),
                shaping=lambda: dist("right", 1.0),
            ),
            Stage(
                f"left arm: let go of the {c} block",
                lambda: env.grasped("right", g) and not env.touched_by("left", g) and self.lifted(),
                weight=0.5,
                shaping=lambda: 0.08 - env.arms["left"].opening(self.data),
            ),
            Stage(
                f"right arm: put the {c} block on the {PAD_COLOR} pad",
                lambda: self.on_pad() and not env.touched_by("right", g),
                weight=1.5,
                shaping=lambda: float(
                    np.linalg.norm(self.block_pos()[:2] - self.data.geom_xpos[self.pad_geom][:2])
                ),
            ),
        ]

    def grasp_offset(self, side: float) -> np.ndarray:
        """World offset from the block centre to the grasp point at its -x (side=-1) or +x (side=+1) end."""
        quat = self.data.xquat[self.block_body]
        yaw = 2.0 * np.arctan2(quat[3], quat[0])
        along = 0.045 * side
        return np.array([np.cos(yaw) * along, np.sin(yaw) * along, 0.0])

    def slots(self) -> list[Slot]:
        return [Slot("block", "block", self.color, body="block"), Slot("pad", "pad", PAD_COLOR, geom="pad")]

    def after_step(self, t: int) -> None:
        if self.data.xpos[self.block_body][2] < -0.05:
            self.fail("the block fell off the table")

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "color": self.color,
            "block_xy": self.block_xy.copy(),
            "block_yaw": self.block_yaw,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.color = state["color"]
        self.block_xy = np.array(state["block_xy"])
        self.block_yaw = float(state["block_yaw"])
        self._apply_model()
