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

import math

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
    """Arm-frame rotation of the gripper for (yaw, pitch, roll); identity Euler = pointing down.

    ``Rz(yaw) @ Ry(-pitch) @ Rx(roll) @ R0`` written out (this runs twice per control step).
    """
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), -math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    # Rz Ry Rx (ZYX), then right-multiplied by R0 = diag(-1, 1, -1): negate columns 0 and 2.
    return np.array(
        [
            [-cy * cp, cy * sp * sr - sy * cr, -(cy * sp * cr + sy * sr)],
            [-sy * cp, sy * sp * sr + cy * cr, -(sy * sp * cr - cy * sr)],
            [sp, cp * sr, -cp * cr],
        ]
    )


def matrix_to_euler(rot: np.ndarray) -> tuple[float, float, float]:
    """Inverse of :func:`euler_to_matrix` (ZYX decomposition)."""
    # m = rot @ R0 only needs columns 0 and 2 negated; read the entries the decomposition uses.
    m10, m00, m20 = -rot[1, 0], -rot[0, 0], -rot[2, 0]
    m21, m22 = rot[2, 1], -rot[2, 2]
    yaw = math.atan2(m10, m00)
    pitch = math.asin(max(-1.0, min(1.0, m20)))
    roll = math.atan2(m21, m22)
    return yaw, pitch, roll


def rotation_error(r_des: np.ndarray, r_cur: np.ndarray) -> np.ndarray:
    """Rotation vector (world frame) taking ``r_cur`` to ``r_des``."""
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, (r_des @ r_cur.T).reshape(-1))
    vel = np.empty(3)
    mujoco.mju_quat2Vel(vel, quat, 1.0)
    return vel


def wrap_angle(a: float) -> float:
    return float((a + math.pi) % (2 * math.pi) - math.pi)


