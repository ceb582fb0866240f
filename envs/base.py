"""The gymnasium env shared by every task: scene compilation, control, observations, stages, reward,
``info``, instability handling and exact state snapshots."""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import mujoco
import numpy as np

from . import layout
from .control import ACTION_DIM, ACTION_PER_ARM, ArmController
from .layout import ARMS, HOME
from .scene import CAMERAS, FINGER_RANGE, DualArmScene, SceneOptions
from .stages import StageTracker
from .tasks.base import Task

CONTROL_HZ = 25
N_SUBSTEPS = 20
OBS_MODES = ("state", "pixels", "state+pixels")
REWARD_MODES = ("sparse", "stage", "dense")
DENSE_SCALE = 0.02
ACTION_NAMES = tuple(f"{arm}.{n}" for arm in ARMS for n in ("dx", "dy", "dz", "dyaw", "dpitch", "gripper"))
_MAX_QVEL = 1e3
STATE_BOUND = 10.0  # every state entry is a position (m), angle (rad), quaternion or flag: |x| < 10


@dataclass
class EnvSnapshot:
    """A copyable snapshot of everything that determines the env's future (see ``get_state``)."""

    physics: np.ndarray
    t: int
    stage_done_step: np.ndarray
    task: dict[str, Any]
    rng: dict[str, Any]
    unstable: bool = False
    extras: dict[str, Any] = field(default_factory=dict)


