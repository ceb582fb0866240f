"""The ``drawer`` task: snapshots, texts, slots, stability and the drawer's own physics.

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
from cogwam_rl.envs.experts.drawer import DrawerExpert
from cogwam_rl.envs.tasks.drawer import TRAVEL, Drawer

VARIANTS = ("std", "rand")
_ENVS: dict[str, CogWAMEnv] = {}


def _env(variant: str) -> CogWAMEnv:
    """One env per variant, shared by the tests (building one compiles the model)."""
    if variant not in _ENVS:
        _ENVS[variant] = CogWAMEnv(Drawer(variant))
    return _ENVS[variant]


def _random_action(rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, 12).astype(np.float32)


# -- fast tests ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("variant", VARIANTS)
def test_snapshot_restores_the_future_exactly(variant):
    env = _env(variant)
    obs, info = env.reset(seed=2)
    expert = DrawerExpert(env)
    for _ in range(60):  # mid-task: the drawer is open, the block on its way
        obs, _, _, _, info = env.step(expert.act(obs, info))
    assert info["stage_index"] >= 1
    snap = env.get_state()
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-0.5, 0.5, 12).astype(np.float32) for _ in range(20)]
    first = [env.step(a) for a in actions]
    env.reset(seed=99)  # a different episode (other colours, cabinet offset, distractors) in between
    env.set_state(snap)
    second = [env.step(a) for a in actions]
    for (o1, r1, *_, i1), (o2, r2, *_, i2) in zip(first, second, strict=True):
        np.testing.assert_array_equal(o1["state"], o2["state"])
        assert r1 == r2 and i1["subtask"] == i2["subtask"] and i1["instruction"] == i2["instruction"]
        np.testing.assert_array_equal(i1["stage_done_step"], i2["stage_done_step"])


@pytest.mark.parametrize("variant", VARIANTS)
def test_texts_slots_and_stages(variant):
    env = _env(variant)
    vocab = set(Drawer.all_texts(variant))
    seen_colors = set()
    for seed in range(12):
        obs, info = env.reset(seed=seed)
        assert info["instruction"] in vocab and set(info["stage_texts"]) <= vocab
        assert info["num_stages"] <= layout.MAX_STAGES
        slots = env.task.slots()
        assert len(slots) <= layout.NUM_SLOTS
        assert [s.obj_type for s in slots[:3]] == ["drawer", "handle", "block"]
        parts = layout.split_state(obs["state"])
        n = len(slots)
        assert parts["slot_mask"][:n].all() and not parts["slot_mask"][n:].any()
        seen_colors.add(env.task.color)
        if variant == "rand":
            assert 1 <= len(env.task.distractor_colors) <= 2
            assert env.task.color not in env.task.distractor_colors
        else:
            assert n == 3 and env.task.opening() == 0.0
    assert len(seen_colors) >= 3
    for text in vocab:
        assert re.fullmatch(r"[a-z ,:]+", text), text  # plain words for the word-level tokenizer


@pytest.mark.parametrize("variant", VARIANTS)
def test_no_instability_under_random_actions(variant):
    env = _env(variant)
    for seed in (5, 6):
        rng = np.random.default_rng(seed)
        obs, _ = env.reset(seed=seed)
        for _ in range(150):
            obs, _, term, trunc, info = env.step(_random_action(rng))
            assert not info["unstable"] and np.isfinite(obs["state"]).all()
            assert -1e-3 <= env.task.opening() * TRAVEL <= TRAVEL + 1e-3  # the slide respects its range
            if term or trunc:
                break


def test_drawer_stays_where_it_is_left():
    env = _env("std")
    env.reset(seed=0)
    env.data.qpos[env.task._drawer_qpos] = 0.5 * TRAVEL
    for _ in range(25):
        env.step(np.zeros(12, np.float32))
    assert abs(env.task.opening() - 0.5) < 0.01


# -- slow tests: the success tables ----------------------------------------------------------------