def _qmul(a, b) -> tuple[float, float, float, float]:
    """Hamilton product of (w, x, y, z) quaternions given as sequences of floats."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def _as_slice(idx: np.ndarray) -> slice | np.ndarray:
    idx = np.asarray(idx)
    if len(idx) and np.array_equal(idx, np.arange(idx[0], idx[0] + len(idx))):
        return slice(int(idx[0]), int(idx[0]) + len(idx))
    return idx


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
        self.flange_body = model.body(f"{arm}_link{ARM_DOF}").id
        if np.any(model.site_quat[self.site_id] != [1, 0, 0, 0]):
            raise RuntimeError("the pinch site must not be rotated relative to the flange")
        base = model.body(f"{arm}_base").id
        self.base_rot = np.array(model.body_quat[base])
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, self.base_rot)
        self.base_R = rot.reshape(3, 3)
        self.workspace = WORKSPACE[arm]
        self._jacp = np.zeros((3, model.nv))
        self._jacr = np.zeros((3, model.nv))
        self._jac = np.zeros((6, ARM_DOF))
        self._err = np.zeros(6)
        self._sol = np.zeros(6)
        self._damp = DLS_DAMPING**2 * np.eye(6)
        self._gram = np.zeros((6, 6))
        self._dq = np.zeros(6)
        self._lo, self._hi = self.range[:, 0].tolist(), self.range[:, 1].tolist()
        self._qbase = tuple(float(v) for v in model.body_quat[base])
        if abs(self._qbase[1]) > 1e-9 or abs(self._qbase[2]) > 1e-9:
            raise RuntimeError("arm bases may only be rotated about the vertical axis")
        base_yaw = 2.0 * math.atan2(self._qbase[3], self._qbase[0])
        self._base_cos, self._base_sin = math.cos(base_yaw), math.sin(base_yaw)
        self._ws_lo = self.workspace[0].tolist()
        self._ws_hi = self.workspace[1].tolist()
        # Contiguous slices where the model allows (it does for the scene builder's arms): cheaper than
        # fancy indexing on the hot path.
        self.qs = _as_slice(self.qpos_adr)
        self.dofs = _as_slice(self.dof_adr)
        self.act = _as_slice(self.act_ids)
        k = ARMS.index(arm) * USERDATA_PER_ARM
        self._ud = slice(k, k + USERDATA_PER_ARM)

    # -- reading the arm ---------------------------------------------------------------------------
    def ee_pos(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xpos[self.site_id].copy()

    def ee_rot(self, data: mujoco.MjData) -> np.ndarray:
        return data.site_xmat[self.site_id].reshape(3, 3).copy()

    def ee_euler(self, data: mujoco.MjData) -> tuple[float, float, float]:
        return matrix_to_euler(self.base_R.T @ self.ee_rot(data))

    def ee_quat(self, data: mujoco.MjData) -> np.ndarray:
        """(w, x, y, z) of the pinch frame (= the flange body's frame; the site adds no rotation)."""
        return data.xquat[self.flange_body].copy()

    def joint_pos(self, data: mujoco.MjData) -> np.ndarray:
        return data.qpos[self.qs].copy()

    def opening(self, data: mujoco.MjData) -> float:
        return float(data.qpos[self.finger_qpos].sum())

    # -- commanding it -----------------------------------------------------------------------------
    def pose_targets(
        self, model: mujoco.MjModel, data: mujoco.MjData, pos: np.ndarray, yaw: float, pitch: float
    ) -> np.ndarray:
        """Joint targets ``[6]`` that move the pinch site toward (pos, yaw, pitch, roll=0): one damped
        least-squares step ``dq = J^T (J J^T + lambda^2 I)^-1 e`` on the 6-D pose error ``e``."""
        pos = np.minimum(np.maximum(pos, self.workspace[0]), self.workspace[1])
        pitch = max(-PITCH_LIMIT, min(PITCH_LIMIT, pitch))
        r_des = self.base_R @ euler_to_matrix(yaw, pitch, 0.0)
        err = self._err
        err[:3] = pos - data.site_xpos[self.site_id]
        err[3:] = rotation_error(r_des, data.site_xmat[self.site_id].reshape(3, 3))
        mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self.site_id)
        jac = self._jac
        jac[:3] = self._jacp[:, self.dofs]
        jac[3:] = self._jacr[:, self.dofs]
        gram = jac @ jac.T + self._damp
        mujoco.mju_cholFactor(gram, 0.0)
        mujoco.mju_cholSolve(self._sol, gram, err)
        dq = jac.T @ self._sol
        np.clip(dq, -MAX_JOINT_STEP, MAX_JOINT_STEP, out=dq)
        q = data.qpos[self.qs] + dq
        return np.minimum(np.maximum(q, self.range[:, 0]), self.range[:, 1])

    def fast_targets(
        self, model: mujoco.MjModel, data: mujoco.MjData, pos: list[float], yaw: float, pitch: float
    ) -> list[float]:
        """Same as :meth:`pose_targets` with ``pos`` already inside the workspace, written with scalar
        quaternion maths: this runs for both arms every control step, where numpy's per-call overhead
        on 3-vectors would cost more than the physics it drives (``cogwam-rl bench env``)."""
        # desired orientation: q_base * q_z(yaw) * q_y(-pitch) * q_R0, with q_R0 = (0, 0, 1, 0)
        cz, sz = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
        cy, sy = math.cos(-0.5 * pitch), math.sin(-0.5 * pitch)
        w, x, y, z = cz * cy, -sz * sy, cz * sy, sz * cy
        q_des = _qmul(self._qbase, (-y, -z, w, x))
        cw, cx, cyy, czz = data.xquat[self.flange_body].tolist()
        ew, ex, ey, ez = _qmul(q_des, (cw, -cx, -cyy, -czz))
        if ew < 0.0:
            ew, ex, ey, ez = -ew, -ex, -ey, -ez
        norm = math.sqrt(ex * ex + ey * ey + ez * ez)
        scale = 2.0 * math.atan2(norm, ew) / norm if norm > 1e-12 else 2.0
        cur = data.site_xpos[self.site_id].tolist()
        err = self._err
        err[:] = (pos[0] - cur[0], pos[1] - cur[1], pos[2] - cur[2], ex * scale, ey * scale, ez * scale)
        mujoco.mj_jacSite(model, data, self._jacp, self._jacr, self.site_id)
        jac, gram = self._jac, self._gram
        jac[:3] = self._jacp[:, self.dofs]
        jac[3:] = self._jacr[:, self.dofs]
        mujoco.mju_mulMatMatT(gram, jac, jac)  # MuJoCo's small-matrix kernels: no numpy dispatch cost
        gram.flat[::7] += DLS_DAMPING**2
        mujoco.mju_cholFactor(gram, 0.0)
        mujoco.mju_cholSolve(self._sol, gram, err)
        mujoco.mju_mulMatTVec(self._dq, jac, self._sol)
        q = data.qpos[self.qs].tolist()
        return [
            min(max(qi + min(max(dqi, -MAX_JOINT_STEP), MAX_JOINT_STEP), lo), hi)
            for qi, dqi, lo, hi in zip(q, self._dq.tolist(), self._lo, self._hi, strict=True)
        ]

    def _userdata(self, data: mujoco.MjData) -> np.ndarray:
        k = ARMS.index(self.arm) * USERDATA_PER_ARM
        return data.userdata[k : k + USERDATA_PER_ARM]

    def set_desired(self, data: mujoco.MjData, pos, yaw: float, pitch: float) -> None:
        self._userdata(data)[:] = [*np.asarray(pos, float), yaw, pitch]

    def desired(self, data: mujoco.MjData) -> tuple[np.ndarray, float, float]:
        u = self._userdata(data)
        return u[:3].copy(), float(u[3]), float(u[4])

    def apply(self, model: mujoco.MjModel, data: mujoco.MjData, action) -> None:
        """Writes joint and finger targets into ``data.ctrl`` for one arm's 6 action entries (floats)."""
        a = action.tolist() if isinstance(action, np.ndarray) else list(action)
        ud = data.userdata[self._ud].tolist()
        cur = data.site_xpos[self.site_id].tolist()
        r = data.site_xmat[self.site_id].tolist()
        # arm-frame rotation = Rz(-base_yaw) @ world rotation; only its first column is needed
        c, s = self._base_cos, self._base_sin
        l00, l10, l20 = c * r[0] + s * r[3], -s * r[0] + c * r[3], r[6]
        yaw = math.atan2(-l10, -l00)
        pitch = math.asin(max(-1.0, min(1.0, -l20)))
        lead_p, lead_r = MAX_LEAD
        pos = []
        for i in range(3):
            p = min(max(ud[i] + POS_SCALE * a[i], self._ws_lo[i]), self._ws_hi[i])
            pos.append(min(max(p, cur[i] - lead_p), cur[i] + lead_p))
        dyaw = max(-lead_r, min(lead_r, wrap_angle(ud[3] + ROT_SCALE * a[3] - yaw)))
        des_pitch = max(-PITCH_LIMIT, min(PITCH_LIMIT, ud[4] + ROT_SCALE * a[4]))
        des_pitch = max(pitch - lead_r, min(pitch + lead_r, des_pitch))
        des_yaw = wrap_angle(yaw + dyaw)
        data.userdata[self._ud] = (pos[0], pos[1], pos[2], des_yaw, des_pitch)
        data.ctrl[self.act] = self.fast_targets(model, data, pos, des_yaw, des_pitch)
        data.ctrl[self.finger_act] = 0.5 * (a[5] + 1.0) * FINGER_RANGE

    def solve_home(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        pos,
        yaw: float = 0.0,
        pitch: float = 0.0,
        iters: int = 100,
        seed: np.ndarray | None = None,
    ) -> np.ndarray:
        """Kinematic IK (no dynamics) from a bent-elbow seed: joint positions placing the pinch site at a
        pose. Modifies ``qpos`` and returns the arm's ``[6]`` joint positions."""
        data.qpos[self.qpos_adr] = HOME_SEED if seed is None else seed
        for _ in range(iters):
            mujoco.mj_kinematics(model, data)
            mujoco.mj_comPos(model, data)  # the site Jacobian needs com-based dof axes
            data.qpos[self.qs] = self.pose_targets(model, data, np.asarray(pos, float), yaw, pitch)
        mujoco.mj_kinematics(model, data)
        return data.qpos[self.qpos_adr].copy()
