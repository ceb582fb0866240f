"""The TorchRL adapter: one TorchRL step = one replanning step of a task env.

The policy emits an action chunk ``[*B, H, 12]`` under ``keys.ACTION``; the env executes its first
``replan_interval`` actions inside the worker (early stop on done; TorchRL's ``MultiAction`` would
execute every action it is given and keep only the last reward, so the slicing and the reward sum happen
here), and returns the observation at the next replanning tick with the stage truth of the simulator.
The KEEP/UPDATE decision happens on the same tick (the paper's semantic offset of -10 frames).

Outer transforms (they see the policy's root keys, which a transform inside ``ParallelEnv`` workers does
not): the semantic-state primer and :class:`~cogwam_rl.envs.rewards.StageProgressReward` (``rewards.py``).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np
import torch
from tensordict import NonTensorData, TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, NonTensor, Unbounded
from torchrl.envs import EnvBase, ParallelEnv, SerialEnv, TransformedEnv

from cogwam_rl import keys
from cogwam_rl.labels import memory_text
from cogwam_rl.semantic_state import make_tensordict_primer
from cogwam_rl.spec import PolicySpec
from cogwam_rl.tokenizer import Tokenizer

from . import _task_class, make, suite_texts
from .base import STATE_BOUND
from .control import ACTION_DIM
from .layout import STATE_DIM, state_layout_spec
from .rewards import StageProgressReward
from .scene import CAMERAS


@functools.lru_cache(maxsize=1)
def default_tokenizer() -> Tokenizer:
    """A tokenizer over the whole suite's checklist and instruction vocabulary."""
    return Tokenizer.build(suite_texts())


def check_task_vocabulary(tokenizer: Tokenizer, task: str, variant: str = "std") -> None:
    """Raises ``ValueError`` when ``tokenizer`` cannot encode every instruction and stage text of
    ``task`` (``variant``), naming the missing words, a text that has them and the task's version.

    The env encodes those texts as episodes reach them (the instruction at reset, the true subtask at each
    stage), so without this check a checkpoint whose vocabulary predates a task change fails mid-rollout.
    """
    cls = _task_class(task)
    texts = cls.all_texts(variant)
    missing = tokenizer.unknown_words(texts)
    if missing:
        example = next(t for t in texts if tokenizer.unknown_words([t]))
        raise ValueError(
            f"the tokenizer cannot encode task {task!r} (v{cls.version}, {variant}): "
            f"{', '.join(map(repr, missing))} not in its vocabulary (e.g. {example!r}). A checkpoint's "
            "tokenizer covers the tasks it was trained on as they were then (its extra.task_versions): "
            f"leave {task!r} out of tasks=[...], or train on demonstrations made with this code"
        )


