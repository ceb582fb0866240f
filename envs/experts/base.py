"""Scripted experts: per-stage waypoint planners on the privileged sim state.

An expert reads the current sim state (object poses, contacts, the task's hidden episode parameters)
every step and decides from it what each arm does, so it can take over from any state a policy leaves
the env in (later issues relabel on-policy states this way). The only memory it keeps is per-arm
motion phase with hysteresis (descending, closing), which ``reset()`` clears and which it re-derives
from the state when missing. Actions go through the same normalised interface a policy uses.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..base import HOME, CogWAMEnv
from ..control import ACTION_DIM, ACTION_PER_ARM, POS_SCALE, ROT_SCALE, wrap_angle
from ..layout import ARMS
from ..scene import FINGER_RANGE

GRIP_OPEN, GRIP_CLOSED = 1.0, -1.0
SAFE_Z = 0.16
GIVE_UP_STEPS = 14  # closing this long without a grasp: open and retry


class Expert:
    """Base expert with motion primitives; subclasses implement :meth:`plan`.

    Args:
        env: the task env (wrappers are looked through).
        noise_std: std of Gaussian action noise (DART-style), in normalised action units.
        seed: seed of the noise and rest-pose generators.
        rest_jitter: an idle arm rests at ``HOME`` plus an offset drawn anew at every stage change,
            uniform in ``[-j, j]`` along x and y and ``[-2j, j/2]`` along z (``j = rest_jitter``, metres;
            0 = exactly at ``HOME``). It makes an idle arm's pose carry no information about the next
            subtask: with a fixed home, "this arm left home" shows which arm acts next, a cue a planner can
            learn in place of its memory, and that a closed-loop policy's drifting idle arm then triggers.
    """

    def __init__(
        self, env, noise_std: float = 0.0, seed: int | None = None, rest_jitter: float = 0.0
    ) -> None:
        self.env: CogWAMEnv = env.unwrapped
        self.task = self.env.task
        self.noise_std = float(noise_std)
        if not rest_jitter >= 0.0:
            raise ValueError(f"rest_jitter must be >= 0 (metres), got {rest_jitter}")
        self.rest_jitter = float(rest_jitter)
        self.rng = np.random.default_rng(seed)
        self.rest_rng = np.random.default_rng([0 if seed is None else seed, 7])
        self.reset()

    def reset(self) -> None:
        self.descending: dict[str, bool] = {arm: False for arm in ARMS}
        self.closing: dict[str, int] = {arm: 0 for arm in ARMS}
        self._rest: tuple[int, dict[str, np.ndarray]] | None = None

    def rest_pose(self, arm: str) -> np.ndarray:
        """Where an idle ``arm`` waits: ``HOME``, plus the current stage's offset when ``rest_jitter > 0``."""
        home = np.asarray(HOME[arm], float)
        if not self.rest_jitter:
            return home
        stage = int(self.env.tracker.index)
        if self._rest is None or self._rest[0] != stage:
            j = self.rest_jitter
            lo, hi = np.array([-j, -j, -2 * j]), np.array([j, j, j / 2])
            self._rest = (stage, {a: self.rest_rng.uniform(lo, hi) for a in ARMS})
        return home + self._rest[1][arm]

    def act(self, obs: Any = None, info: dict | None = None) -> np.ndarray:
        """The next ``[12]`` action in ``[-1, 1]`` (float32)."""
        per_arm = self.plan()
        action = np.concatenate([per_arm.get(arm, self.hold(arm)) for arm in ARMS])
        if self.noise_std > 0:
            action = action + self.rng.normal(0.0, self.noise_std, ACTION_DIM)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def plan(self) -> dict[str, np.ndarray]:
        """Per-arm ``[6]`` actions for the current sim state."""
        raise NotImplementedError

    # -- reading the arm ---------------------------------------------------------------------------
    def ee(self, arm: str) -> np.ndarray:
        return self.env.arms[arm].ee_pos(self.env.data)

    def opening(self, arm: str) -> float:
        return self.env.arms[arm].opening(self.env.data)

    # -- motion primitives -------------------------------------------------------------------------
    def move(
        self, arm: str, pos, yaw: float = 0.0, pitch: float = 0.0, grip: float = GRIP_OPEN, speed: float = 1.0
    ) -> np.ndarray:
        """Action steering the arm's desired pose straight toward (pos, yaw, pitch)."""
        d_pos, d_yaw, d_pitch = self.env.arms[arm].desired(self.env.data)
        a = np.zeros(ACTION_PER_ARM)
        step = (np.asarray(pos, float) - d_pos) / POS_SCALE
        norm = np.abs(step).max()
        a[:3] = step / norm * speed if norm > speed else step
        a[3] = np.clip(wrap_angle(yaw - d_yaw) / ROT_SCALE, -1, 1)
        a[4] = np.clip((pitch - d_pitch) / ROT_SCALE, -1, 1)
        a[5] = grip
        return a

    def hold(self, arm: str, grip: float | None = None) -> np.ndarray:
        """Keep the desired pose; keep the gripper command as it is unless ``grip`` is given."""
        d_pos, d_yaw, d_pitch = self.env.arms[arm].desired(self.env.data)
        if grip is None:
            grip = 2.0 * self.env.data.ctrl[self.env.arms[arm].finger_act[0]] / FINGER_RANGE - 1.0
        return self.move(arm, d_pos, d_yaw, d_pitch, grip)

    def transit(
        self,
        arm: str,
        target,
        yaw: float = 0.0,
        grip: float = GRIP_OPEN,
        safe_z: float = SAFE_Z,
        tol: float = 0.012,
        speed: float = 1.0,
    ) -> np.ndarray:
        """Go up, across at ``safe_z``, then down onto ``target`` (so the arm never sweeps objects).

        Descent starts once the hand is within ``tol`` of the target in xy and continues while it stays
        within 3 x ``tol`` (hysteresis).
        """
        target = np.asarray(target, float)
        p = self.ee(arm)
        xy_err = float(np.linalg.norm(target[:2] - p[:2]))
        safe_z = max(safe_z, float(target[2]))
        if xy_err < tol or (self.descending[arm] and xy_err < 3 * tol):
            self.descending[arm] = True
            return self.move(arm, target, yaw, 0.0, grip, speed)
        self.descending[arm] = False
        if p[2] < safe_z - 0.03:
            d_pos = self.env.arms[arm].desired(self.env.data)[0]
            return self.move(arm, (d_pos[0], d_pos[1], safe_z), yaw, 0.0, grip, speed)
        return self.move(arm, (target[0], target[1], safe_z), yaw, 0.0, grip, speed)

    def closing_step(
        self, arm: str, point, yaw: float, pitch: float = 0.0, *, tol: float = 0.008, aligned: bool = True
    ) -> np.ndarray | None:
        """The closing phase of a top-down grasp at ``point``: keep closing while the fingers close, open
        and back off after ``GIVE_UP_STEPS`` without a grasp (the caller's state then retries), or start
        closing once the hand is at the point with an open gripper (and ``aligned``). Returns None when the
        hand is not there yet: the caller approaches."""
        point = np.asarray(point, float)
        if self.closing[arm]:
            self.closing[arm] += 1
            if self.closing[arm] > GIVE_UP_STEPS:
                self.closing[arm] = 0
                self.on_grasp_give_up(arm)
                return self.move(arm, point + np.array([0, 0, 0.05]), yaw, pitch, grip=GRIP_OPEN)
            return self.move(arm, point, yaw, pitch, grip=GRIP_CLOSED)
        if aligned and self.at(arm, point, tol=tol) and self.opening(arm) > 0.06:
            self.closing[arm] = 1
            return self.move(arm, point, yaw, pitch, grip=GRIP_CLOSED)
        return None

    def on_grasp_give_up(self, arm: str) -> None:  # noqa: B027 - optional hook
        """Called when a grasp attempt timed out (experts that cache a grasp plan drop it here)."""

    def at(self, arm: str, target, tol: float = 0.01) -> bool:
        return bool(np.linalg.norm(self.ee(arm) - np.asarray(target, float)) < tol)

    def home(self, arm: str, grip: float = GRIP_OPEN, speed: float = 1.0, exact: bool = False) -> np.ndarray:
        """Head for the arm's rest pose (:meth:`rest_pose`; ``exact``: ``HOME`` itself, no rest offset),
        across at its height."""
        rest = np.asarray(HOME[arm], float) if exact else self.rest_pose(arm)
        return self.transit(arm, rest, grip=grip, safe_z=float(rest[2]), speed=speed)


def grasp_yaw(object_yaw: float) -> float:
    """Gripper yaw that closes the fingers across a long object lying at ``object_yaw``, in (-pi/2, pi/2]."""
    return wrap_angle(2.0 * object_yaw) / 2.0


def make_expert_for(env, registry: dict[str, type[Expert]], **kwargs) -> Expert:
    task = env.unwrapped.task.name
    if task not in registry:
        raise ValueError(f"no expert for task {task!r}; experts exist for: {', '.join(registry)}")
    return registry[task](env, **kwargs)
