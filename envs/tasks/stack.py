"""``stack``: stack three coloured blocks in the order the instruction names (language grounding).

The base block lies near the table centre, one block on the left side and one on the right; the
checklist names the arm of each move by the side its block starts on. Which side holds the middle
block, the colours and the instruction template are random per episode, and the slots are listed in
colour order, so only the instruction tells which block goes where. The ``rand`` variant draws the
colours from all six, adds one or two distractor blocks (which must not be put on the stack) and
widens the position ranges.

Predicates: *picked* = the arm holds the block with both fingers and it is lifted more than 4 cm;
*placed* = the block rests on the lower one (centres within 1.5 cm in xy, one block height above it)
and no arm touches it. The last stage checks the whole tower (base on the table, middle on base, top
on middle), so a tower knocked over after an earlier stage latched has to be rebuilt.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ..layout import ARMS, COLORS, RGBA
from ..scene import DualArmScene
from ..stages import Stage
from .base import Slot, Task

HALF = 0.02
BLOCK_HALF = (HALF, HALF, HALF)
BLOCK_MASS = 0.05
STD_COLORS = ("red", "green", "blue", "yellow")
ROLES = ("base", "mid", "top")
LIFT = 0.04  # picked: the block is lifted more than this above resting on the table
PLACE_XY_TOL = 0.015
PLACE_Z_TOL = 0.008
TABLE_Z_TOL = 0.006
FALL_Z = -0.05
MIN_SEPARATION = 0.1  # between block centres at reset (the open fingers need room)
PARK = (1.2, 1.2, -0.75 + HALF)  # on the floor, far from the table: an unused distractor body
MAX_DISTRACTORS = 2
RANGES = {
    # (x range of the base, y range of the base, |x| range of the side blocks, y range of the side blocks)
    "std": ((-0.05, 0.05), (-0.06, 0.06), (0.21, 0.29), (-0.10, 0.10)),
    "rand": ((-0.05, 0.05), (-0.10, 0.10), (0.17, 0.32), (-0.18, 0.18)),
}
DISTRACTOR_RANGE = ((-0.32, 0.32), (-0.22, 0.22))
INSTRUCTIONS = (
    "stack the {m} block on the {b} block and the {t} block on the {m} block",
    "build a tower: {b} at the bottom, then {m}, then {t}",
    "put the {m} block on the {b} block, then put the {t} block on the {m} block",
    "make a stack with the {b} block at the bottom, the {m} block in the middle and the {t} block on top",
)


def other_arm(arm: str) -> str:
    return "right" if arm == "left" else "left"


def pick_text(arm: str, color: str) -> str:
    return f"{arm} arm: pick up the {color} block"


def place_text(arm: str, color: str, lower: str) -> str:
    return f"{arm} arm: put the {color} block on the {lower} block"


class Stack(Task):
    name = "stack"
    variants = ("std", "rand")
    max_steps = 400
    description = "stack three coloured blocks in the order the instruction names, one arm per side"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        palette = STD_COLORS if variant == "std" else COLORS
        texts = []
        for b, m, t in itertools.permutations(palette, 3):
            texts += [tpl.format(b=b, m=m, t=t) for tpl in INSTRUCTIONS]
        for arm in ARMS:
            for c in palette:
                texts.append(pick_text(arm, c))
                texts += [place_text(arm, c, d) for d in palette if d != c]
        return texts

    # -- construction ------------------------------------------------------------------------------
    @property
    def n_bodies(self) -> int:
        return 3 + (MAX_DISTRACTORS if self.variant == "rand" else 0)

    def build(self, scene: DualArmScene) -> None:
        for k in range(self.n_bodies):
            pos = (-0.3 + 0.15 * k, 0.3, HALF)
            scene.add_free_box(f"stack_block{k}", BLOCK_HALF, COLORS[k], pos, mass=BLOCK_MASS)

    def bind(self, env) -> None:
        super().bind(env)
        m = self.model
        self._body_ids = [m.body(f"stack_block{k}").id for k in range(self.n_bodies)]
        self._geom_ids = [m.geom(f"stack_block{k}").id for k in range(self.n_bodies)]
        self.table_geom = m.geom("table").id
        # episode parameters (reset overwrites them)
        self.colors: dict[str, str] = dict(zip(ROLES, STD_COLORS, strict=False))
        self.body_of: dict[str, int] = {r: k for k, r in enumerate(ROLES)}
        self.start: dict[str, np.ndarray] = {r: np.zeros(2) for r in ROLES}
        self.yaw0: dict[str, float] = {r: 0.0 for r in ROLES}
        self.arm_of: dict[str, str] = {"base": "left", "mid": "left", "top": "right"}
        self.template = 0

    # -- episode -----------------------------------------------------------------------------------
    @property
    def keys(self) -> list[str]:
        """The blocks of this episode: the three roles, then the distractors ``d0``, ``d1``."""
        return list(self.colors)

    @property
    def distractors(self) -> list[str]:
        return [k for k in self.colors if k not in ROLES]

    def reset(self, rng: np.random.Generator) -> None:
        rand = self.variant == "rand"
        palette = COLORS if rand else STD_COLORS
        n_distr = int(rng.integers(1, MAX_DISTRACTORS + 1)) if rand else 0
        picked = [palette[i] for i in rng.permutation(len(palette))[: 3 + n_distr]]
        keys = [*ROLES, *(f"d{i}" for i in range(n_distr))]
        self.colors = dict(zip(keys, picked, strict=True))
        bodies = rng.permutation(self.n_bodies)
        self.body_of = {k: int(bodies[i]) for i, k in enumerate(keys)}
        mid_side = ARMS[int(rng.integers(2))]
        self.arm_of = {"base": mid_side, "mid": mid_side, "top": other_arm(mid_side)}
        self.template = int(rng.integers(len(INSTRUCTIONS)))
        self.start, self.yaw0 = self._sample_positions(rng, keys, mid_side)
        c = self.colors
        self.instruction = INSTRUCTIONS[self.template].format(b=c["base"], m=c["mid"], t=c["top"])
        for k in keys:
            self.set_free_pose(f"stack_block{self.body_of[k]}", (*self.start[k], HALF + 1e-4), self.yaw0[k])
        for b in set(range(self.n_bodies)) - set(self.body_of.values()):
            self.set_free_pose(f"stack_block{b}", PARK)
        self._apply_model()

    def _sample_positions(self, rng, keys, mid_side):
        bx, by, sx, sy = RANGES[self.variant]
        sign = {"left": -1.0, "right": 1.0}
        for _ in range(200):
            start = {"base": np.array([rng.uniform(*bx), rng.uniform(*by)])}
            for role in ("mid", "top"):
                side = mid_side if role == "mid" else other_arm(mid_side)
                start[role] = np.array([sign[side] * rng.uniform(*sx), rng.uniform(*sy)])
            ok = True
            for k in keys[3:]:
                xy = np.array([rng.uniform(*DISTRACTOR_RANGE[0]), rng.uniform(*DISTRACTOR_RANGE[1])])
                if any(np.linalg.norm(xy - p) < MIN_SEPARATION for p in start.values()):
                    ok = False
                    break
                start[k] = xy
            if ok and all(
                np.linalg.norm(start[a] - start[b]) >= MIN_SEPARATION
                for a, b in itertools.combinations(start, 2)
            ):
                break
        yaw = {k: float(rng.uniform(-np.pi / 4, np.pi / 4)) for k in keys}
        return start, yaw

    def _apply_model(self) -> None:
        for g in self._geom_ids:
            self.model.geom_rgba[g] = (0.5, 0.5, 0.5, 0.0)  # an unused (parked) body is invisible
        for k, b in self.body_of.items():
            self.model.geom_rgba[self._geom_ids[b]] = RGBA[self.colors[k]]

    # -- state queries (tasks' predicates; the expert uses them too) -------------------------------
    def body(self, key: str) -> int:
        return self._body_ids[self.body_of[key]]

    def geom(self, key: str) -> int:
        return self._geom_ids[self.body_of[key]]

    def pos(self, key: str) -> np.ndarray:
        return self.data.xpos[self.body(key)].copy()

    def upright(self, key: str) -> bool:
        """A face of the cube points up (it lies flat on some face)."""
        rot = self.data.xmat[self.body(key)].reshape(3, 3)
        return bool(np.abs(rot[2]).max() > 0.97)

    def face_yaw(self, key: str) -> float:
        """World yaw of a horizontal face normal of the cube, in [-pi/4, pi/4)."""
        rot = self.data.xmat[self.body(key)].reshape(3, 3)
        up = int(np.argmax(np.abs(rot[2])))
        axis = rot[:, (up + 1) % 3]
        yaw = float(np.arctan2(axis[1], axis[0]))
        return float((yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4)

    def lifted(self, key: str) -> bool:
        return bool(self.pos(key)[2] > HALF + LIFT)

    def on_table(self, key: str) -> bool:
        return bool(self.pos(key)[2] < HALF + TABLE_Z_TOL and self.upright(key))

    def rests_on(self, key: str, lower: str) -> bool:
        """``key`` lies on ``lower``: centred within 1.5 cm in xy, one block height above it."""
        p, q = self.pos(key), self.pos(lower)
        return bool(
            np.linalg.norm(p[:2] - q[:2]) < PLACE_XY_TOL
            and abs(p[2] - q[2] - 2 * HALF) < PLACE_Z_TOL
            and self.upright(key)
        )

    def touched(self, key: str) -> bool:
        """Either finger of either arm touches the block."""
        g = self.geom(key)
        return any(self.env.touched_by(arm, g) for arm in ARMS)

    def picked(self, arm: str, key: str) -> bool:
        return bool(self.env.grasped(arm, self.geom(key)) and self.lifted(key))

    def placed(self, key: str, lower: str) -> bool:
        return self.rests_on(key, lower) and not self.touched(key)

    def tower(self) -> bool:
        """The whole tower stands: base on the table, middle on base, top on middle, no arm touching."""
        return (
            self.on_table("base")
            and self.rests_on("mid", "base")
            and self.rests_on("top", "mid")
            and not self.touched("mid")
            and not self.touched("top")
        )

    def stages(self) -> list[Stage]:
        env, c, arm = self.env, self.colors, self.arm_of

        def reach(a: str, key: str) -> float:
            return float(np.linalg.norm(env.arms[a].ee_pos(self.data) - self.pos(key)))

        def place_err(key: str, lower: str) -> float:
            return float(np.linalg.norm(self.pos(key) - self.pos(lower) - np.array([0.0, 0.0, 2 * HALF])))

        return [
            Stage(
                pick_text(arm["mid"], c["mid"]),
                lambda: self.picked(arm["mid"], "mid"),
                shaping=lambda: reach(arm["mid"], "mid"),
            ),
            Stage(
                place_text(arm["mid"], c["mid"], c["base"]),
                lambda: self.on_table("base") and self.placed("mid", "base"),
                weight=1.5,
                shaping=lambda: place_err("mid", "base"),
            ),
            Stage(
                pick_text(arm["top"], c["top"]),
                lambda: self.picked(arm["top"], "top"),
                shaping=lambda: reach(arm["top"], "top"),
            ),
            Stage(
                place_text(arm["top"], c["top"], c["mid"]),
                self.tower,
                weight=1.5,
                shaping=lambda: place_err("top", "mid") + place_err("mid", "base"),
            ),
        ]

    def slots(self) -> list[Slot]:
        keys = sorted(self.colors, key=lambda k: COLORS.index(self.colors[k]))
        return [
            Slot(f"{self.colors[k]}_block", "block", self.colors[k], body=f"stack_block{self.body_of[k]}")
            for k in keys
        ]

    def after_step(self, t: int) -> None:
        for k in self.keys:
            if self.pos(k)[2] < FALL_Z:
                self.fail(f"the {self.colors[k]} block fell off the table")
                return
        for d in self.distractors:
            g, z = self.geom(d), self.pos(d)[2]
            for r in ROLES:
                if self.env.in_contact(g, self.geom(r)) and z > self.pos(r)[2] + 1.25 * HALF:
                    self.fail(f"the {self.colors[d]} block was put on the stack")
                    return

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "colors": dict(self.colors),
            "body_of": dict(self.body_of),
            "arm_of": dict(self.arm_of),
            "start": {k: v.copy() for k, v in self.start.items()},
            "yaw0": dict(self.yaw0),
            "template": self.template,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.colors = dict(state["colors"])
        self.body_of = {k: int(v) for k, v in state["body_of"].items()}
        self.arm_of = dict(state["arm_of"])
        self.start = {k: np.array(v) for k, v in state["start"].items()}
        self.yaw0 = {k: float(v) for k, v in state["yaw0"].items()}
        self.template = int(state["template"])
        self._apply_model()
