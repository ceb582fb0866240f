"""Known answers for the end-effector maths and the IK controller."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import cogwam_rl.envs as E
from cogwam_rl.envs.control import (
    POS_SCALE,
    euler_to_matrix,
    matrix_to_euler,
    rotation_error,
    wrap_angle,
)


def test_identity_euler_points_the_gripper_down():
    np.testing.assert_allclose(euler_to_matrix(0, 0, 0), np.diag([-1.0, 1.0, -1.0]))
    approach = euler_to_matrix(0.0, 0.0, 0.0)[:, 2]
    np.testing.assert_allclose(approach, [0, 0, -1])


def test_positive_pitch_tilts_fingertips_forward():
    approach = euler_to_matrix(0.0, 0.5, 0.0)[:, 2]  # arm frame: +x is away from the base
    np.testing.assert_allclose(approach, [np.sin(0.5), 0.0, -np.cos(0.5)], atol=1e-12)


@pytest.mark.parametrize("angles", [(0.3, 0.5, -0.2), (2.5, -1.1, 0.7), (-3.0, 0.0, 0.0)])
def test_euler_round_trip(angles):
    rot = euler_to_matrix(*angles)
    np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-12)
    np.testing.assert_allclose(matrix_to_euler(rot), angles, atol=1e-12)


def test_rotation_error_is_axis_times_angle():
    r = euler_to_matrix(0.0, 0.0, 0.0)
    r_des = euler_to_matrix(0.4, 0.0, 0.0)  # yaw about the vertical axis
    np.testing.assert_allclose(rotation_error(r_des, r), [0, 0, 0.4], atol=1e-12)


def test_wrap_angle():
    assert wrap_angle(np.pi + 0.1) == pytest.approx(-np.pi + 0.1)
    assert wrap_angle(-0.2) == pytest.approx(-0.2)


def test_fast_ik_matches_reference_ik():
    env = E.make("handover")
    env.reset(seed=3)
    m, d = env.model, env.data
    rng = np.random.default_rng(0)
    for _ in range(30):
        for ctrl in env.arms.values():
            pos = np.clip(ctrl.ee_pos(d) + rng.uniform(-0.05, 0.05, 3), *ctrl.workspace)
            yaw, pitch = rng.uniform(-3, 3), rng.uniform(-1.2, 1.2)
            ref = ctrl.pose_targets(m, d, pos, yaw, pitch)
            fast = ctrl.fast_targets(m, d, pos.tolist(), yaw, pitch)
            np.testing.assert_allclose(fast, ref, atol=1e-9)
        mujoco.mj_step(m, d, 20)


def test_position_action_moves_the_hand_by_its_scale():
    env = E.make("handover", home_noise=0.0)
    env.reset(seed=0)
    start = env.arms["left"].ee_pos(env.data)
    action = np.zeros(12, np.float32)
    action[1] = 1.0  # left +y at full speed
    for _ in range(10):
        env.step(action)
    for _ in range(15):
        env.step(np.where(np.arange(12) == 5, 1.0, 0.0).astype(np.float32))  # settle, gripper open
    moved = env.arms["left"].ee_pos(env.data) - start
    assert moved[1] == pytest.approx(10 * POS_SCALE, abs=0.01)
    assert abs(moved[0]) < 0.01 and abs(moved[2]) < 0.01
    yaw, pitch, roll = env.arms["left"].ee_euler(env.data)
    assert abs(yaw) < 0.03 and abs(pitch) < 0.03 and abs(roll) < 0.03  # orientation held
