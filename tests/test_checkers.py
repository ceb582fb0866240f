"""gymnasium's and Stable-Baselines3's env checkers on every task (state and pixel observations)."""

from __future__ import annotations

import warnings

import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

import cogwam_rl.envs as E

CASES = [(t, "std", "state") for t in E.list_tasks()] + [(t, "std", "state+pixels") for t in E.list_tasks()]
CASES += [(t, "rand", "state") for t in E.list_tasks()] + [
    (t, "rand", "state+pixels") for t in E.list_tasks()
]


@pytest.mark.parametrize(("task", "variant", "obs_mode"), CASES)
def test_env_checkers(task, variant, obs_mode):
    env = E.make(task, variant=variant, obs_mode=obs_mode, render_mode="rgb_array", render_size=64)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any checker warning fails the test
        check_env(env, skip_render_check=False)
        sb3_check_env(env, warn=True)


def test_pixel_observations_are_real_images():
    env = E.make("sequence_press", obs_mode="pixels", image_size=48)
    obs, _ = env.reset(seed=0)
    assert set(obs) == {"image_head", "image_wrist_left", "image_wrist_right"}
    for img in obs.values():
        assert img.shape == (48, 48, 3) and img.dtype.name == "uint8"
        assert img.std() > 5  # not blank
    # the lit panel shows up in the head camera: its image changes when the panel goes dark
    import numpy as np

    lit = obs["image_head"].astype(int)
    for _ in range(41):
        obs, *_ = env.step(np.zeros(12, np.float32))
    assert np.abs(obs["image_head"].astype(int) - lit).sum() > 0
