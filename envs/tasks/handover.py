"""``handover``: the left arm picks a block, hands it to the right arm, the right arm puts it on a pad.

The block is an elongated box lying along x, so that both grippers can hold it at once (the left at
its -x end, the right at its +x end) during the exchange, as in bimanual handover benchmarks
(robosuite TwoArmHandover, NOTES s.4).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..layout import COLORS, RGBA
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
DISTRACTOR_HALF = (0.02, 0.02, 0.02)
INSTRUCTIONS = (
    "hand the {c} block from the left arm to the right arm and put it on the {p} pad",
    "pass the {c} block to the right arm, then place it on the {p} pad",
    "use both arms to move the {c} block onto the {p} pad with a handover",
)


class Handover(Task):
    name = "handover"
    variants = ("std", "rand")
    max_steps = 300
    description = "left arm picks a block, hands it to the right arm, which puts it on a pad"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        texts = []
        for c, p in cls._color_pairs(variant):
            texts += [t.format(c=c, p=p) for t in INSTRUCTIONS]
            texts += [
                f"left arm: pick up the {c} block",
                f"right arm: take the {c} block from the left arm",
                f"left arm: let go of the {c} block",
                f"right arm: put the {c} block on the {p} pad",
            ]
        return texts

    @staticmethod
    def _color_pairs(variant: str) -> list[tuple[str, str]]:
        """(block colour, pad colour) pairs an episode can draw: std keeps the pad green; rand permutes."""
        if variant == "std":
            return [(c, PAD_COLOR) for c in BLOCK_COLORS]
        return [(c, p) for c in COLORS for p in COLORS if c != p]

    def build(self, scene: DualArmScene) -> None:
        scene.add_free_box("block", BLOCK_HALF, BLOCK_COLORS[0], (*BLOCK_START, BLOCK_HALF[2]))
        scene.add_pad("pad", PAD_HALF, PAD_COLOR, (*PAD_POS, PAD_HALF[2]))
        if self.variant == "rand":
            scene.add_free_box("distractor0", DISTRACTOR_HALF, "purple", (0.0, 0.25, DISTRACTOR_HALF[2]))

    def bind(self, env) -> None:
        super().bind(env)
        self.block_geom = self.model.geom("block").id
        self.block_body = self.model.body("block").id
        self.pad_geom = self.model.geom("pad").id
        self._pad_pos0 = self.model.geom_pos[self.pad_geom].copy()
        self.pad_color, self.pad_offset, self.distractors = PAD_COLOR, np.zeros(2), []
        self.color = BLOCK_COLORS[0]
        self.block_xy = np.array(BLOCK_START)
        self.block_yaw = 0.0

    # -- episode -----------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        rand = self.variant == "rand"
        pairs = self._color_pairs(self.variant)
        self.color, self.pad_color = pairs[int(rng.integers(len(pairs)))]
        # rand: wider initial poses, a colour permutation, the pad moved, and a distractor block
        spread, yaw = (0.07, 0.6) if rand else (0.04, 0.25)
        self.block_xy = np.array(BLOCK_START) + rng.uniform(-spread, spread, 2)
        self.block_yaw = float(rng.uniform(-yaw, yaw))
        self.pad_offset = rng.uniform(-0.04, 0.04, 2) if rand else np.zeros(2)
        self.instruction = INSTRUCTIONS[int(rng.integers(len(INSTRUCTIONS)))].format(
            c=self.color, p=self.pad_color
        )
        self.set_free_pose("block", (*self.block_xy, BLOCK_HALF[2] + 1e-4), self.block_yaw)
        if rand:
            others = [c for c in COLORS if c not in (self.color, self.pad_color)]
            self.distractors = [others[int(rng.integers(len(others)))]]
            xy = (rng.uniform(-0.3, 0.3), rng.uniform(0.2, 0.3))
            self.set_free_pose("distractor0", (*xy, DISTRACTOR_HALF[2] + 1e-4), float(rng.uniform(-1.5, 1.5)))
        self._apply_model()

    def _apply_model(self) -> None:
        self.model.geom_rgba[self.block_geom] = RGBA[self.color]
        self.model.geom_rgba[self.pad_geom] = RGBA[self.pad_color]
        self.model.geom_pos[self.pad_geom] = self._pad_pos0 + np.array([*self.pad_offset, 0.0])
        for k, color in enumerate(self.distractors):
            self.model.geom_rgba[self.model.geom(f"distractor{k}").id] = RGBA[color]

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
                f"right arm: put the {c} block on the {self.pad_color} pad",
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
        slots = [
            Slot("block", "block", self.color, body="block"),
            Slot("pad", "pad", self.pad_color, geom="pad"),
        ]
        return slots + [
            Slot(f"distractor{k}", "block", c, body=f"distractor{k}") for k, c in enumerate(self.distractors)
        ]

    def after_step(self, t: int) -> None:
        if self.data.xpos[self.block_body][2] < -0.05:
            self.fail("the block fell off the table")

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "color": self.color,
            "pad_color": self.pad_color,
            "pad_offset": self.pad_offset.copy(),
            "distractors": list(self.distractors),
            "block_xy": self.block_xy.copy(),
            "block_yaw": self.block_yaw,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.color = state["color"]
        self.pad_color = state["pad_color"]
        self.pad_offset = np.array(state["pad_offset"])
        self.distractors = list(state["distractors"])
        self.block_xy = np.array(state["block_xy"])
        self.block_yaw = float(state["block_yaw"])
        self._apply_model()
