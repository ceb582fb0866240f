"""The ``drawer`` task and its expert: env contract, snapshots, texts, stability, and expert success
from reset, from perturbed states and of a random policy (the 100-seed tables are ``slow`` tests).

The task is not registered in the suite yet, so these tests build ``CogWAMEnv(Drawer(v))`` directly and
run their own loops, with the perturbations of ``envs/expert_eval.py``.
"""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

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


def run_expert(env: CogWAMEnv, seed: int, perturb: str = "none") -> dict:
    """One expert episode from ``seed``, optionally from a perturbed state (as ``expert_eval``):
    ``random`` = 20-60 random steps, then a fresh expert; ``mid_stage`` = the expert runs until a random
    stage has been active 2-8 steps, 5 random steps follow, then a fresh expert finishes."""
    rng = np.random.default_rng([seed, 7])
    obs, info = env.reset(seed=seed)
    done = False
    texts = {info["instruction"], *info["stage_texts"]}

    def step(action):
        nonlocal obs, info, done
        obs, _, term, trunc, info = env.step(action)
        done = term or trunc

    if perturb == "random":
        for _ in range(int(rng.integers(20, 61))):
            if done:
                break
            step(_random_action(rng))
    elif perturb == "mid_stage":
        first = DrawerExpert(env)
        stage, hold, active_for = int(rng.integers(info["num_stages"])), int(rng.integers(2, 9)), 0
        while not done and active_for < hold:
            step(first.act(obs, info))
            active_for = active_for + 1 if info["stage_index"] == stage else 0
            if info["stage_index"] > stage:
                break
        for _ in range(5):
            if done:
                break
            step(_random_action(rng))
    expert = DrawerExpert(env)
    while not done:
        step(expert.act(obs, info))
    return {**info, "texts": texts}


def run_random(env: CogWAMEnv, seed: int) -> dict:
    rng = np.random.default_rng([seed, 11])
    _, info = env.reset(seed=seed)
    done = False
    while not done:
        _, _, term, trunc, info = env.step(_random_action(rng))
        done = term or trunc
    return info


def _stage_steps(results: list[dict]) -> list[float]:
    rows = [np.diff([0, *r["stage_done_step"]]) for r in results if r["success"]]
    return [float(np.median([row[k] for row in rows])) for k in range(len(rows[0]))] if rows else []


# -- fast tests ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("variant", VARIANTS)
def test_expert_completes_every_stage(variant):
    env = _env(variant)
    for seed in (0, 1, 2):
        info = run_expert(env, seed)
        assert info["success"], (seed, info["stage_done_step"], info["failure_reason"])
        steps = list(info["stage_done_step"])
        assert all(s > 0 for s in steps) and steps == sorted(steps)
        assert info["t"] <= Drawer.max_steps


@pytest.mark.parametrize("variant", VARIANTS)
@pytest.mark.parametrize("perturb", ["random", "mid_stage"])
def test_fresh_expert_takes_over_from_a_perturbed_state(variant, perturb):
    env = _env(variant)
    results = [run_expert(env, seed, perturb) for seed in (3, 4)]
    assert all(r["success"] for r in results), [(r["stage_done_step"], r["failure_reason"]) for r in results]


@pytest.mark.parametrize("variant", VARIANTS)
def test_random_policy_does_not_succeed(variant):
    env = _env(variant)
    for seed in (0, 1):
        info = run_random(env, seed)
        assert not info["success"] and not info["unstable"]


@pytest.mark.parametrize("variant", VARIANTS)
def test_env_checkers(variant):
    env = CogWAMEnv(Drawer(variant))
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test
        check_env(env, skip_render_check=True)
        sb3_check_env(env, warn=True)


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
@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_expert_success_from_reset_100_seeds(variant):
    env = _env(variant)
    results = [run_expert(env, seed) for seed in range(100)]
    rate = np.mean([r["success"] for r in results])
    print(f"drawer/{variant} from reset: {rate:.2%}, median steps per stage {_stage_steps(results)}")
    assert rate >= 0.95


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_expert_success_from_perturbed_states(variant):
    env = _env(variant)
    rand = [run_expert(env, seed, "random")["success"] for seed in range(50)]
    mid = [run_expert(env, seed, "mid_stage")["success"] for seed in range(50)]
    print(f"drawer/{variant} random start: {np.mean(rand):.0%}, mid stage: {np.mean(mid):.0%}")
    assert np.mean(rand + mid) >= 0.8


@pytest.mark.slow
@pytest.mark.parametrize("variant", VARIANTS)
def test_random_policy_fails_on_20_seeds(variant):
    env = _env(variant)
    assert not any(run_random(env, seed)["success"] for seed in range(20))
