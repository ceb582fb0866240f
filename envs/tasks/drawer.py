"""``drawer``: the left arm opens a drawer, the right arm puts a block inside, the left arm closes it.

An articulated-object coordination task. A fixed cabinet (five box walls, open toward the left arm)
stands on the table; the drawer is a child body on a slide joint along -x (toward the left arm), with
armature, damping and friction loss so that it stays where it is left. Its front panel carries a
handle block (4 cm wide in y) that a top-down gripper pinches between its fingers (which close along
world y at yaw 0) and pulls or pushes along x. The right arm picks a cube from its side of the table,
puts it into the open drawer's interior and lets go; then the left arm pushes the drawer closed.

Checklist (latched in order): open (joint > 80 % of the travel), pick up (grasped and lifted > 4 cm),
put in (block centre inside the drawer's inner footprint, at floor height, resting, not touched by the
right arm), close (joint < 10 % of the travel with the block still inside). The block falling off the
table fails the episode.

Observability: the block stays visible in the state observation while it is inside the closed drawer
(this is not a memory task; a head camera does not see it there, the state vector does).

Variants: ``std`` fixes the cabinet pose, starts the drawer closed, draws the block colour from three
colours and jitters the block a little. ``rand`` shifts the cabinet a little, starts the drawer up to
30 % open, draws the block from a wider area with any yaw, permutes all six colours and adds one or two
distractor blocks of other colours (an unused distractor is parked on the floor, outside the slots).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..layout import COLORS, RGBA
from ..scene import DualArmScene
from ..stages import Stage
from .base import Slot, Task

# -- geometry (metres) -----------------------------------------------------------------------------
BLOCK_HALF = 0.02
IX, IY = 0.05, 0.065  # inner half sizes of the drawer (x: sliding direction)
WALL = 0.008  # drawer wall thickness
WALL_H = 0.045  # drawer wall height above its floor
FLOOR_Z = 0.02  # world z of the drawer's floor top (the drawer body frame)
PANEL_T = 0.012  # front panel thickness
HANDLE_HALF = (0.025, 0.02, 0.012)
HANDLE_Z = 0.025  # handle centre above the drawer floor
GRASP_OUT = 0.03  # grasp point in front of the panel (the handle reaches 0.05 out)
TRAVEL = 0.12  # slide range
CLEAR = 0.004  # gap between drawer and cabinet
CAB_T = 0.01  # cabinet wall thickness
CAB_TOP = FLOOR_Z + WALL_H + 0.007  # underside of the cabinet's top plate
CABINET_POS = (0.08, 0.06)  # world xy of the drawer frame when closed
OPEN_FRAC, CLOSED_FRAC = 0.8, 0.1
LIFT = 0.04
REST_SPEED = 0.05  # m/s: the block counts as resting below this
CABINET_RGBA = (0.52, 0.36, 0.22, 1.0)
DRAWER_RGBA = (0.72, 0.56, 0.38, 1.0)
HANDLE_RGBA = (0.7, 0.7, 0.74, 1.0)

STD_COLORS = ("red", "blue", "yellow")
BLOCK_START = (0.22, -0.16)
N_DISTRACTORS = 2
PARK = np.array([0.0, 1.3, -0.75 + BLOCK_HALF])  # on the floor, behind the table: unused distractors
MAX_SAMPLE_TRIES = 200

INSTRUCTIONS = (
    "open the drawer, put the {c} block inside and close it",
    "put the {c} block in the drawer and close the drawer",
    "open the drawer with the left arm, put the {c} block in it with the right arm, then close it",
    "store the {c} block in the drawer",
)


def _colors(variant: str) -> tuple[str, ...]:
    return STD_COLORS if variant == "std" else COLORS


def furniture_rect(task: Drawer) -> tuple[np.ndarray, np.ndarray]:
    """World xy box ``(lo, hi)`` covering the cabinet and the drawer as far as it is open now."""
    x0 = task.closed_drawer_pos()
    y_out = IY + WALL + CLEAR + CAB_T
    lo = np.array([x0[0] - IX - PANEL_T - 2 * HANDLE_HALF[0] - task.opening() * TRAVEL, x0[1] - y_out])
    hi = np.array([x0[0] + IX + WALL + CLEAR + CAB_T, x0[1] + y_out])
    return lo, hi


class Drawer(Task):
    name = "drawer"
    variants = ("std", "rand")
    max_steps = 400
    description = "left arm opens a drawer, right arm puts a block inside, left arm closes the drawer"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        texts = []
        for c in _colors(variant):
            texts += [t.format(c=c) for t in INSTRUCTIONS]
            texts += cls.stage_texts(c)
        return texts

    @staticmethod
    def stage_texts(color: str) -> list[str]:
        return [
            "left arm: open the drawer",
            f"right arm: pick up the {color} block",
            f"right arm: put the {color} block in the drawer",
            "left arm: close the drawer",
        ]

    # -- construction ------------------------------------------------------------------------------
    def build(self, scene: DualArmScene) -> None:
        root = scene.root
        cab = root.worldbody.add("body", name="cabinet", pos=(*CABINET_POS, 0.0))
        # cavity: x in [-IX, x_back], |y| < y_in, z in [CAB_T, CAB_TOP] (cabinet frame, z = world z)
        x_back = IX + WALL + CLEAR
        y_in = IY + WALL + CLEAR
        x_mid, x_half = 0.5 * (x_back + CAB_T - IX), 0.5 * (x_back + CAB_T + IX)
        y_out = y_in + CAB_T
        h_mid, h_half = 0.5 * (CAB_T + CAB_TOP), 0.5 * (CAB_TOP - CAB_T)
        box = dict(type="box", rgba=CABINET_RGBA)
        cab.add(
            "geom", name="cabinet_bottom", pos=(x_mid, 0, CAB_T / 2), size=(x_half, y_out, CAB_T / 2), **box
        )
        cab.add(
            "geom",
            name="cabinet_top",
            pos=(x_mid, 0, CAB_TOP + CAB_T / 2),
            size=(x_half, y_out, CAB_T / 2),
            **box,
        )
        cab.add(
            "geom",
            name="cabinet_back",
            pos=(x_back + CAB_T / 2, 0, h_mid),
            size=(CAB_T / 2, y_out, h_half),
            **box,
        )
        for side, s in (("a", 1.0), ("b", -1.0)):
            cab.add(
                "geom",
                name=f"cabinet_side_{side}",
                pos=(0.5 * (x_back - IX), s * (y_in + CAB_T / 2), h_mid),
                size=(0.5 * (x_back + IX), CAB_T / 2, h_half),
                **box,
            )

        drawer = cab.add("body", name="drawer", pos=(0, 0, FLOOR_Z))
        drawer.add(
            "joint",
            name="drawer",
            type="slide",
            axis=(-1, 0, 0),
            range=(0, TRAVEL),
            armature=0.05,
            damping=4.0,
            frictionloss=0.8,
        )
        dbox = dict(type="box", rgba=DRAWER_RGBA, mass=0.06)
        drawer.add(
            "geom",
            name="drawer_floor",
            pos=(WALL / 2, 0, -0.004),
            size=(IX + WALL / 2, IY + WALL, 0.004),
            **dbox,
        )
        drawer.add(
            "geom",
            name="drawer_back",
            pos=(IX + WALL / 2, 0, WALL_H / 2),
            size=(WALL / 2, IY + WALL, WALL_H / 2),
            **dbox,
        )
        for side, s in (("a", 1.0), ("b", -1.0)):
            drawer.add(
                "geom",
                name=f"drawer_side_{side}",
                pos=(WALL / 2, s * (IY + WALL / 2), WALL_H / 2),
                size=(IX + WALL / 2, WALL / 2, WALL_H / 2),
                **dbox,
            )
        panel_top = WALL_H + 0.015
        drawer.add(
            "geom",
            name="drawer_panel",
            pos=(-(IX + PANEL_T / 2), 0, 0.5 * (panel_top - 0.008)),
            size=(PANEL_T / 2, y_out, 0.5 * (panel_top + 0.008)),
            **dbox,
        )
        drawer.add(
            "geom",
            name="handle",
            type="box",
            pos=(-(IX + PANEL_T + HANDLE_HALF[0]), 0, HANDLE_Z),
            size=HANDLE_HALF,
            rgba=HANDLE_RGBA,
            mass=0.03,
        )
        root.contact.add("exclude", body1="cabinet", body2="drawer")

        scene.add_free_box("block", (BLOCK_HALF,) * 3, STD_COLORS[0], (*BLOCK_START, BLOCK_HALF))
        if self.variant == "rand":
            for k in range(N_DISTRACTORS):
                scene.add_free_box(f"distractor{k}", (BLOCK_HALF,) * 3, COLORS[k + 1], PARK + [0.1 * k, 0, 0])

    def bind(self, env) -> None:
        super().bind(env)
        m = self.model
        self.block_geom = m.geom("block").id
        self.block_body = m.body("block").id
        self.handle_geom = m.geom("handle").id
        self.drawer_body = m.body("drawer").id
        self.cabinet_body = m.body("cabinet").id
        self._cabinet_pos0 = m.body_pos[self.cabinet_body].copy()
        self._drawer_qpos = m.joint("drawer").qposadr[0]
        self._block_dof = m.joint("block").dofadr[0]
        n = N_DISTRACTORS if self.variant == "rand" else 0
        self._distractor_geoms = [m.geom(f"distractor{k}").id for k in range(n)]
        self.color = STD_COLORS[0]
        self.distractor_colors: list[str] = []
        self.cabinet_offset = np.zeros(2)

    # -- episode -----------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        rand = self.variant == "rand"
        colors = _colors(self.variant)
        if rand:
            perm = [COLORS[i] for i in rng.permutation(len(COLORS))]
            self.color = perm[0]
            self.distractor_colors = perm[1 : 1 + int(rng.integers(1, N_DISTRACTORS + 1))]
            self.cabinet_offset = rng.uniform([-0.01, -0.025], [0.01, 0.025])
            opening = float(rng.uniform(0.0, 0.3)) * TRAVEL
        else:
            self.color = colors[int(rng.integers(len(colors)))]
            self.distractor_colors = []
            self.cabinet_offset = np.zeros(2)
            opening = 0.0
        self.instruction = INSTRUCTIONS[int(rng.integers(len(INSTRUCTIONS)))].format(c=self.color)
        self._apply_model()
        self.data.qpos[self._drawer_qpos] = opening
        placed: list[np.ndarray] = []
        names = ["block"] + [f"distractor{k}" for k in range(len(self.distractor_colors))]
        for name in names:
            if rand:
                xy = self._sample_xy(rng, placed, lo=(0.1, -0.3), hi=(0.3, -0.13))
                yaw = float(rng.uniform(-np.pi, np.pi))
            else:
                xy = np.array(BLOCK_START) + rng.uniform(-0.03, 0.03, 2)
                yaw = float(rng.uniform(-0.3, 0.3))
            placed.append(xy)
            self.set_free_pose(name, (*xy, BLOCK_HALF + 1e-4), yaw)
        for k in range(len(self.distractor_colors), len(self._distractor_geoms)):
            self.set_free_pose(f"distractor{k}", PARK + [0.1 * k, 0, 0])

    @staticmethod
    def _sample_xy(rng: np.random.Generator, placed: list[np.ndarray], lo, hi) -> np.ndarray:
        """A block position at least 0.1 m from the blocks placed so far (room for open fingers)."""
        for _ in range(MAX_SAMPLE_TRIES):
            xy = rng.uniform(lo, hi)
            if all(np.linalg.norm(xy - p) > 0.1 for p in placed):
                return xy
        raise RuntimeError("could not place the blocks apart")  # pragma: no cover - the area is large

    def _apply_model(self) -> None:
        self.model.geom_rgba[self.block_geom] = RGBA[self.color]
        for geom, color in zip(self._distractor_geoms, self.distractor_colors, strict=False):
            self.model.geom_rgba[geom] = RGBA[color]
        pos = self._cabinet_pos0.copy()
        pos[:2] += self.cabinet_offset
        self.model.body_pos[self.cabinet_body] = pos

    # -- queries (predicates and the expert) --------------------------------------------------------
    def opening(self) -> float:
        """Drawer opening as a fraction of the travel (0 closed, 1 fully open)."""
        return float(self.data.qpos[self._drawer_qpos]) / TRAVEL

    def block_pos(self) -> np.ndarray:
        return self.data.xpos[self.block_body].copy()

    def block_yaw(self) -> float:
        """Heading of the block's most horizontal body axis (a cube's yaw, modulo a quarter turn, even
        when it lies on another face)."""
        rot = self.data.xmat[self.block_body].reshape(3, 3)
        axis = rot[:, int(np.argmin(np.abs(rot[2])))]
        return float(np.arctan2(axis[1], axis[0]))

    def drawer_pos(self) -> np.ndarray:
        """World position of the centre of the drawer's floor top (the drawer body frame)."""
        return self.data.xpos[self.drawer_body].copy()

    def closed_drawer_pos(self) -> np.ndarray:
        return self.drawer_pos() + np.array([self.data.qpos[self._drawer_qpos], 0.0, 0.0])

    def handle_grasp_point(self, opening: float | None = None) -> np.ndarray:
        """World grasp point on the handle, now or at an opening fraction."""
        base = self.drawer_pos() if opening is None else self.closed_drawer_pos() - [opening * TRAVEL, 0, 0]
        return base + np.array([-(IX + PANEL_T + GRASP_OUT), 0.0, HANDLE_Z])

    def distractor_bodies(self) -> list[int]:
        """Body ids of this episode's distractor blocks."""
        return [self.model.body(f"distractor{k}").id for k in range(len(self.distractor_colors))]

    def block_in_drawer(self) -> bool:
        """The block's centre is inside the drawer's inner footprint, at the floor's height."""
        rel = self.data.xpos[self.block_body] - self.data.xpos[self.drawer_body]
        return bool(abs(rel[0]) < IX and abs(rel[1]) < IY and 0.0 < rel[2] < BLOCK_HALF + 0.015)

    def block_resting(self) -> bool:
        v = self.data.qvel[self._block_dof : self._block_dof + 3]
        return bool(float(v @ v) < REST_SPEED**2)

    def lifted(self) -> bool:
        return bool(self.data.xpos[self.block_body][2] > BLOCK_HALF + LIFT)

    def stages(self) -> list[Stage]:
        env, g, c = self.env, self.block_geom, self.color
        texts = self.stage_texts(c)

        def ee_dist(arm: str, point) -> float:
            return float(np.linalg.norm(env.arms[arm].ee_pos(self.data) - point))

        return [
            Stage(
                texts[0],
                lambda: self.opening() > OPEN_FRAC,
                shaping=lambda: ee_dist("left", self.handle_grasp_point()) + TRAVEL * (1.0 - self.opening()),
            ),
            Stage(
                texts[1],
                lambda: env.grasped("right", g) and self.lifted(),
                shaping=lambda: ee_dist("right", self.block_pos()),
            ),
            Stage(
                texts[2],
                lambda: self.block_in_drawer() and self.block_resting() and not env.touched_by("right", g),
                weight=1.5,
                shaping=lambda: float(np.linalg.norm(self.block_pos()[:2] - self.drawer_pos()[:2])),
            ),
            Stage(
                texts[3],
                lambda: self.opening() < CLOSED_FRAC and self.block_in_drawer(),
                shaping=lambda: ee_dist("left", self.handle_grasp_point()) + TRAVEL * self.opening(),
            ),
        ]

    def slots(self) -> list[Slot]:
        slots = [
            Slot("drawer", "drawer", None, body="drawer"),
            Slot("handle", "handle", None, geom="handle"),
            Slot("block", "block", self.color, body="block"),
        ]
        slots += [
            Slot(f"distractor{k}", "block", c, body=f"distractor{k}")
            for k, c in enumerate(self.distractor_colors)
        ]
        return slots

    def after_step(self, t: int) -> None:
        if self.data.xpos[self.block_body][2] < -0.05:
            self.fail(f"the {self.color} block fell off the table")

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "color": self.color,
            "distractor_colors": list(self.distractor_colors),
            "cabinet_offset": self.cabinet_offset.copy(),
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.color = state["color"]
        self.distractor_colors = list(state["distractor_colors"])
        self.cabinet_offset = np.array(state["cabinet_offset"])
        self._apply_model()