class CogWAMEnv(gym.Env):
    """A dual-arm multi-stage task as a gymnasium env (see the module docs of ``cogwam_rl.envs``)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": CONTROL_HZ}

    def __init__(
        self,
        task: Task,
        *,
        obs_mode: str = "state",
        image_size: int = 64,
        reward_mode: str = "stage",
        render_mode: str | None = None,
        render_size: int = 256,
        max_episode_steps: int | None = None,
        home_noise: float = 0.01,
    ) -> None:
        if obs_mode not in OBS_MODES:
            raise ValueError(f"unknown obs_mode {obs_mode!r}; valid: {', '.join(OBS_MODES)}")
        if reward_mode not in REWARD_MODES:
            raise ValueError(f"unknown reward_mode {reward_mode!r}; valid: {', '.join(REWARD_MODES)}")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"unknown render_mode {render_mode!r}; valid: None, 'rgb_array'")
        if image_size < 8 or render_size < 8:
            raise ValueError(
                f"image_size and render_size must be at least 8, got {image_size}, {render_size}"
            )
        self.task = task
        self.obs_mode, self.reward_mode, self.render_mode = obs_mode, reward_mode, render_mode
        self.image_size, self.render_size = int(image_size), int(render_size)
        self.max_episode_steps = int(max_episode_steps or task.max_steps)
        self.home_noise = float(home_noise)
        self.n_substeps = N_SUBSTEPS
        self.control_dt = 1.0 / CONTROL_HZ

        scene = DualArmScene(SceneOptions(image_size=max(self.image_size, self.render_size)))
        task.build(scene)
        self.model = mujoco.MjModel.from_xml_string(scene.to_xml())
        if abs(self.model.opt.timestep * N_SUBSTEPS - self.control_dt) > 1e-9:
            raise RuntimeError("physics timestep x substeps must equal the 25 Hz control period")
        self.data = mujoco.MjData(self.model)
        self.arms = {arm: ArmController(self.model, arm) for arm in ARMS}
        self._finger_geoms = {
            arm: tuple(self.model.geom(f"{arm}_finger_{s}").id for s in "ab") for arm in ARMS
        }
        self._home_q = {}
        for arm, ctrl in self.arms.items():
            self._home_q[arm] = ctrl.solve_home(self.model, self.data, HOME[arm])
        self._gather = self._proprio_gather()
        self._state_spec = mujoco.mjtState.mjSTATE_INTEGRATION
        self._state_size = mujoco.mj_stateSize(self.model, self._state_spec)
        task.bind(self)
        self.tracker = StageTracker()

        spaces: dict[str, gym.spaces.Space] = {}
        if "state" in obs_mode.split("+"):
            spaces["state"] = gym.spaces.Box(-STATE_BOUND, STATE_BOUND, (layout.STATE_DIM,), np.float32)
        if "pixels" in obs_mode:
            for cam in CAMERAS:
                spaces[f"image_{cam}"] = gym.spaces.Box(
                    0, 255, (self.image_size, self.image_size, 3), np.uint8
                )
        self.observation_space = gym.spaces.Dict(spaces)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (ACTION_DIM,), np.float32)
        self._renderer: mujoco.Renderer | None = None
        self._big_renderer: mujoco.Renderer | None = None
        self._needs_reset = True
        self.t = 0
        self.unstable = False
        self._contact_cache: tuple[int, frozenset] | None = None

    # -- gymnasium API -----------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        mujoco.mj_resetData(self.model, self.data)
        rng = self.np_random
        for arm, ctrl in self.arms.items():
            home = np.asarray(HOME[arm]) + rng.uniform(-self.home_noise, self.home_noise, 3)
            q = ctrl.solve_home(self.model, self.data, home, seed=self._home_q[arm], iters=15)
            self.data.qpos[ctrl.qpos_adr] = q
            self.data.ctrl[ctrl.act_ids] = q
            self.data.ctrl[ctrl.finger_act] = FINGER_RANGE
            self.data.qpos[ctrl.finger_qpos] = FINGER_RANGE
        self.task.failed, self.task.failure_reason = False, ""
        self.task.reset(rng)
        mujoco.mj_forward(self.model, self.data)
        for ctrl in self.arms.values():
            yaw, pitch, _ = ctrl.ee_euler(self.data)
            ctrl.set_desired(self.data, ctrl.ee_pos(self.data), yaw, pitch)
        self.tracker.reset(self.task.stages())
        self._template = self._slot_template()
        self.t = 0
        self.unstable = False
        self._needs_reset = False
        self._contact_cache = None
        return self._observation(), self._info()

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("step() called before reset() or after the episode ended; call reset()")
        action = self._check_action(action)
        values = action.tolist()
        for k, ctrl in enumerate(self.arms.values()):
            ctrl.apply(self.model, self.data, values[k * ACTION_PER_ARM : (k + 1) * ACTION_PER_ARM])
        time_before = self.data.time
        self._physics_step()
        self.t += 1
        self._contact_cache = None
        self.unstable = self._diverged(time_before)
        newly = 0
        if not self.unstable:
            self.task.after_step(self.t)
            newly = self.tracker.update(self.t)
        success = self.tracker.success
        terminated = bool(success or self.task.failed)
        truncated = bool(not terminated and (self.unstable or self.t >= self.max_episode_steps))
        self._needs_reset = terminated or truncated
        return self._observation(), self._reward(newly, success), terminated, truncated, self._info()

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._big_renderer is None:
            self._big_renderer = mujoco.Renderer(self.model, self.render_size, self.render_size)
        self._big_renderer.update_scene(self.data, camera="head")
        return self._big_renderer.render()

    def render_cameras(self, size: int | None = None) -> dict[str, np.ndarray]:
        """Every camera's ``[H, W, 3]`` uint8 view at ``size`` (default: ``image_size``)."""
        size = int(size or self.image_size)
        if size > self.model.vis.global_.offwidth:
            raise ValueError(f"size {size} exceeds the offscreen buffer {self.model.vis.global_.offwidth}")
        if size == self.image_size:
            if self._renderer is None:
                self._renderer = mujoco.Renderer(self.model, size, size)
            renderer = self._renderer
        else:
            renderer = mujoco.Renderer(self.model, size, size)
        out = {}
        for cam in CAMERAS:
            renderer.update_scene(self.data, camera=cam)
            out[cam] = renderer.render()
        if renderer is not self._renderer:
            renderer.close()
        return out

    def close(self) -> None:
        for r in (self._renderer, self._big_renderer):
            if r is not None:
                r.close()
        self._renderer = self._big_renderer = None

    # -- snapshots ---------------------------------------------------------------------------------
    def get_state(self) -> EnvSnapshot:
        """Physics (MuJoCo integration state), task state with the stage latches, step count and RNG."""
        physics = np.empty(self._state_size)
        mujoco.mj_getState(self.model, self.data, physics, self._state_spec)
        return EnvSnapshot(
            physics=physics,
            t=self.t,
            stage_done_step=self.tracker.get_state(),
            task=copy.deepcopy(self.task.get_state()),
            rng=copy.deepcopy(self.np_random.bit_generator.state),
            unstable=self.unstable,
            extras={"needs_reset": self._needs_reset},
        )

    def set_state(self, snapshot: EnvSnapshot) -> None:
        """Restores :meth:`get_state` exactly (same future observations for the same actions)."""
        if not isinstance(snapshot, EnvSnapshot):
            raise TypeError(
                f"set_state expects an EnvSnapshot from get_state(), got {type(snapshot).__name__}"
            )
        if snapshot.physics.shape != (self._state_size,):
            raise ValueError(
                f"snapshot physics has shape {snapshot.physics.shape}, this model needs ({self._state_size},)"
            )
        mujoco.mj_resetData(self.model, self.data)
        mujoco.mj_setState(self.model, self.data, snapshot.physics, self._state_spec)
        self.task.set_state(copy.deepcopy(snapshot.task))
        mujoco.mj_forward(self.model, self.data)
        self.tracker.reset(self.task.stages())
        self.tracker.set_state(snapshot.stage_done_step)
        self.np_random.bit_generator.state = copy.deepcopy(snapshot.rng)
        self._template = self._slot_template()
        self.t = snapshot.t
        self.unstable = snapshot.unstable
        self._needs_reset = bool(snapshot.extras.get("needs_reset", False))
        self._contact_cache = None

    # -- queries tasks and experts use -------------------------------------------------------------
    def contacts(self) -> frozenset[tuple[int, int]]:
        """Geom-id pairs ``(low, high)`` in contact now (built once per control step)."""
        if self._contact_cache is None or self._contact_cache[0] != self.t:
            n = self.data.ncon
            pairs = np.sort(np.asarray(self.data.contact.geom[:n]).reshape(n, 2), axis=1).tolist()
            self._contact_cache = (self.t, frozenset(map(tuple, pairs)))
        return self._contact_cache[1]

    def in_contact(self, geom_a: int, geom_b: int) -> bool:
        return (min(geom_a, geom_b), max(geom_a, geom_b)) in self.contacts()

    def grasped(self, arm: str, geom: int) -> bool:
        """Both fingers of ``arm`` touch ``geom``."""
        fa, fb = self._finger_geoms[arm]
        return self.in_contact(fa, geom) and self.in_contact(fb, geom)

    def touched_by(self, arm: str, geom: int) -> bool:
        """Either finger of ``arm`` touches ``geom``."""
        fa, fb = self._finger_geoms[arm]
        return self.in_contact(fa, geom) or self.in_contact(fb, geom)

    # -- internals ---------------------------------------------------------------------------------
    def _check_action(self, action) -> np.ndarray:
        arr = np.asarray(action)
        if arr.shape != (ACTION_DIM,):
            raise ValueError(f"action must have shape ({ACTION_DIM},), got {arr.shape}")
        if arr.dtype.kind != "f":
            raise ValueError(f"action must be a floating-point array, got dtype {arr.dtype}")
        if not np.isfinite(arr).all():
            bad = np.flatnonzero(~np.isfinite(arr))
            names = ", ".join(f"{i} ({ACTION_NAMES[i]})" for i in bad)
            raise ValueError(f"action has non-finite entries at {names}")
        return np.clip(arr, -1.0, 1.0).astype(np.float64)

    def _physics_step(self) -> None:
        """``n_substeps`` physics steps, ordered (step2, step1) x n instead of (step1, step2) x n.

        Same cost and dynamics as ``mj_step`` (3 calls instead of 1), but the step ends with the
        position/velocity stage computed at the *new* state, so kinematics, sites and contacts that
        observations, IK and stage predicates read are consistent with ``qpos`` / ``qvel``. That is what
        makes ``set_state`` (which recomputes them with ``mj_forward``) reproduce the future exactly.
        """
        m, d = self.model, self.data
        mujoco.mj_step2(m, d)
        if self.n_substeps > 1:
            mujoco.mj_step(m, d, nstep=self.n_substeps - 1)
        mujoco.mj_step1(m, d)

    def _diverged(self, time_before: float) -> bool:
        """The solver diverged: MuJoCo reset the data after a bad acceleration (sim time went back), or
        velocities are NaN/inf/huge (a NaN fails the comparison too; finite bounded velocities keep
        the integrated positions finite)."""
        d = self.data
        if abs(d.time - (time_before + self.control_dt)) > 0.5 * self.model.opt.timestep:
            return True  # MuJoCo reset the data mid-step
        return not bool(np.abs(d.qvel).max() < _MAX_QVEL)

    def _proprio_gather(self) -> dict[str, np.ndarray]:
        """Index arrays that copy the proprioceptive part of the state in a few vectorised writes."""
        per, arms = layout.PROPRIO_PER_ARM, list(self.arms.values())
        base = [k * per for k in range(len(arms))]
        return {
            "joint_dst": np.concatenate([np.arange(b, b + 6) for b in base]),
            "joint_src": np.concatenate([a.qpos_adr for a in arms]),
            "grip_dst": np.array([b + 6 for b in base]),
            "finger_a": np.array([a.finger_qpos[0] for a in arms]),
            "finger_b": np.array([a.finger_qpos[1] for a in arms]),
            "ee_dst": np.stack([np.arange(b + 7, b + 10) for b in base]),
            "sites": np.array([a.site_id for a in arms]),
            "quat_dst": np.stack([np.arange(b + 10, b + 14) for b in base]),
            "flanges": np.array([a.flange_body for a in arms]),
        }

    def _slot_template(self) -> np.ndarray:
        slots = self.task.slots()
        if len(slots) > layout.NUM_SLOTS:
            raise RuntimeError(
                f"task {self.task.name} has {len(slots)} slots, the layout holds {layout.NUM_SLOTS}"
            )
        m = self.model
        self._slot_body = np.array(
            [m.body(s.body).id if s.body else m.geom_bodyid[m.geom(s.geom).id] for s in slots], dtype=np.int64
        )
        self._slot_geom = np.array([m.geom(s.geom).id if s.geom else -1 for s in slots], dtype=np.int64)
        self._geom_rows = self._slot_geom >= 0
        self._state_buf = np.zeros(layout.STATE_DIM)
        self._slot_view = self._state_buf[layout.PROPRIO_DIM :].reshape(layout.NUM_SLOTS, layout.SLOT_DIM)
        template = np.zeros((layout.NUM_SLOTS, layout.SLOT_DIM))
        for k, s in enumerate(slots):
            layout.slot_vector(template[k], s.obj_type, s.color, np.zeros(3), np.zeros(4), True)
        return template

    def _state_vector(self) -> np.ndarray:
        """The ``[STATE_DIM]`` layout of ``envs/layout.py``, written into a preallocated buffer."""
        d, out, g = self.data, self._state_buf, self._gather
        out[g["joint_dst"]] = d.qpos[g["joint_src"]]
        out[g["grip_dst"]] = d.qpos[g["finger_a"]] + d.qpos[g["finger_b"]]
        out[g["ee_dst"]] = d.site_xpos[g["sites"]]
        out[g["quat_dst"]] = d.xquat[g["flanges"]]
        slots = self._slot_view
        slots[:] = self._template
        n = len(self._slot_body)
        pos = d.xpos[self._slot_body]
        if self._geom_rows.any():
            pos[self._geom_rows] = d.geom_xpos[self._slot_geom[self._geom_rows]]
        slots[:n, layout._POS0 : layout._POS0 + 3] = pos
        slots[:n, layout._QUAT0 : layout._QUAT0 + 4] = d.xquat[self._slot_body]
        slots[:n, : layout._MASK] *= self.task.visible()[:, None]
        if self.unstable:
            np.nan_to_num(out, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
        return np.minimum(np.maximum(out, -STATE_BOUND), STATE_BOUND).astype(np.float32)

    def _observation(self) -> dict[str, np.ndarray]:
        obs: dict[str, np.ndarray] = {}
        if "state" in self.observation_space.spaces:
            obs["state"] = self._state_vector()
        if "pixels" in self.obs_mode:
            for cam, img in self.render_cameras().items():
                obs[f"image_{cam}"] = img
        return obs

    def _reward(self, newly: int, success: bool) -> float:
        if self.reward_mode == "sparse":
            return float(success and newly > 0)
        reward = float(newly) + float(success and newly > 0)
        if self.reward_mode == "dense":
            reward += DENSE_SCALE * self.tracker.shaping()
        return reward

    def _info(self) -> dict[str, Any]:
        tr = self.tracker
        return {
            "task": self.task.name,
            "variant": self.task.variant,
            "stage_index": tr.index,
            "num_stages": tr.num_stages,
            "stages_done": tr.done,
            "stage_done_step": tr.done_step.copy(),
            "stage_texts": list(tr.texts),
            "subtask": tr.subtask,
            "completed": tr.completed,
            "instruction": self.task.instruction,
            "success": tr.success,
            "ssr": tr.ssr,
            "score": tr.score,
            "unstable": self.unstable,
            "failed": self.task.failed,
            "failure_reason": self.task.failure_reason,
            "t": self.t,
        }
