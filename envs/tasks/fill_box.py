"""``fill_box``: put N identical items into an opaque open box, one by one, while spares stay outside.

N (2 to 4) is stated in the instruction; 1 to 3 spare items of the same look stay on the table, so the
items still in view do not reveal how many are already in the box. Items inside the box are hidden
from every observation: their slots report zeros with visibility 0, and their geoms are transparent
(alpha 0) in every camera while inside. The slot block always holds ``MAX_ITEMS`` item slots in an
order drawn per episode, and items the episode does not use look exactly like items in the box, so
neither the number of hidden slots nor their places tell how many items went in (task v1 listed only
the episode's items, in a fixed order: the hidden slots counted the items in the box). The checklist
repeats the same sentence per item ("left arm: put an item into the box"), with the arm the expert's
plan uses (alternating where both sides still have items): a memory must count completions of
identical events. Putting more than N items in, or an item falling off the table, fails the episode.

The checklist ends with a last stage, "both arms: go back to rest": after the N-th item both hands return
to their rest poses (within ``HOME_TOL``) and stay there for ``HOME_HOLD`` control steps, with no hand on
an item. Task v2 ended the episode with success as soon as the N-th item was in, so a policy without a
memory that simply kept filling stopped at the right count; in v3 that policy reaches for an item more
and fails, and only a policy that knows how many items went in stops and rests. Whether to stop is not
in the current observation: with 1 to 3 spares of the same look, the items left on the table leave the
count ambiguous.

The box is a static body of four wall geoms (no lid) standing on the table; items rest on the table
inside it. Items start on both sides of the table: the left arm takes items with ``x < 0``, the right
arm items with ``x > 0``. ``std``: a fixed item colour and a fixed box pose; ``rand``: a random item
colour, wider start ranges, a jittered box and a distractor block of another colour.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..layout import ARMS, COLORS, HOME, RGBA
from ..scene import DualArmScene
from ..stages import Stage
from .base import Slot, Task

ITEM_HALF = 0.02  # items are 4 cm cubes
MAX_TARGET = 4
MIN_TARGET = 2
MAX_SPARES = 3
MAX_ITEMS = MAX_TARGET + MAX_SPARES
BOX_POS = (0.0, 0.1)
BOX_INNER = (0.10, 0.08)  # inner half extents (x, y) of the open box
WALL_HALF_T = 0.006  # half thickness of a wall
WALL_TOP = 0.07  # wall height above the table
BOX_OUTER = (BOX_INNER[0] + 2 * WALL_HALF_T, BOX_INNER[1] + 2 * WALL_HALF_T)
BOX_RGBA = (0.42, 0.33, 0.24, 1.0)
BOX_FLOOR_RGBA = (0.30, 0.23, 0.17, 1.0)
DISTRACTOR_HALF = (0.022, 0.022, 0.022)
STD_COLOR = "red"
FALL_Z = -0.05
STEPS_PER_ITEM = 150
# start regions per side: |x| range and y range of the item centres
REGIONS = {"std": ((0.17, 0.33), (-0.22, 0.10)), "rand": ((0.13, 0.36), (-0.28, 0.30))}
YAW_RANGE = {"std": 0.3, "rand": np.pi / 4}
BOX_JITTER = {"std": 0.0, "rand": 0.02}
MIN_ITEM_DIST = 0.09  # centre distance between start positions (room for open fingers)
MIN_BOX_DIST = 0.07  # start distance of an item centre from the box's outer walls
PARK = (1.0, -0.73)  # (y, z) where unused bodies rest on the floor, hidden behind the table
NUMBERS = {2: "two", 3: "three", 4: "four"}
INSTRUCTIONS = (
    "put {n} items into the box",
    "place {n} items in the box one by one",
    "fill the box with {n} items",
    "move {n} of the items into the box and leave the rest on the table",
)
STAGE_TEXT = "{arm} arm: put an item into the box"
REST_TEXT = "both arms: go back to rest"
HOME_TOL = 0.07  # hand distance from HOME (m) that counts as resting (the experts' rest jitter is < 5 cm)
HOME_HOLD = 15  # control steps (0.6 s) both hands rest, all N items in, before the last stage completes


def side_arm(x: float) -> str:
    """Which arm takes an item: the one on its side of the table."""
    return "left" if x < 0 else "right"


def plan_arms(n_target: int, n_left: int, n_right: int) -> list[str]:
    """The arm for each of the ``n_target`` items: alternating while both sides still have items, the
    side with more items first (left on a tie)."""
    left, right = n_left, n_right
    arms: list[str] = []
    for _ in range(n_target):
        if not arms:
            arm = "left" if left >= right else "right"
        else:
            other = "right" if arms[-1] == "left" else "left"
            arm = other if (left if other == "left" else right) > 0 else arms[-1]
        if (left if arm == "left" else right) == 0:
            raise ValueError("not enough items for the plan")
        if arm == "left":
            left -= 1
        else:
            right -= 1
        arms.append(arm)
    return arms


def rect_distance(p: np.ndarray, half: tuple[float, float]) -> float:
    """Distance of an xy point (box frame) from an axis-aligned rectangle (0 inside)."""
    d = np.maximum(np.abs(p) - np.asarray(half), 0.0)
    return float(np.hypot(d[0], d[1]))


class FillBox(Task):
    name = "fill_box"
    variants = ("std", "rand")
    # v2: MAX_ITEMS item slots in a per-episode order (the slot count no longer shows progress);
    # v3: the last stage, both arms back to rest after the N-th item (a policy must know when to stop)
    version = 3
    max_steps = STEPS_PER_ITEM * MAX_TARGET + 100
    description = "put N of several identical items into an opaque box, one by one (hidden progress)"

    @classmethod
    def all_texts(cls, variant: str = "std") -> list[str]:
        texts = [t.format(n=NUMBERS[n]) for n in range(MIN_TARGET, MAX_TARGET + 1) for t in INSTRUCTIONS]
        return texts + [STAGE_TEXT.format(arm=arm) for arm in ("left", "right")] + [REST_TEXT]

    # -- construction ------------------------------------------------------------------------------
    def build(self, scene: DualArmScene) -> None:
        box = scene.root.worldbody.add("body", name="box", pos=(*BOX_POS, 0.0))
        ix, iy = BOX_INNER
        t, h = WALL_HALF_T, WALL_TOP / 2
        walls = {
            "xn": ((-(ix + t), 0.0, h), (t, iy + 2 * t, h)),
            "xp": ((ix + t, 0.0, h), (t, iy + 2 * t, h)),
            "yn": ((0.0, -(iy + t), h), (ix, t, h)),
            "yp": ((0.0, iy + t, h), (ix, t, h)),
        }
        for key, (pos, size) in walls.items():
            box.add("geom", name=f"box_wall_{key}", type="box", pos=pos, size=size, rgba=BOX_RGBA)
        box.add(
            "geom",
            name="box_floor",
            type="box",
            pos=(0.0, 0.0, 0.0005),
            size=(ix, iy, 0.0005),
            rgba=BOX_FLOOR_RGBA,
            contype=0,
            conaffinity=0,
        )
        for i in range(MAX_ITEMS):
            scene.add_free_box(
                f"item{i}", (ITEM_HALF,) * 3, STD_COLOR, (0.2 * i - 0.6, PARK[0], PARK[1]), mass=0.04
            )
        scene.add_free_box("distractor", DISTRACTOR_HALF, "blue", (0.8, PARK[0], PARK[1]), mass=0.05)

    def bind(self, env) -> None:
        super().bind(env)
        m = self.model
        self.box_body = m.body("box").id
        self.item_geoms = np.array([m.geom(f"item{i}").id for i in range(MAX_ITEMS)])
        self.item_bodies = np.array([m.body(f"item{i}").id for i in range(MAX_ITEMS)])
        self._item_qpos = np.array([m.joint(f"item{i}").qposadr[0] for i in range(MAX_ITEMS)])
        self.distractor_geom = m.geom("distractor").id
        self._fingers = [m.geom(f"{arm}_finger_{s}").id for arm in ("left", "right") for s in "ab"]
        self.n_target = MIN_TARGET
        self.n_items = MIN_TARGET + 1
        self.color = STD_COLOR
        self.distractor_color: str | None = None
        self.box_xy = np.array(BOX_POS)
        self.arm_plan = ["left"] * self.n_target
        self.hidden = np.zeros(MAX_ITEMS, dtype=bool)
        self.slot_order = np.arange(MAX_ITEMS)  # item body shown in each item slot
        self.rest_steps = 0  # consecutive control steps resting with all N items in (the last stage)

    # -- episode -----------------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        v = self.variant
        self.n_target = int(rng.integers(MIN_TARGET, MAX_TARGET + 1))
        self.n_items = self.n_target + int(rng.integers(1, MAX_SPARES + 1))
        if v == "rand":
            ci, di = rng.choice(len(COLORS), size=2, replace=False)
            self.color, self.distractor_color = COLORS[int(ci)], COLORS[int(di)]
        else:
            self.color, self.distractor_color = STD_COLOR, None
        self.box_xy = np.array(BOX_POS) + rng.uniform(-BOX_JITTER[v], BOX_JITTER[v], 2)
        n_left = self.n_items // 2 + (int(rng.integers(2)) if self.n_items % 2 else 0)
        sides = [-1.0] * n_left + [1.0] * (self.n_items - n_left)
        positions = self._sample_positions(rng, sides)
        for i in range(MAX_ITEMS):
            if i < self.n_items:
                yaw = float(rng.uniform(-YAW_RANGE[v], YAW_RANGE[v]))
                self.set_free_pose(f"item{i}", (*positions[i], ITEM_HALF + 1e-4), yaw)
            else:
                self.set_free_pose(f"item{i}", (0.2 * i - 0.6, PARK[0], PARK[1]))
        if self.distractor_color is not None:
            pos = self._sample_free(rng, positions, (-0.36, 0.36), REGIONS[v][1])
            yaw = float(rng.uniform(-np.pi, np.pi))
            self.set_free_pose("distractor", (*pos, DISTRACTOR_HALF[2] + 1e-4), yaw)
        else:
            self.set_free_pose("distractor", (0.8, PARK[0], PARK[1]))
        self.arm_plan = plan_arms(self.n_target, n_left, self.n_items - n_left)
        self.instruction = INSTRUCTIONS[int(rng.integers(len(INSTRUCTIONS)))].format(n=NUMBERS[self.n_target])
        self.slot_order = rng.permutation(MAX_ITEMS)  # drawn last: the layout of a seed is as in v1
        self.rest_steps = 0
        self._apply_model()

    def _ok(self, p: np.ndarray, taken: list[np.ndarray]) -> bool:
        if rect_distance(p - self.box_xy, BOX_OUTER) < MIN_BOX_DIST:
            return False
        return all(np.linalg.norm(p - q) >= MIN_ITEM_DIST for q in taken)

    def _sample_positions(self, rng: np.random.Generator, sides: list[float]) -> list[np.ndarray]:
        (x0, x1), (y0, y1) = REGIONS[self.variant]
        for _ in range(200):
            taken: list[np.ndarray] = []
            for s in sides:
                for _ in range(100):
                    p = np.array([s * rng.uniform(x0, x1), rng.uniform(y0, y1)])
                    if self._ok(p, taken):
                        taken.append(p)
                        break
                else:
                    break
            if len(taken) == len(sides):
                return taken
        raise RuntimeError("could not place the items")  # pragma: no cover - the regions are roomy

    def _sample_free(self, rng, taken, xr, yr) -> np.ndarray:
        for _ in range(1000):
            p = np.array([rng.uniform(*xr), rng.uniform(*yr)])
            if self._ok(p, taken):
                return p
        raise RuntimeError("could not place the distractor")  # pragma: no cover

    def _apply_model(self) -> None:
        """Writes the episode into the model: box pose, colours, and alpha 0 for hidden/unused items."""
        self.model.body_pos[self.box_body][:2] = self.box_xy
        self._update_hidden()
        dc = self.distractor_color
        self.model.geom_rgba[self.distractor_geom] = (*RGBA[dc][:3], 1.0) if dc else (0, 0, 0, 0)

    def _update_hidden(self) -> None:
        """Hides items inside the box (from ``qpos``, valid also before ``mj_forward``)."""
        pos = self.data.qpos[self._item_qpos[:, None] + np.arange(3)]
        self.hidden = self._inside_geometry(pos) & (np.arange(MAX_ITEMS) < self.n_items)
        rgba = np.tile(np.array(RGBA[self.color]), (MAX_ITEMS, 1))
        rgba[self.hidden | (np.arange(MAX_ITEMS) >= self.n_items), 3] = 0.0
        self.model.geom_rgba[self.item_geoms] = rgba

    # -- predicates --------------------------------------------------------------------------------
    def _inside_geometry(self, pos: np.ndarray) -> np.ndarray:
        rel = np.abs(pos[..., :2] - self.box_xy)
        return (rel[..., 0] < BOX_INNER[0]) & (rel[..., 1] < BOX_INNER[1]) & (pos[..., 2] < WALL_TOP)

    def item_pos(self, i: int) -> np.ndarray:
        return self.data.xpos[self.item_bodies[i]].copy()

    def items_pos(self) -> np.ndarray:
        """``[n_items, 3]`` item centres."""
        return self.data.xpos[self.item_bodies[: self.n_items]].copy()

    def inside(self) -> np.ndarray:
        """``[n_items]`` bool: item centre inside the box's inner footprint and below the wall top."""
        return self._inside_geometry(self.items_pos())

    def touched(self, i: int) -> bool:
        g = int(self.item_geoms[i])
        return any(self.env.in_contact(f, g) for f in self._fingers)

    def in_box(self) -> np.ndarray:
        """``[n_items]`` bool: inside the box and no gripper touching it (what the stages count)."""
        inside = self.inside()
        return np.array([bool(inside[i]) and not self.touched(i) for i in range(self.n_items)], dtype=bool)

    def n_in_box(self) -> int:
        return int(self.in_box().sum())

    def stages(self) -> list[Stage]:
        out = []
        for k, arm in enumerate(self.arm_plan):
            out.append(
                Stage(
                    STAGE_TEXT.format(arm=arm),
                    lambda k=k: not self.failed and self.n_in_box() > k,
                    shaping=lambda a=arm: self._shaping(a),
                )
            )
        out.append(
            Stage(REST_TEXT, lambda: not self.failed and self.rest_steps >= HOME_HOLD, shaping=self._rest_gap)
        )
        return out

    def _rest_gap(self) -> float:
        """Sum of both hands' distances beyond ``HOME_TOL`` from their rest poses."""
        return float(sum(max(d - HOME_TOL, 0.0) for d in self._home_distances()))

    def _home_distances(self) -> list[float]:
        return [float(np.linalg.norm(self.env.arms[a].ee_pos(self.data) - HOME[a])) for a in ARMS]

    def resting(self, n_in_box: int | None = None) -> bool:
        """All N items in the box, no finger on an item, and both hands within ``HOME_TOL`` of rest.

        ``n_in_box``: :meth:`n_in_box` when the caller has it. The hand distances are tested first: they
        are cheap and fail on most control steps, the contact tests are not.
        """
        if max(self._home_distances()) >= HOME_TOL:
            return False
        if (self.n_in_box() if n_in_box is None else n_in_box) != self.n_target:
            return False
        return not any(self.touched(i) for i in range(self.n_items))

    def _shaping(self, arm: str) -> float:
        """Distance from the arm's hand to the nearest outside item plus that item's distance to the box."""
        pos = self.items_pos()
        out = pos[~self.inside()]
        if not len(out):
            return 0.0
        hand = self.env.arms[arm].ee_pos(self.data)
        d_hand = np.linalg.norm(out - hand, axis=1)
        k = int(np.argmin(d_hand))
        return float(d_hand[k] + np.linalg.norm(out[k, :2] - self.box_xy))

    def slots(self) -> list[Slot]:
        slots = [Slot("box", "box", None, body="box")]
        slots += [Slot(f"item{i}", "item", self.color, body=f"item{i}") for i in self.slot_order]
        if self.distractor_color is not None:
            slots.append(Slot("distractor", "block", self.distractor_color, body="distractor"))
        return slots

    def visible(self) -> np.ndarray:
        vis = np.ones(1 + MAX_ITEMS + (self.distractor_color is not None), dtype=bool)  # = len(slots())
        order = self.slot_order
        vis[1 : 1 + MAX_ITEMS] = (order < self.n_items) & ~self.hidden[order]
        return vis

    def item_slot(self, i: int) -> int:
        """Row of item ``i`` in the slot block."""
        return 1 + int(np.flatnonzero(self.slot_order == i)[0])

    def after_step(self, t: int) -> None:
        self._update_hidden()
        n_in_box = self.n_in_box()
        if (self.items_pos()[:, 2] < FALL_Z).any():
            self.fail("an item fell off the table")
        elif n_in_box > self.n_target:
            self.fail("too many items in the box")
        self.rest_steps = self.rest_steps + 1 if self.resting(n_in_box) else 0

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> dict[str, Any]:
        return {
            **super().get_state(),
            "n_target": self.n_target,
            "n_items": self.n_items,
            "color": self.color,
            "distractor_color": self.distractor_color,
            "box_xy": self.box_xy.copy(),
            "arm_plan": list(self.arm_plan),
            "slot_order": self.slot_order.copy(),
            "rest_steps": self.rest_steps,
        }

    def set_state(self, state: dict[str, Any]) -> None:
        super().set_state(state)
        self.n_target = int(state["n_target"])
        self.n_items = int(state["n_items"])
        self.color = state["color"]
        self.distractor_color = state["distractor_color"]
        self.box_xy = np.array(state["box_xy"])
        self.arm_plan = list(state["arm_plan"])
        self.slot_order = np.array(state["slot_order"])
        self.rest_steps = int(state["rest_steps"])
        self._apply_model()
