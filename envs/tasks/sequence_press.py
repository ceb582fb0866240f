"""``sequence_press``: watch a lit panel show a colour order, then press the buttons in that order.

The panel lights 3-4 lamps with the order, all at once, for the first four replanning intervals (40
control steps), then goes dark. The first stage is observing it; it completes at the end of the first
replanning interval (step 10), while the panel is still lit, so the UPDATE that records it can see the
order (paper App. C: the memory is where the order lives from then on). After the panel goes dark
nothing in the observation shows the order or which presses are done: buttons spring back, dark lamps
report zeros. The buttons are locked (their slide joints have no travel) while the panel is lit, so
every press happens from memory. Pressing a button that is not due (out of order, or not in the
order) fails the episode; pressing an already-pressed colour again is ignored.

Press feedback: a correct press lights its place on the panel (lamp ``k`` for the ``k``-th press, in
the pressed colour) for ``FEEDBACK_STEPS`` control steps, one replanning interval, then the lamp goes
dark again. The moment of a transition is observable at the next replanning step, as the paper's gate
assumes (Sec. 3.3: the observation shows the semantic transition), while its history is not: once the
lamp is dark nothing shows which presses are done, and the order itself is never shown again.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ..layout import COLORS, DARK_RGBA, RGBA
from ..scene import DualArmScene
from ..stages import Stage
from .base import Slot, Task

BUTTON_COLORS = ("red", "green", "blue", "yellow")
BUTTON_X = (-0.21, -0.09, 0.09, 0.21)
BUTTON_Y = -0.02
PANEL_POS = (0.0, 0.3, 0.0)
SHOW_STEPS = 40
OBSERVE_STEP = 10
FEEDBACK_STEPS = 10  # a correct press lights its panel lamp this long (one replanning interval)
PRESS_DEPTH = 0.007
RELEASE_DEPTH = 0.003
CAP_TOP = 0.032  # cap top above the housing origin
N_DISTRACTORS = 2  # rand variant
DISTRACTOR_HALF = (0.02, 0.02, 0.02)
INSTRUCTIONS = (
    "press the buttons in the order shown on the panel",
    "watch the panel and then press the buttons in the same order",
    "remember the colour order on the panel and press the buttons in that order",
)


def button_arm(x: float) -> str:
    """Which arm presses a button: the one on its side of the table."""
    return "left" if x < 0 else "right"


class SequencePress(Task):
    name = "sequence_press"
    variants = ("std", "rand")
    max_steps = 360
    version = 2  # v2: press feedback lamps; the expert's idle arm waits at home
    description = "memorise a colour order shown for 40 steps, then press the buttons in that order"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        colors = BUTTON_COLORS if variant == "std" else COLORS
        orders = [", ".join(p) for n in (3, 4) for p in itertools.permutations(colors, n)]
        stages = [f"observe the order: {o}" for o in orders]
        stages += [f"{arm} arm: press the {c} button" for arm in ("left", "right") for c in colors]
        return list(INSTRUCTIONS) + stages

    def build(self, scene: DualArmScene) -> None:
        for i, (color, x) in enumerate(zip(BUTTON_COLORS, BUTTON_X, strict=True)):
            scene.add_button(f"button{i}", color, (x, BUTTON_Y, 0.0))
        scene.add_panel("panel", len(BUTTON_COLORS), PANEL_POS)
        if self.variant == "rand":
            for k in range(N_DISTRACTORS):
                scene.add_free_box(
                    f"distractor{k}", DISTRACTOR_HALF, "purple", (0.1 * k, -0.25, DISTRACTOR_HALF[2])
                )

    def bind(self, env) -> None:
        super().bind(env)
        m = self.model
        n = len(BUTTON_COLORS)
        self._button_qpos = np.array([m.joint(f"button{i}").qposadr[0] for i in range(n)])
        self._housing = np.array([m.body(f"button{i}_housing").id for i in range(n)])
        self._caps = np.array([m.geom(f"button{i}").id for i in range(n)])
        self._housing_pos0 = m.body_pos[self._housing].copy()
        self._lamps = np.array([m.geom(f"panel_lamp{i}").id for i in range(len(BUTTON_COLORS))])
        self._button_joints = np.array([m.joint(f"button{i}").id for i in range(n)])
        self._travel = m.jnt_range[self._button_joints].copy()
        self.colors: list[str] = list(BUTTON_COLORS)  # button colour at each position, left to right
        self.order: list[str] = list(BUTTON_COLORS[:3])
        self.distractors: list[str] = []
        self.offsets = np.zeros((len(BUTTON_COLORS), 2))
        self.n_pressed = 0
        self.down = np.zeros(len(BUTTON_COLORS), dtype=bool)
        self.pressed_at = np.full(len(BUTTON_COLORS), -1, dtype=np.int64)  # control step of press k
        self.t = 0

    # -- episode -----------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        rand = self.variant == "rand"
        # rand: a colour permutation over all colours, wider button placement, distractor blocks
        self.colors = [COLORS[i] for i in rng.permutation(len(COLORS))[:4]] if rand else list(BUTTON_COLORS)
        n = int(rng.integers(3, 5))
        self.order = [self.colors[i] for i in rng.permutation(len(self.colors))[:n]]
        self.offsets = rng.uniform(
            -0.025 if rand else -0.01, 0.025 if rand else 0.01, size=(len(BUTTON_COLORS), 2)
        )
        if rand:
            self.distractors = [COLORS[i] for i in rng.integers(len(COLORS), size=N_DISTRACTORS)]
            for k in range(N_DISTRACTORS):
                xy = (rng.uniform(-0.3, 0.3), rng.uniform(-0.3, -0.2))
                self.set_free_pose(
                    f"distractor{k}", (*xy, DISTRACTOR_HALF[2] + 1e-4), float(rng.uniform(-1.5, 1.5))
                )
        self.instruction = INSTRUCTIONS[int(rng.integers(len(INSTRUCTIONS)))]
        self.n_pressed = 0
        self.down[:] = False
        self.pressed_at[:] = -1
        self.t = 0
        self._apply_model()

    def _apply_model(self) -> None:
        n, d = len(BUTTON_COLORS), [True] * len(self.distractors)
        self._visible_dark = np.array([True] * n + [False] * n + d)
        self._visible_lit = np.array([True] * n + [i < len(self.order) for i in range(n)] + d)
        pos = self._housing_pos0.copy()
        pos[:, :2] += self.offsets
        self.model.body_pos[self._housing] = pos
        lit = self.lit
        locked = np.array([-1e-4, 0.0])
        self.model.jnt_range[self._button_joints] = locked if lit else self._travel
        for geom, color in zip(self._caps, self.colors, strict=True):
            self.model.geom_rgba[geom] = RGBA[color]
        for k, color in enumerate(self.distractors):
            self.model.geom_rgba[self.model.geom(f"distractor{k}").id] = RGBA[color]
        self._paint_lamps()

    def feedback(self) -> np.ndarray:
        """``[4]`` bool: which panel lamps show press feedback now (press ``k`` within FEEDBACK_STEPS)."""
        return (self.pressed_at >= 0) & (self.t - self.pressed_at < FEEDBACK_STEPS)

    def _lamp_on(self) -> np.ndarray:
        shown = np.arange(len(BUTTON_COLORS)) < len(self.order)
        return shown & (self.lit | self.feedback())

    def _paint_lamps(self) -> None:
        for i, (geom, on) in enumerate(zip(self._lamps, self._lamp_on(), strict=True)):
            self.model.geom_rgba[geom] = RGBA[self.order[i]] if on else DARK_RGBA

    @property
    def lit(self) -> bool:
        """The panel shows the order (and the buttons are locked)."""
        return self.t < SHOW_STEPS

    def button_body(self, color: str) -> str:
        """Name of the cap body of the button with that colour this episode."""
        return f"button{self.colors.index(color)}"

    def button_pos(self, color: str) -> np.ndarray:
        """World position of the top of a button's cap."""
        body = self.model.body(self.button_body(color)).id
        return self.data.xpos[body] + np.array([0.0, 0.0, 0.008])

    def button_top(self, color: str) -> np.ndarray:
        """World position of the top of a button's cap at rest (it does not move when pressed)."""
        housing = self._housing[self.colors.index(color)]
        return self.data.xpos[housing] + np.array([0.0, 0.0, CAP_TOP])

    def arm_for(self, color: str) -> str:
        return button_arm(float(self.button_top(color)[0]))

    def stages(self) -> list[Stage]:
        stages = [
            Stage(f"observe the order: {', '.join(self.order)}", lambda: self.t >= OBSERVE_STEP, weight=0.5)
        ]
        for k, color in enumerate(self.order):
            arm = self.arm_for(color)
            stages.append(
                Stage(
                    f"{arm} arm: press the {color} button",
                    lambda k=k: self.n_pressed > k,
                    shaping=lambda c=color, a=arm: float(
                        np.linalg.norm(self.env.arms[a].ee_pos(self.data) - self.button_pos(c))
                    ),
                )
            )
        return stages

    def slots(self) -> list[Slot]:
        buttons = [Slot(f"button{i}", "button", c, body=f"button{i}") for i, c in enumerate(self.colors)]
        lamps = [
            Slot(f"lamp{i}", "lamp", self.order[i] if i < len(self.order) else None, geom=f"panel_lamp{i}")
            for i in range(len(BUTTON_COLORS))
        ]
        distractors = [
            Slot(f"distractor{k}", "block", c, body=f"distractor{k}") for k, c in enumerate(self.distractors)
        ]
        return buttons + lamps + distractors

    def visible(self) -> np.ndarray:
        if self.lit:
            return self._visible_lit
        vis = self._visible_dark.copy()
        vis[len(BUTTON_COLORS) : 2 * len(BUTTON_COLORS)] = self._lamp_on()
        return vis

    def after_step(self, t: int) -> None:
        self.t = t
        if t == SHOW_STEPS:
            self._apply_model()  # the panel goes dark, the buttons unlock
        elif (self.pressed_at >= 0).any() and (t - self.pressed_at == FEEDBACK_STEPS).any():
            self._paint_lamps()  # a feedback lamp goes dark
        depth = -self.data.qpos[self._button_qpos]
        if not self.down.any() and depth.max() <= PRESS_DEPTH:
            return  # nothing pressed, nothing released (the common case)
        pressed_now = np.where(self.down, depth > RELEASE_DEPTH, depth > PRESS_DEPTH)
        for i in np.flatnonzero(pressed_now & ~self.down):
            color = self.colors[i]
            if color in self.order[: self.n_pressed]:
                continue  # pressing a finished colour again is harmless
            if self.n_pressed < len(self.order) and color == self.order[self.n_pressed]:
                self.pressed_at[self.n_pressed] = t
                self.n_pressed += 1
                self._paint_lamps()
            else:
                self.fail(f"pressed the {color} button out of order")
        self.down = pressed_now

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "order": list(self.order),
            "colors": list(self.colors),
            "distractors": list(self.distractors),
            "offsets": self.offsets.copy(),
            "n_pressed": self.n_pressed,
            "down": self.down.copy(),
            "pressed_at": self.pressed_at.copy(),
            "t": self.t,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.order = list(state["order"])
        self.colors = list(state["colors"])
        self.distractors = list(state["distractors"])
        self.offsets = np.array(state["offsets"])
        self.n_pressed = int(state["n_pressed"])
        self.down = np.array(state["down"], dtype=bool)
        self.pressed_at = np.array(state["pressed_at"], dtype=np.int64)
        self.t = int(state["t"])
        self._apply_model()