class CogWAMTorchEnv(EnvBase):
    """One task env as a TorchRL ``EnvBase`` with batch size ``[]`` (batch it with Serial/ParallelEnv).

    Args:
        task: task name.
        horizon: chunk length ``H`` the policy emits.
        replan_interval: actions executed per TorchRL step (the paper executes 10 of 25).
        tokenizer: encodes instructions and true labels (default: :func:`default_tokenizer`).
        obs_mode: ``"state"``, ``"pixels"`` or ``"state+pixels"``; images are rendered once per tick.
        text: also return the instruction text as a ``NonTensor`` side channel (for logs).
        expert_relabel: add ``("expert", "chunk")`` (and ``("expert", "pad")``) to every observation: the
            ``horizon`` actions the scripted expert takes from the current state, computed by rolling it
            out from a snapshot (``get_state``) that is then restored (``set_state``), so the episode's
            future is unchanged. With probability ``beta`` a step executes that chunk instead of the
            policy's (DAgger's mixing), recorded as ``("expert", "executed")``.
        beta: that probability (:meth:`set_beta` changes it between steps; a batched env forwards the
            call to every worker).
        **make_kwargs: forwarded to :func:`cogwam_rl.envs.make` (variant, image_size, reward_mode, ...).
    """

    def __init__(
        self,
        task: str,
        *,
        horizon: int = 25,
        replan_interval: int = 10,
        tokenizer: Tokenizer | None = None,
        obs_mode: str = "state",
        text: bool = True,
        device: str = "cpu",
        expert_relabel: bool = False,
        beta: float = 0.0,
        **make_kwargs,
    ) -> None:
        if not 1 <= replan_interval <= horizon:
            raise ValueError(f"need 1 <= replan_interval <= horizon, got {replan_interval} and {horizon}")
        super().__init__(device=device, batch_size=torch.Size([]))
        self.task_name = task
        self.gym_env = make(task, obs_mode="state", **make_kwargs)
        if obs_mode not in ("state", "pixels", "state+pixels"):
            raise ValueError(f"unknown obs_mode {obs_mode!r}; valid: state, pixels, state+pixels")
        self.with_state, self.with_pixels, self.with_text = (
            "state" in obs_mode.split("+"),
            "pixels" in obs_mode,
            text,
        )
        self.horizon, self.replan_interval = int(horizon), int(replan_interval)
        self.tokenizer = tokenizer or default_tokenizer()
        check_task_vocabulary(self.tokenizer, task, make_kwargs.get("variant", "std"))
        self._encoded: dict[tuple[str, int], tuple[torch.Tensor, torch.Tensor]] = {}
        self._seed: int | None = None
        self.expert_relabel = bool(expert_relabel)
        self.set_beta(beta)
        self._beta_rng = np.random.default_rng()
        self._expert_chunk: tuple[np.ndarray, np.ndarray] | None = None
        if self.expert_relabel:
            from .experts import make_expert

            self.expert = make_expert(self.gym_env)
        self._make_specs()

    def set_beta(self, beta: float) -> None:
        """The probability that a step executes the expert's chunk (``expert_relabel`` envs)."""
        if not 0.0 <= float(beta) <= 1.0:
            raise ValueError(f"beta must be in [0, 1], got {beta}")
        if beta and not self.expert_relabel:
            raise ValueError("beta > 0 needs expert_relabel=True")
        self.beta = float(beta)

    def expert_chunk(self) -> tuple[np.ndarray, np.ndarray]:
        """``(chunk [H, 12], pad [H])``: what the expert does from the current state over the next ``H``
        control steps (pad: steps after the episode would end). The env's state is restored after."""
        env = self.gym_env
        chunk = np.zeros((self.horizon, ACTION_DIM), dtype=np.float32)
        pad = np.ones(self.horizon, dtype=bool)
        snapshot = env.get_state()
        self.expert.reset()  # the expert re-derives its motion phase from the state
        try:
            for k in range(self.horizon):
                action = self.expert.act()
                chunk[k], pad[k] = action, False
                _, _, terminated, truncated, _ = env.step(action)
                if terminated or truncated:
                    break
        finally:
            env.set_state(snapshot)
        return chunk, pad

    # -- specs -------------------------------------------------------------------------------------
    def _make_specs(self) -> None:
        s, size = keys.MAX_STAGES, self.gym_env.image_size
        obs = Composite()
        if self.with_state:
            obs[keys.STATE] = Bounded(-STATE_BOUND, STATE_BOUND, (STATE_DIM,), dtype=torch.float32)
        if self.with_pixels:
            for cam in CAMERAS:
                obs[keys.image_key(cam)] = Bounded(0, 255, (3, size, size), dtype=torch.uint8)
        obs[keys.INSTRUCTION] = Unbounded((keys.INSTRUCTION_LEN,), dtype=torch.int64)
        obs[keys.INSTRUCTION_LEN_KEY] = Unbounded((), dtype=torch.int64)
        if self.with_text:
            obs[keys.INSTRUCTION_TEXT] = NonTensor(shape=(), example_data="instruction")
        obs[keys.STAGE_MASK] = Categorical(2, (s,), dtype=torch.bool)
        obs[keys.STAGE_DONE] = Categorical(2, (s,), dtype=torch.bool)
        obs[keys.STAGE_INDEX] = Unbounded((), dtype=torch.int64)
        for key in (keys.STAGE_SUCCESS, keys.STAGE_UNSTABLE, keys.STAGE_CHANGED):
            obs[key] = Categorical(2, (), dtype=torch.bool)
        for key in (keys.STAGE_SSR, keys.STAGE_SCORE, keys.STAGE_SHAPING):
            obs[key] = Unbounded((), dtype=torch.float32)
        for key in (keys.STAGE_STEPS, keys.STAGE_T, keys.TRUE_SUBTASK_LEN, keys.TRUE_MEMORY_LEN):
            obs[key] = Unbounded((), dtype=torch.int64)
        obs[keys.TRUE_SUBTASK] = Unbounded((keys.SUBTASK_LEN,), dtype=torch.int64)
        obs[keys.TRUE_MEMORY] = Unbounded((keys.MEMORY_LEN,), dtype=torch.int64)
        if self.expert_relabel:
            obs[keys.EXPERT_CHUNK] = Bounded(-1.0, 1.0, (self.horizon, ACTION_DIM), dtype=torch.float32)
            obs[keys.EXPERT_PAD] = Categorical(2, (self.horizon,), dtype=torch.bool)
            obs[keys.EXPERT_EXECUTED] = Categorical(2, (), dtype=torch.bool)
        self.observation_spec = obs
        action = Composite()
        action[keys.ACTION] = Bounded(-1.0, 1.0, (self.horizon, ACTION_DIM), dtype=torch.float32)
        self.full_action_spec = action
        self.reward_spec = Unbounded((1,), dtype=torch.float32)
        self.full_done_spec = Composite(
            {k: Categorical(2, (1,), dtype=torch.bool) for k in (keys.DONE, keys.TERMINATED, keys.TRUNCATED)}
        )

    # -- EnvBase -----------------------------------------------------------------------------------
    def _set_seed(self, seed: int | None) -> None:
        self._seed = seed

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        # ``reset(seed=s)`` seeds this episode (in a ParallelEnv, per worker through
        # ``reset(list_of_kwargs=[{"seed": s0}, ...])``); else ``set_seed``'s seed, once
        seed, self._seed = kwargs.get("seed", self._seed), None
        if seed is not None:  # DAgger's mixing draws follow the episode seed
            self._beta_rng = np.random.default_rng(seed + 7_919)
        _, info = self.gym_env.reset(seed=seed)
        out = self._observation(info, shaping=0.0, steps=0, changed=False)
        out.update(self._done(False, False))
        self._relabel(out, done=False, executed=False)
        return out

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        chunk = self._check_chunk(tensordict)
        executed = False
        if self.expert_relabel and self.beta > 0 and self._beta_rng.random() < self.beta:
            chunk, executed = self._expert_chunk[0], True  # the expert's chunk at this tick (DAgger beta)
        index_before = self.gym_env.tracker.index
        reward, shaping, steps = 0.0, 0.0, 0
        terminated = truncated = False
        info: dict = {}
        for k in range(self.replan_interval):
            _, r, terminated, truncated, info = self.gym_env.step(chunk[k])
            reward += r
            shaping += self.gym_env.tracker.shaping()
            steps += 1
            if terminated or truncated:
                break
        out = self._observation(
            info, shaping=shaping, steps=steps, changed=info["stage_index"] != index_before
        )
        out.set(keys.REWARD, torch.tensor([reward], dtype=torch.float32))
        out.update(self._done(terminated, truncated))
        self._relabel(out, done=terminated or truncated, executed=executed)
        return out

    def _relabel(self, out: TensorDict, done: bool, executed: bool) -> None:
        if not self.expert_relabel:
            return
        if done:  # no future to relabel
            chunk = np.zeros((self.horizon, ACTION_DIM), dtype=np.float32)
            pad = np.ones(self.horizon, dtype=bool)
        else:
            chunk, pad = self.expert_chunk()
        self._expert_chunk = (chunk, pad)
        out.set(keys.EXPERT_CHUNK, torch.from_numpy(chunk.copy()))
        out.set(keys.EXPERT_PAD, torch.from_numpy(pad.copy()))
        out.set(keys.EXPERT_EXECUTED, torch.tensor(bool(executed)))

    # -- helpers -----------------------------------------------------------------------------------
    def _check_chunk(self, tensordict: TensorDictBase) -> np.ndarray:
        chunk = tensordict.get(keys.ACTION, None)
        want = (self.horizon, ACTION_DIM)
        if chunk is None:
            raise KeyError(f"the policy wrote no {keys.ACTION}: expected a float chunk of shape {want}")
        if tuple(chunk.shape) != want or not chunk.dtype.is_floating_point:
            got = f"{chunk.dtype} {tuple(chunk.shape)}"
            raise ValueError(f"{keys.ACTION} must be a float tensor of shape {want}, got {got}")
        return chunk.detach().cpu().numpy().astype(np.float32)

    def _encode(self, text: str, length: int) -> tuple[torch.Tensor, torch.Tensor]:
        key = (text, length)
        if key not in self._encoded:
            ids, n = self.tokenizer.encode_padded(text, length)
            self._encoded[key] = (torch.as_tensor(ids, dtype=torch.int64), torch.tensor(n, dtype=torch.int64))
        return self._encoded[key]

    def _observation(self, info: dict, shaping: float, steps: int, changed: bool) -> TensorDict:
        env, s = self.gym_env, keys.MAX_STAGES
        n = info["num_stages"]
        if n > s:
            raise RuntimeError(f"task {self.task_name} has {n} stages; keys.MAX_STAGES is {s}")
        out = TensorDict({}, batch_size=[])
        if self.with_state:
            out.set(keys.STATE, torch.from_numpy(env._state_vector()))
        if self.with_pixels:
            for cam, img in env.render_cameras().items():
                out.set(keys.image_key(cam), torch.from_numpy(img).permute(2, 0, 1).contiguous())
        ids, length = self._encode(info["instruction"], keys.INSTRUCTION_LEN)
        out.set(keys.INSTRUCTION, ids.clone())
        out.set(keys.INSTRUCTION_LEN_KEY, length.clone())
        if self.with_text:
            out.set(keys.INSTRUCTION_TEXT, NonTensorData(info["instruction"]))
        mask = torch.zeros(s, dtype=torch.bool)
        mask[:n] = True
        done = torch.zeros(s, dtype=torch.bool)
        done[:n] = torch.from_numpy(np.asarray(info["stages_done"]))
        out.set(keys.STAGE_MASK, mask)
        out.set(keys.STAGE_DONE, done)
        out.set(keys.STAGE_INDEX, torch.tensor(info["stage_index"], dtype=torch.int64))
        out.set(keys.STAGE_SUCCESS, torch.tensor(info["success"]))
        out.set(keys.STAGE_UNSTABLE, torch.tensor(info["unstable"]))
        out.set(keys.STAGE_CHANGED, torch.tensor(bool(changed)))
        out.set(keys.STAGE_SSR, torch.tensor(info["ssr"], dtype=torch.float32))
        out.set(keys.STAGE_SCORE, torch.tensor(info["score"], dtype=torch.float32))
        out.set(keys.STAGE_SHAPING, torch.tensor(shaping, dtype=torch.float32))
        out.set(keys.STAGE_STEPS, torch.tensor(steps, dtype=torch.int64))
        out.set(keys.STAGE_T, torch.tensor(info["t"], dtype=torch.int64))
        sub_ids, sub_len = self._encode(info["subtask"], keys.SUBTASK_LEN)
        mem_ids, mem_len = self._encode(memory_text(info["completed"]), keys.MEMORY_LEN)
        out.set(keys.TRUE_SUBTASK, sub_ids.clone())
        out.set(keys.TRUE_SUBTASK_LEN, sub_len.clone())
        out.set(keys.TRUE_MEMORY, mem_ids.clone())
        out.set(keys.TRUE_MEMORY_LEN, mem_len.clone())
        return out

    @staticmethod
    def _done(terminated: bool, truncated: bool) -> dict[str, torch.Tensor]:
        return {
            keys.TERMINATED: torch.tensor([terminated]),
            keys.TRUNCATED: torch.tensor([truncated]),
            keys.DONE: torch.tensor([terminated or truncated]),
        }


