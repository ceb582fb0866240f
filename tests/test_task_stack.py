"""The ``stack`` task: predicates on built towers, failures, snapshots, texts, and the expert's repairs.

Expert success from reset and perturbed states, a random policy, and the env checkers are the
suite-wide tests (``test_experts.py``, ``test_checkers.py``, the slow 100-seed table in
``test_experts.py``); this file holds what is particular to the task.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from cogwam_rl.envs import layout
from cogwam_rl.envs.base import CogWAMEnv
from cogwam_rl.envs.experts.stack import StackExpert
from cogwam_rl.envs.tasks.stack import HALF, Stack

VARIANTS = Stack.variants


def _env(variant: str = "std", **kwargs) -> CogWAMEnv:
    return CogWAMEnv(Stack(variant), **kwargs)


def _random_action(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, 12).astype(np.float32)


def _teleport(env: CogWAMEnv, key: str, pos, yaw: float = 0.0) -> None:
    task = env.task
    task.set_free_pose(f"stack_block{task.body_of[key]}", pos, yaw)
    mujoco.mj_forward(env.model, env.data)


# -- fast tests ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("variant", VARIANTS)
def test_snapshot_restores_the_future_exactly(variant):
    env = _env(variant)
    obs, info = env.reset(seed=5)
    expert = StackExpert(env)
    for _ in range(30):  # mid-way through the first pick
        obs, *_ = env.step(expert.act(obs, info))
    snap = env.get_state()
    rng = np.random.default_rng(0)
    actions = [_random_action(rng) if k % 3 == 0 else expert.act() for k in range(40)]
    first = [env.step(a) for a in actions]
    env.reset(seed=99)  # a different episode (colours, roles, slots) in between
    env.set_state(snap)
    second = [env.step(a) for a in actions]
    for (o1, r1, te1, tr1, i1), (o2, r2, te2, tr2, i2) in zip(first, second, strict=True):
        assert np.array_equal(o1["state"], o2["state"])
        assert (r1, te1, tr1) == (r2, te2, tr2)
        assert i1["instruction"] == i2["instruction"] and i1["stage_texts"] == i2["stage_texts"]
        assert np.array_equal(i1["stage_done_step"], i2["stage_done_step"])


@pytest.mark.parametrize("variant", VARIANTS)
def test_texts_slots_and_stages(variant):
    env = _env(variant)
    texts = set(Stack.all_texts(variant))
    assert len(texts) == len(Stack.all_texts(variant))
    instructions, n_distractors = set(), set()
    for seed in range(40):
        _, info = env.reset(seed=seed)
        task = env.task
        assert info["instruction"] in texts and set(info["stage_texts"]) <= texts
        instructions.add(info["instruction"])
        assert len(task.slots()) <= layout.NUM_SLOTS and info["num_stages"] <= 8
        assert info["num_stages"] == 4
        n_distractors.add(len(task.distractors))
        colors = [s.color for s in task.slots()]
        assert len(set(colors)) == len(colors) == 3 + len(task.distractors)
        assert all(s.obj_type == "block" for s in task.slots()) and task.visible().all()
        assert abs(task.pos("base")[0]) <= 0.05
        assert {task.arm_of["mid"], task.arm_of["top"]} == {"left", "right"}
        for key in ("mid", "top"):
            side = "left" if task.pos(key)[0] < 0 else "right"
            assert task.arm_of[key] == side
            assert info["stage_texts"][0 if key == "mid" else 2].startswith(f"{side} arm: pick up")
        words = " ".join([info["instruction"], *info["stage_texts"]]).replace(",", " ").replace(":", " ")
        assert all(w.isalpha() for w in words.split())
        state = env._state_vector()
        mask = layout.split_state(state)["slot_mask"]
        assert mask.sum() == len(task.slots())
    assert len(instructions) > 10
    assert n_distractors == ({0} if variant == "std" else {1, 2})


def test_predicates_on_a_built_tower():
    env = _env("std")
    env.reset(seed=0)
    task = env.task
    base = task.pos("base")
    assert not task.tower()
    _teleport(env, "mid", (base[0], base[1], 3 * HALF + 1e-4))
    _teleport(env, "top", (base[0] + 0.005, base[1], 5 * HALF + 2e-4))
    assert task.placed("mid", "base") and task.rests_on("top", "mid") and task.tower()
    _teleport(env, "top", (base[0] + 0.025, base[1], 5 * HALF + 2e-4))
    assert not task.rests_on("top", "mid") and not task.tower()


def test_a_block_off_the_table_fails_the_episode():
    env = _env("std")
    env.reset(seed=0)
    _teleport(env, "top", (0.0, 0.0, -0.2))
    _, _, terminated, _, info = env.step(np.zeros(12, np.float32))
    assert terminated and info["failed"] and "fell off the table" in info["failure_reason"]


def test_a_distractor_on_the_stack_fails_the_episode():
    env = _env("rand")
    env.reset(seed=0)
    base = env.task.pos("base")
    _teleport(env, env.task.distractors[0], (base[0], base[1], 3 * HALF + 1e-4))
    _, _, terminated, _, info = env.step(np.zeros(12, np.float32))
    assert terminated and "was put on the stack" in info["failure_reason"]


def test_expert_uses_the_other_arm_for_a_block_out_of_reach():
    env = _env("std")
    env.reset(seed=1)
    task = env.task
    arm = task.arm_of["mid"]
    far = 0.3 if arm == "left" else -0.3  # deep on the other arm's side
    y = -0.15 if task.pos("top")[1] > 0 else 0.15
    _teleport(env, "mid", (far, y, HALF + 1e-4), 0.3)
    expert = StackExpert(env)
    assert expert._assign(*expert._need()).arm != arm  # the other arm brings it within reach
    done, info = False, {}
    while not done:
        _, _, term, trunc, info = env.step(expert.act())
        done = term or trunc
    assert info["success"], info["stage_done_step"]


def test_expert_rebuilds_a_knocked_tower():
    env = _env("std")
    obs, info = env.reset(seed=2)
    expert, knocked, done = StackExpert(env), False, False
    while not done:
        obs, _, term, trunc, info = env.step(expert.act(obs, info))
        done = term or trunc
        if info["stage_index"] == 2 and not knocked:  # middle block placed: knock it off the base
            knocked = True
            mid = env.task.pos("mid")
            _teleport(env, "mid", (mid[0], mid[1] + 0.12, HALF + 1e-4), 0.5)
    assert knocked and info["success"], info["stage_done_step"]


@pytest.mark.parametrize("case", ["wrong block on the base", "base pushed away", "upside-down tower"])
def test_expert_clears_and_repairs_the_tower(case):
    env = _env("std")
    env.reset(seed=1)
    task = env.task
    base = task.pos("base")
    if case == "wrong block on the base":
        _teleport(env, "top", (base[0], base[1], 3 * HALF + 1e-4), 0.2)
    elif case == "base pushed away":
        side = 1.0 if task.arm_of["mid"] == "left" else -1.0  # onto the top block's side
        _teleport(env, "base", (side * 0.15, -0.2, HALF + 1e-4), 0.4)
    else:
        _teleport(env, "base", (base[0], base[1], 3 * HALF + 1e-4), 0.2)
        _teleport(env, "mid", (base[0], base[1], HALF + 1e-4))
    expert, done, info = StackExpert(env), False, {}
    while not done:
        _, _, term, trunc, info = env.step(expert.act())
        done = term or trunc
    assert info["success"], (case, info["stage_done_step"])


# -- slow: the measured success tables ---------------------------------------------------------------
