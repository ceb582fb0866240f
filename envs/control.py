"""End-effector control: normalised actions -> joint targets by differential inverse kinematics.

Action layout (``ACTION_DIM = 12``, every entry in ``[-1, 1]``), per arm ``[left | right]``:

=====  ========================================================================================
index  meaning
=====  ========================================================================================
0-2    end-effector position delta, world frame, scaled by ``POS_SCALE`` (m per control step)
3      yaw delta (rotation about the world z axis), scaled by ``ROT_SCALE`` (rad per step)
4      pitch delta (tilt of the approach axis, positive = fingertips forward, away from the base)
5      gripper target, absolute: -1 closed, +1 fully open (0.08 m)
=====  ========================================================================================

Orientation is held in the arm's yaw-pitch-roll convention: the gripper points straight down at
pitch 0; roll is always driven back to 0, so it cannot drift. The desired pose is the current pose
plus the delta (clipped to the arm's workspace); one damped-least-squares step on the site Jacobian
turns its 6-D error into joint-position targets for the position servos. The controller keeps no state
of its own outside MuJoCo: the desired pose of each arm lives in ``data.userdata`` (5 numbers per arm:
position, yaw, pitch), which MuJoCo's integration state includes, so a physics snapshot is a snapshot
of the controller. Holding the desired pose (instead of re-deriving it from the measured pose each
step) keeps the orientation from drifting while the arm translates; it is kept within
``MAX_LEAD`` of the measured pose so that a blocked arm does not wind up.
"""

from __future__ import annotations

import mujoco
import numpy as np

from .layout import ARM_DOF, ARMS
from .scene import FINGER_RANGE, arm_joint_names

ACTION_PER_ARM = 6
ACTION_DIM = ACTION_PER_ARM * len(ARMS)
POS_SCALE = 0.02
ROT_SCALE = 0.1
PITCH_LIMIT = 1.3
MAX_JOINT_STEP = 0.3
DLS_DAMPING = 0.05
MAX_LEAD = (0.05, 0.3)  # desired-minus-measured bound: metres, radians
USERDATA_PER_ARM = 5
HOME_SEED = np.array([0.0, 0.3, 1.8, 0.0, 1.04, 0.0])  # bent elbow, gripper down (j2 + j3 + j5 = pi)
WORKSPACE = {
    "left": np.array([[-0.45, -0.45, 0.005], [0.28, 0.45, 0.55]]),
    "right": np.array([[-0.28, -0.45, 0.005], [0.45, 0.45, 0.55]]),
}
_R0 = np.diag([-1.0, 1.0, -1.0])  # gripper pointing down in the arm's base frame