def policy_env_kwargs(policy, variant: str = "std", max_steps: int = 0) -> dict:
    """``make_torchrl_env`` keyword arguments that fit a policy (observations, chunking, tokenizer)."""
    spec = policy.policy_spec
    kw = dict(
        variant=variant,
        tokenizer=policy.tokenizer,
        text=False,
        horizon=spec.horizon,
        replan_interval=spec.replan_interval,
        obs_mode="state+pixels" if spec.cameras else "state",
        image_size=spec.image_size,
    )
    if max_steps:
        kw["max_episode_steps"] = int(max_steps)
    return kw


def set_beta(env, beta: float) -> None:
    """Sets DAgger's ``beta`` in every task env of a :func:`make_torchrl_env` env (single, serial or
    parallel: batched envs forward the call to their workers)."""
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if isinstance(base, CogWAMTorchEnv):
        base.set_beta(beta)
    elif base.is_closed:  # a closed batched env has no workers; a restart builds them from the factory
        raise RuntimeError("set_beta on a closed env")
    elif isinstance(base, SerialEnv):
        for sub in base._envs:
            sub.set_beta(beta)
    else:  # ParallelEnv forwards the method call to every worker
        base.set_beta(float(beta))


class CogWAMTorchRLEnv(TransformedEnv):
    """What :func:`make_torchrl_env` returns: the (batched) env with the semantic primer and the stage
    reward; ``tokenizer`` is the tokenizer it encodes with."""

    tokenizer: Tokenizer
    policy_spec: PolicySpec


