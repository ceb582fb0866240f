"""The env API contract on the real tasks: spaces, info, errors, determinism, snapshots, stability."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import cogwam_rl.envs as E
from cogwam_rl.envs import layout
from cogwam_rl.envs.tasks.sequence_press import FEEDBACK_STEPS, OBSERVE_STEP, SHOW_STEPS

TASKS = E.list_tasks()
INFO_KEYS = {
    "stage_index",
    "num_stages",
    "stages_done",
    "stage_done_step",
    "subtask",
    "completed",
    "instruction",
    "success",
    "ssr",
    "score",
    "unstable",
}


def _expert_rollout(env, seed, steps=None):
    obs, info = env.reset(seed=seed)
    expert = E.make_expert(env)
    trace = [(obs, 0.0, info)]
    done, t = False, 0
    while not done and (steps is None or t < steps):
        obs, r, term, trunc, info = env.step(expert.act(obs, info))
        trace.append((obs, r, info))
        done, t = term or trunc, t + 1
    return trace


def test_list_tasks_and_gym_registration():
    assert TASKS[:2] == ["sequence_press", "handover"] and "fill_box" in TASKS
    for task in TASKS:
        env = gym.make(E.gym_id(task))
        obs, info = env.reset(seed=0)
        assert env.unwrapped.task.name == task and obs["state"].shape == (layout.STATE_DIM,)
    assert E.gym_id("sequence_press") == "cogwam/SequencePress-v0"


def test_unknown_task_and_variant_list_the_valid_names():
    with pytest.raises(ValueError, match="sequence_press, handover"):
        E.make("nope")
    with pytest.raises(ValueError, match="valid variants: std"):
        E.make("handover", variant="hard")
    with pytest.raises(ValueError, match="obs_mode"):
        E.make("handover", obs_mode="rgb")
    with pytest.raises(ValueError, match="reward_mode"):
        E.make("handover", reward_mode="shaped")


@pytest.mark.parametrize("task", TASKS)
def test_info_after_reset_and_step(task):
    env = E.make(task)
    _, info = env.reset(seed=1)
    assert set(info) >= INFO_KEYS
    assert info["stage_index"] == 0 and not info["stages_done"].any()
    assert (info["stage_done_step"] == -1).all() and info["subtask"] == info["stage_texts"][0]
    _, _, _, _, info = env.step(np.zeros(12, np.float32))
    assert set(info) >= INFO_KEYS and info["num_stages"] == len(info["stages_done"])
    assert env.unwrapped.model is not None and env.unwrapped.n_substeps == 20


def test_bad_actions_are_rejected_with_names():
    env = E.make("handover")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        env.step(np.zeros(11, np.float32))
    with pytest.raises(ValueError, match="floating-point"):
        env.step(np.zeros(12, np.int64))
    bad = np.zeros(12, np.float32)
    bad[3], bad[11] = np.nan, np.inf
    with pytest.raises(ValueError, match=r"3 \(left.dyaw\), 11 \(right.gripper\)"):
        env.step(bad)


def test_step_before_reset_is_an_error():
    env = E.make("handover")
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(12, np.float32))


@pytest.mark.parametrize("task", TASKS)
def test_same_seed_and_actions_give_identical_observations_and_info(task):
    def run():
        env = E.make(task)
        obs, info = env.reset(seed=7)
        rng = np.random.default_rng(3)
        out = [obs["state"]]
        for _ in range(30):
            obs, r, *_, info = env.step(rng.uniform(-1, 1, 12).astype(np.float32))
            out.append(obs["state"])
        return np.stack(out), info

    (a, ia), (b, ib) = run(), run()
    np.testing.assert_array_equal(a, b)
    assert ia["instruction"] == ib["instruction"] and ia["stage_texts"] == ib["stage_texts"]


@pytest.mark.parametrize("task", TASKS)
def test_snapshot_restores_the_future_exactly(task):
    env = E.make(task)
    trace = _expert_rollout(env, seed=2, steps=45)  # mid-task (sequence_press: panel just went dark)
    snap = env.get_state()
    rng = np.random.default_rng(0)
    actions = [rng.uniform(-0.5, 0.5, 12).astype(np.float32) for _ in range(20)]
    first = [env.step(a) for a in actions]
    env.reset(seed=99)  # a different episode in between
    env.set_state(snap)
    second = [env.step(a) for a in actions]
    for (o1, r1, *_, i1), (o2, r2, *_, i2) in zip(first, second, strict=True):
        np.testing.assert_array_equal(o1["state"], o2["state"])
        assert r1 == r2
        np.testing.assert_array_equal(i1["stage_done_step"], i2["stage_done_step"])
        assert i1["subtask"] == i2["subtask"]
    assert trace[-1][2]["stage_index"] >= 1


def test_snapshot_type_is_checked():
    env = E.make("handover")
    env.reset(seed=0)
    with pytest.raises(TypeError, match="EnvSnapshot"):
        env.set_state({"physics": None})


def test_instability_truncates_with_flag():
    env = E.make("handover")
    env.reset(seed=0)
    env.data.qvel[:] = 1e9  # a diverging solver, forced
    obs, _, term, trunc, info = env.step(np.zeros(12, np.float32))
    assert trunc and not term and info["unstable"]
    assert np.isfinite(obs["state"]).all() and env.observation_space.contains(obs)


@pytest.mark.parametrize("mode", ["sparse", "stage", "dense"])
def test_reward_modes_on_an_expert_episode(mode):
    env = E.make("handover", reward_mode=mode)
    trace = _expert_rollout(env, seed=0)
    rewards = np.array([r for _, r, _ in trace[1:]])
    assert trace[-1][2]["success"]
    n = trace[-1][2]["num_stages"]
    if mode == "sparse":
        assert rewards.sum() == 1.0 and rewards[-1] == 1.0
    elif mode == "stage":
        assert rewards.sum() == n + 1  # +1 per stage, +1 on success
    else:
        shaping = rewards - np.round(rewards)
        assert rewards.sum() > n + 1 and (np.abs(shaping) <= 0.02 + 1e-9).all()


def test_sequence_press_panel_goes_dark_and_hides_the_order():
    env = E.make("sequence_press")
    trace = _expert_rollout(env, seed=4, steps=SHOW_STEPS + 2)
    parts = lambda obs: layout.split_state(obs["state"])  # noqa: E731
    lit, dark = parts(trace[OBSERVE_STEP][0]), parts(trace[-1][0])
    order = env.task.order
    lamp_rows = slice(4, 8)
    assert lit["slot_visible"][lamp_rows][: len(order)].all()
    colors = [layout.COLORS[int(np.argmax(c))] for c in lit["slot_color"][lamp_rows][: len(order)]]
    assert colors == order
    assert not dark["slot_visible"][lamp_rows].any() and not dark["slot_color"][lamp_rows].any()
    assert dark["slot_mask"][lamp_rows].all()  # the slots stay, their content is hidden
    assert trace[OBSERVE_STEP][2]["stage_done_step"][0] == OBSERVE_STEP


def test_sequence_press_press_lights_its_lamp_for_one_interval():
    """A correct press shows on the panel (the transition is observable), then the lamp goes dark."""
    env = E.make("sequence_press")
    trace = _expert_rollout(env, seed=4)
    order = env.task.order
    first = next(t for t, (_, _, info) in enumerate(trace) if info["stage_done_step"][1] >= 0)
    lamps = lambda t: layout.split_state(trace[t][0]["state"])  # noqa: E731
    before, on, off = lamps(first - 1), lamps(first), lamps(first + FEEDBACK_STEPS)
    assert first > SHOW_STEPS and not before["slot_visible"][4:8].any()
    assert on["slot_visible"][4:8].tolist() == [True, False, False, False]
    assert layout.COLORS[int(np.argmax(on["slot_color"][4]))] == order[0]
    assert lamps(first + FEEDBACK_STEPS - 1)["slot_visible"][4]
    assert not off["slot_visible"][4] and not off["slot_color"][4].any()  # history is hidden again
    # snapshots carry the feedback: restoring mid-feedback shows the same lamps
    env.reset(seed=4)
    expert = E.make_expert(env)
    obs, info = env.reset(seed=4)
    for _ in range(first + 2):
        obs, _, _, _, info = env.step(expert.act(obs, info))
    snap = env.get_state()
    env.reset(seed=9)
    env.set_state(snap)
    assert env.task.feedback()[0] and env.task.visible()[4]


def test_sequence_press_buttons_are_locked_while_lit_and_out_of_order_press_fails():
    env = E.make("sequence_press")
    env.reset(seed=5)
    task = env.task
    assert task.lit and env.model.jnt_range[task._button_joints][:, 0].max() > -1e-3
    wrong = next(c for c in ("red", "green", "blue", "yellow") if c != task.order[0])
    for _ in range(SHOW_STEPS):
        env.step(np.zeros(12, np.float32))
    assert not task.lit and env.model.jnt_range[task._button_joints][:, 0].max() < -0.01
    cap = env.model.body(task.button_body(wrong)).id
    env.data.xfrc_applied[cap, 2] = -5.0  # something pushes the wrong button down
    for _ in range(3):
        _, _, term, trunc, info = env.step(np.zeros(12, np.float32))
        if term:
            break
    assert term and not info["success"] and info["failed"] and wrong in info["failure_reason"]