def euler_to_matrix(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Arm-frame rotation of the gripper for (yaw, pitch, roll); identity Euler = pointing down."""
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(-pitch), np.sin(-pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx @ _R0


def matrix_to_euler(rot: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`euler_to_matrix` (ZYX decomposition)."""
    m = rot @ _R0
    yaw = float(np.arctan2(m[1, 0], m[0, 0]))
    pitch = float(np.arcsin(np.clip(m[2, 0], -1.0, 1.0)))
    roll = float(np.arctan2(m[2, 1], m[2, 2]))
    return yaw, pitch, roll


def rotation_error(r_des: np.ndarray, r_cur: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) taking ``r_cur`` to ``r_des``."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, (r_des @ r_cur.T).reshape(-1))
    vel = np.empty(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


def wrap_angle(a: float) -> float:
    return float((a + np.pi) % (2 * np.pi) - np.pi)


class ArmController:
    """Differential IK for one arm of a compiled model."""

    def __init__(self, model: mujoco.MjModel, arm: str) -> None:
        self.arm = arm
        joints = [model.joint(n) for n in arm_joint_names(arm)]
        self.qpos_adr = np.array([j.qposadr[0] for j in joints])
        self.dof_adr = np.array([j.dofadr[0] for j in joints])
        self.range = np.array([j.range for j in joints])
        self.act_ids = np.array([model.actuator(n).id for n in arm_joint_names(arm)])
        self.finger_qpos = np.array([model.joint(f"{arm}_finger_{s}").qposadr[0] for s in "ab"])
        self.finger_act = np.array([model.actuator(f"{arm}_finger_{s}").id for s in "ab"])
        self.site_id = model.site(f"{arm}_pinch").id
        base = model.body(f"{arm}_base").id
        self.base_rot = np.array(model.body_quat[base])
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, self.base_rot)
        self.base_R = rot.reshape(3, 3)
        self.workspace = WORKSPACE[arm]
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))

    # -- reading the arm ---------------------------------------------------------------------------
    def ee_pos(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self.site_id].copy()

    def ee_rot(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xmat[self.site_id].reshape(3, 3).copy()

    def ee_euler(self, data: mujoco.MjData) -> tuple[float, float, float]:
        return matrix_to_euler(self.base_R.T @ self.ee_rot(data))

    def ee_quat(self, data: mujoco.MjData) -> np.ndarray:
        quat = np.empty(4)
        mujoco.mju_mat2Quat(quat, data.site_xmat[self.site_id])
        return quat

    def joint_pos(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.qpos_adr].copy()

    def opening(self, data: mujoco.MjData) -> float:
        return float(data.qpos[self.finger_qpos].sum())

    # -- commanding it -----------------------------------------------------------------------------
    def pose_targets(
        self, model: mujoco.MjModel, data: mujoco.MjData, pos: np.ndarray, yaw: float, pitch: float
    ) -> np.ndarray:
        """Joint targets ``[6]`` that move the pinch site toward (pos, yaw, pitch, roll=0)."""
        pos = np.clip(pos, self.workspace[0], self.workspace[1])
        r_des = self.base_R @ euler_to_matrix(yaw, np.clip(pitch, -PITCH_LIMIT, PITCH_LIMIT), 0.0)
        err = np.concatenate([pos - data.site_xpos[self.site_id], rotation_error(r_des, self.ee_rot(data))])
        mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self.site_id)
        jac = np.vstack([self._jacp[:, self.dof_adr], self._jacr[:, self.dof_adr]])
        dq = jac.T @ np.linalg.solve(jac @ jac.T + DLS_DAMPING**2 * np.eye(6), err)
        dq = np.clip(dq, -MAX_JOINT_STEP, MAX_JOINT_STEP)
        q = data.qpos[self.qpos_adr] + dq
        return np.clip(q, self.range[:, 0], self.range[:, 1])

    def _userdata(self, data: mujoco.MjData) -> np.ndarray:
        k = ARMS.index(self.arm) * USERDATA_PER_ARM
        return data.userdata[k : k + USERDATA_PER_ARM]

    def set_desired(self, data: mujoco.MjData, pos, yaw: float, pitch: float) -> None:
        self._userdata(data)[:] = [*np.asarray(pos, float), yaw, pitch]

    def desired(self, data: mujoco.MjData) -> tuple[np.ndarray, float, float]:
        u = self._userdata(data)
        return u[:3].copy(), float(u[3]), float(u[4])

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, action: np.ndarray) -> None:
        """Writes joint and finger targets into ``data.ctrl`` for one arm's ``[6]`` action slice."""
        u = self._userdata(data)
        cur = data.site_xpos[self.site_id]
        yaw, pitch, _ = self.ee_euler(data)
        lead_p, lead_r = MAX_LEAD
        pos = np.clip(u[:3] + POS_SCALE * action[:3], self.workspace[0], self.workspace[1])
        pos = np.clip(pos, cur - lead_p, cur + lead_p)
        dyaw = np.clip(wrap_angle(u[3] + ROT_SCALE * action[3] - yaw), -lead_r, lead_r)
        des_pitch = float(np.clip(u[4] + ROT_SCALE * action[4], -PITCH_LIMIT, PITCH_LIMIT))
        des_pitch = float(np.clip(des_pitch, pitch - lead_r, pitch + lead_r))
        u[:3] = pos
        u[3] = wrap_angle(yaw + dyaw)
        u[4] = des_pitch
        data.ctrl[self.act_ids] = self.pose_targets(model, data, pos, u[3], u[4])
        data.ctrl[self.finger_act] = 0.5 * (action[5] + 1.0) * FINGER_RANGE

    def solve_home(
        self, model: mujoco.MjModel, data: mujoco.MjData, pos, yaw: float = 0.0, pitch: float = 0.0,
        iters: int = 100, seed: np.ndarray | None = None,
    ) -> np.ndarray:
        """Kinematic IK (no dynamics) from a bent-elbow seed: joint positions placing the pinch site at a
        pose. Modifies ``qpos`` and returns the arm's ``[6]`` joint positions."""
        data.qpos[self.qpos_adr] = HOME_SEED if seed is None else seed
        for _ in range(iters):
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)  # the site Jacobian needs com-based dof axes
            data.qpos[self.qpos_adr] = self.pose_targets(model, data, np.asarray(pos, float), yaw, pitch)
        mujoco.mj_kinematics(model, data)
        return data.qpos[self.qpos_adr].copy()