def make_torchrl_env(
    task: str | Sequence[str],
    *,
    num_envs: int = 1,
    parallel: bool = False,
    horizon: int = 25,
    replan_interval: int = 10,
    tokenizer: Tokenizer | None = None,
    regen_cost: float = 0.0,
    dense_scale: float = 0.0,
    stale_cost: float = 0.0,
    noop_cost: float = 0.0,
    needless_cost: float = 0.0,
    late_cost: float = 0.0,
    expert_relabel: bool = False,
    beta: float = 0.0,
    mp_start_method: str | None = None,
    **make_kwargs,
) -> CogWAMTorchRLEnv:
    """A task as a TorchRL env: ``SerialEnv`` for ``num_envs > 1``, ``ParallelEnv`` with ``parallel``.

    Args:
        task: task name (:func:`cogwam_rl.envs.list_tasks`), or a list of names for a multi-task batch:
            env ``i`` runs ``task[i % len(task)]`` (every task has the same specs).
        num_envs: batch size (1 = an unbatched env; at least ``len(task)`` for a list).
        parallel: run the envs in worker processes.
        horizon: action chunk length the policy emits.
        replan_interval: actions executed per step.
        tokenizer: the tokenizer to encode with (at evaluation: the checkpoint's).
        regen_cost: reward cost per UPDATE (gate fine-tuning sets it).
        dense_scale: weight of the in-stage shaping term (0 = stage reward only).
        stale_cost: reward cost per KEEP on a stale state (see :class:`StageProgressReward`).
        noop_cost: reward cost per UPDATE that wrote the carried state back unchanged (:func:`noop_steps`).
        needless_cost: reward cost per UPDATE that no true transition asked for (:func:`oracle_errors`).
        late_cost: reward cost per KEEP while a true transition waits for its UPDATE (:func:`oracle_errors`).
        expert_relabel / beta: DAgger relabelling and mixing in every env (see :class:`CogWAMTorchEnv`;
            :func:`set_beta` changes ``beta`` later).
        mp_start_method: ``ParallelEnv`` worker start method (TorchRL's default when None; ``"spawn"``
            needs the usual ``if __name__ == "__main__":`` guard in scripts).
        **make_kwargs: ``obs_mode``, ``image_size``, ``variant``, ``text`` ... for each env.
    """
    if num_envs < 1:
        raise ValueError(f"num_envs must be >= 1, got {num_envs}")
    tasks = [task] if isinstance(task, str) else list(task)
    if not tasks:
        raise ValueError("make_torchrl_env needs at least one task")
    if len(tasks) > 1 and num_envs < len(tasks):
        raise ValueError(f"{len(tasks)} tasks need num_envs >= {len(tasks)}, got {num_envs}")
    tokenizer = tokenizer or default_tokenizer()
    factories = [
        functools.partial(
            CogWAMTorchEnv,
            tasks[i % len(tasks)],
            horizon=horizon,
            replan_interval=replan_interval,
            tokenizer=tokenizer,
            expert_relabel=expert_relabel,
            beta=beta,
            **make_kwargs,
        )
        for i in range(num_envs)
    ]
    if num_envs == 1 and not parallel:
        base: EnvBase = factories[0]()
    elif parallel:
        base = ParallelEnv(num_envs, factories, mp_start_method=mp_start_method)
    else:
        base = SerialEnv(num_envs, factories)
    env = CogWAMTorchRLEnv(base)
    env.append_transform(make_tensordict_primer(tokenizer, tuple(base.batch_size)))
    env.append_transform(
        StageProgressReward(
            regen_cost=regen_cost,
            dense_scale=dense_scale,
            stale_cost=stale_cost,
            noop_cost=noop_cost,
            needless_cost=needless_cost,
            late_cost=late_cost,
        )
    )
    env.tokenizer = tokenizer
    pixels = "pixels" in make_kwargs.get("obs_mode", "state")
    env.policy_spec = PolicySpec(
        state=state_layout_spec(),
        action_dim=ACTION_DIM,
        horizon=horizon,
        replan_interval=replan_interval,
        cameras=CAMERAS if pixels else (),
        image_size=int(make_kwargs.get("image_size", 64)),
        vocab_size=len(tokenizer),
        vocab_hash=tokenizer.hash,
    )
    return env
