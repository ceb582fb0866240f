"""``fill_box``: items inside the box are hidden (state and images), failures, the last stage (rest after
the N-th item), arm plan, snapshots.

Expert success from reset and perturbed states, a random policy, and the env checkers are the
suite-wide tests (``test_experts.py``, ``test_checkers.py``, the slow 100-seed table in
``test_experts.py``); this file holds what is particular to the task.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from cogwam_rl.envs import layout
from cogwam_rl.envs.base import CogWAMEnv
from cogwam_rl.envs.experts.fill_box import FillBoxExpert
from cogwam_rl.envs.tasks.fill_box import (
    BOX_INNER,
    HOME_HOLD,
    HOME_TOL,
    ITEM_HALF,
    MAX_ITEMS,
    MAX_TARGET,
    REST_TEXT,
    STAGE_TEXT,
    FillBox,
    plan_arms,
)

VARIANTS = FillBox.variants
ITEM_TYPE = layout.OBJECT_TYPES.index("item")


def make_env(variant: str = "std", **kwargs) -> CogWAMEnv:
    return CogWAMEnv(FillBox(variant), **kwargs)


# -- expert --------------------------------------------------------------------------------------------


def test_expert_uses_the_arms_of_the_stage_texts():
    env = make_env("std")
    obs, info = env.reset(seed=0)
    expert, used, done = FillBoxExpert(env), [], False
    while not done:
        obs, _, term, trunc, info = env.step(expert.act(obs, info))
        done = term or trunc
        for arm in ("left", "right"):
            held = expert._holding(arm)
            if held and (not used or used[-1] != (arm, held[0])):
                used.append((arm, held[0]))
    assert info["success"]
    assert [STAGE_TEXT.format(arm=arm) for arm, _ in used] + [REST_TEXT] == info["stage_texts"]


# -- env contract ----------------------------------------------------------------------------------


@pytest.mark.parametrize("variant", VARIANTS)
def test_texts_slots_and_stages(variant):
    env = make_env(variant)
    texts = set(FillBox.all_texts(variant))
    word = re.compile(r"^[a-z]+(:)?$")
    for text in texts:
        assert all(word.match(w) for w in text.split()), text
    counts, orders = set(), set()
    for seed in range(40):
        _, info = env.reset(seed=seed)
        task = env.task
        assert info["instruction"] in texts
        assert set(info["stage_texts"]) <= texts
        assert len(task.slots()) <= layout.NUM_SLOTS
        assert len(info["stage_texts"]) <= min(layout.MAX_STAGES, 8)
        assert 2 <= task.n_target <= MAX_TARGET and 1 <= task.n_items - task.n_target <= 3
        xs = task.items_pos()[:, 0]
        assert (xs < 0).any() and (xs > 0).any()  # items on both sides
        assert not task.inside().any()
        counts.add(task.n_target)
        # the slot block shows every item, all of one type and colour; unused items look like items in
        # the box (mask 1, nothing else), so the slots do not count the items
        slots = layout.split_state(env._state_vector())
        rows = [task.item_slot(i) for i in range(task.n_items)]
        assert (slots["slot_type"][rows, ITEM_TYPE] == 1).all()
        assert (slots["slot_color"][rows] == slots["slot_color"][rows[0]]).all()
        items = slice(1, 1 + MAX_ITEMS)
        assert slots["slot_mask"][items].all() and slots["slot_visible"][items].sum() == task.n_items
        unused = [task.item_slot(i) for i in range(task.n_items, MAX_ITEMS)]
        assert not slots["slot_visible"][unused].any() and not slots["slot_type"][unused].any()
        orders.add(tuple(task.slot_order))
        if variant == "rand":
            assert task.distractor_color not in (None, task.color)
    assert counts == {2, 3, 4}
    assert len(orders) > 30  # the slot order changes per episode


def test_plan_alternates_arms():
    assert plan_arms(4, 2, 2) == ["left", "right", "left", "right"]
    assert plan_arms(3, 1, 3) == ["right", "left", "right"]
    assert plan_arms(4, 3, 1) == ["left", "right", "left", "left"]
    with pytest.raises(ValueError):
        plan_arms(3, 1, 1)


def _teleport_into_box(env: CogWAMEnv, i: int, dxy=(0.0, 0.04)) -> None:
    task = env.task
    pos = (task.box_xy[0] + dxy[0], task.box_xy[1] + dxy[1], ITEM_HALF + 1e-4)
    task.set_free_pose(f"item{i}", pos)


def test_items_inside_the_box_are_hidden_in_state_and_images():
    env = make_env("std", obs_mode="state+pixels", image_size=64)
    env.reset(seed=0)
    task = env.task
    zero = np.zeros(12, np.float32)
    obs, *_ = env.step(zero)
    row0, row1 = task.item_slot(0), task.item_slot(1)
    assert layout.split_state(obs["state"])["slot_visible"][row0].item() == 1.0
    _teleport_into_box(env, 0, (0.0, BOX_INNER[1] - 0.03))  # back of the box: in the head camera's view
    obs, *_ = env.step(zero)
    assert task.hidden[0] and not task.hidden[1 : task.n_items].any()
    slots = layout.split_state(obs["state"])
    assert slots["slot_mask"][row0] == 1.0 and slots["slot_visible"][row0] == 0.0
    assert not slots["slot_pos"][row0].any() and not slots["slot_type"][row0].any()
    assert slots["slot_visible"][row1] == 1.0
    assert task.n_items < MAX_ITEMS
    unused = task.item_slot(MAX_ITEMS - 1)  # not an item of this episode: looks the same as item 0 now
    assert all((v[row0] == v[unused]).all() for k, v in slots.items() if k.startswith("slot_"))
    assert env.model.geom_rgba[task.item_geoms[0], 3] == 0.0
    hidden_img = env.render_cameras()["head"].astype(int)
    env.model.geom_rgba[task.item_geoms[0], 3] = 1.0  # what the camera would show without hiding
    shown_img = env.render_cameras()["head"].astype(int)
    assert np.abs(shown_img - hidden_img).sum() > 0
    # taken out again, the item shows up again
    task.set_free_pose("item0", (-0.3, -0.2, ITEM_HALF + 1e-4))
    obs, *_ = env.step(zero)
    assert not task.hidden[0] and env.model.geom_rgba[task.item_geoms[0], 3] == 1.0
    assert layout.split_state(obs["state"])["slot_visible"][row0] == 1.0


def test_too_many_items_fail_and_a_fallen_item_fails():
    env = make_env("std")
    _, info = env.reset(seed=1)
    task = env.task
    for i in range(task.n_target + 1):
        _teleport_into_box(env, i, OFFSETS[i])
    _, _, term, _, info = env.step(np.zeros(12, np.float32))
    assert term and info["failed"] and info["failure_reason"] == "too many items in the box"
    assert not info["success"]
    env.reset(seed=1)
    env.task.set_free_pose("item0", (0.0, -0.6, 0.2))  # beyond the table's front edge
    done = False
    while not done:
        _, _, term, trunc, info = env.step(np.zeros(12, np.float32))
        done = term or trunc
    assert info["failed"] and info["failure_reason"] == "an item fell off the table"


OFFSETS = [(-0.05, -0.04), (-0.05, 0.04), (0.05, -0.04), (0.05, 0.04), (0.0, 0.0)]


def _rest(env: CogWAMEnv, steps: int) -> dict:
    """``steps`` control steps with zero actions (the hands stay where they are, at rest after reset)."""
    info = {}
    for _ in range(steps):
        _, _, term, _, info = env.step(np.zeros(12, np.float32))
        assert not term or info["success"]
    return info


def test_the_last_stage_needs_all_items_in_and_the_hands_at_rest_for_the_hold():
    env = make_env("std")
    _, info = env.reset(seed=1)
    task = env.task
    n = task.n_target
    assert info["stage_texts"][-1] == REST_TEXT and len(info["stage_texts"]) == n + 1
    # one item short: the hands rest for long, the last stage never completes
    for i in range(n - 1):
        _teleport_into_box(env, i, OFFSETS[i])
    info = _rest(env, 3 * HOME_HOLD)
    assert info["stage_index"] == n - 1 and not info["success"] and task.rest_steps == 0
    # a hand away from rest: the N-th item in, the last stage waits for the hand
    expert = FillBoxExpert(env)

    def drive(target: str) -> dict:
        left = (
            expert.move("left", (-0.25, -0.15, 0.12), grip=1.0) if target == "away" else expert.home("left")
        )
        return env.step(np.concatenate([left, np.zeros(6)]).astype(np.float32))[-1]

    for _ in range(40):
        info = drive("away")
    assert task._home_distances()[0] > HOME_TOL
    _teleport_into_box(env, n - 1, OFFSETS[n - 1])
    for _ in range(3 * HOME_HOLD):
        info = drive("away")
    assert info["stage_index"] == n and not info["success"] and task.rest_steps == 0
    # back at rest, the stage completes once the hand has rested for HOME_HOLD steps
    at_rest = None
    for t in range(100):
        info = drive("home")
        if at_rest is None and max(task._home_distances()) < HOME_TOL:
            at_rest = t
        if info["success"]:
            break
    assert info["success"] and at_rest is not None and t - at_rest == HOME_HOLD - 1


def test_resting_after_the_last_item_succeeds_at_the_hold():
    env = make_env("std")
    env.reset(seed=2)
    task = env.task
    for i in range(task.n_target):
        _teleport_into_box(env, i, OFFSETS[i])
    info = _rest(env, HOME_HOLD)
    assert info["success"] and info["stage_index"] == task.n_target + 1
    assert env.tracker.done_step[-1] - env.tracker.done_step[-2] == HOME_HOLD - 1


def test_snapshot_restores_the_future_exactly():
    env = make_env("rand")
    obs, info = env.reset(seed=5)
    expert = FillBoxExpert(env)
    while info["stage_index"] < 1:  # one item is in the box (hidden) when the snapshot is taken
        obs, _, _, _, info = env.step(expert.act(obs, info))
    for _ in range(5):
        obs, _, _, _, info = env.step(expert.act(obs, info))
    snap = env.get_state()
    rgba = env.model.geom_rgba.copy()
    body_pos = env.model.body_pos.copy()
    actions, future, done = [], [], False
    while not done:
        a = expert.act(obs, info)
        obs, r, term, trunc, info = env.step(a)
        actions.append(a)
        future.append((obs["state"].copy(), r, info["stage_index"]))
        done = term or trunc
    assert info["success"]
    env.reset(seed=99)  # another episode in between: colours, box pose and hidden items change
    env.set_state(snap)
    assert np.array_equal(env.model.geom_rgba, rgba) and np.array_equal(env.model.body_pos, body_pos)
    for a, (state, r, k) in zip(actions, future, strict=True):
        obs, r2, _, _, info = env.step(a)
        assert np.array_equal(obs["state"], state) and r2 == r and info["stage_index"] == k


# -- the 100-seed measurements ---------------------------------------------------------------------
