"""The KEEP/UPDATE gate as a gymnasium env, for gate learners outside TorchRL (Stable-Baselines3).

One env step is one replanning step of a task: the action (``Discrete(2)``: 0 KEEP, 1 UPDATE) is the
gate's decision, the frozen CogWAM policy regenerates the Semantic State on UPDATE and executes its action
chunk inside, and the observation is the decision features of the next replanning step (the decision
slot's features, ``("gate", "features")``, that the decision head reads). The first decision of an
episode is a forced UPDATE whatever the action (there is no state to keep); ``info["forced"]`` says so.

Reward: :class:`~cogwam_rl.envs.rewards.StageProgressReward`, i.e. +1 per newly completed stage, +1 on
success, minus ``regen_cost`` per UPDATE (and ``stale_cost`` per KEEP on a stale state, ``noop_cost`` per
UPDATE that wrote the carried state back unchanged, ``needless_cost`` per UPDATE that no true transition
asked for, ``late_cost`` per KEEP while one waits for its UPDATE).
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import torch

from cogwam_rl import keys


class GateEnv(gym.Env):
    """Args:
    task: task name.
    checkpoint: the policy (run folder, checkpoint folder, or a loaded ``CogWAMPolicy``).
    variant: task variant.
    max_steps: control-step limit of an episode (0 = the task's).
    regen_cost / stale_cost / noop_cost / needless_cost / late_cost: reward costs (see the module docs).
    seed: seed of the first reset when ``reset`` gets none.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        task: str,
        checkpoint,
        *,
        variant: str = "std",
        max_steps: int = 0,
        regen_cost: float = 0.05,
        stale_cost: float = 0.0,
        noop_cost: float = 0.0,
        needless_cost: float = 0.0,
        late_cost: float = 0.0,
        seed: int | None = None,
    ) -> None:
        from cogwam_rl.policy import CogWAMPolicy, load_policy

        from .torchrl_env import make_torchrl_env, policy_env_kwargs

        super().__init__()
        self.policy = checkpoint if isinstance(checkpoint, CogWAMPolicy) else load_policy(checkpoint)
        if not self.policy.cfg.semantic:
            raise ValueError("GateEnv needs a model with a Semantic State (semantic=false has no gate)")
        self.policy.eval()
        self.task = task
        self.env = make_torchrl_env(
            task,
            regen_cost=regen_cost,
            stale_cost=stale_cost,
            noop_cost=noop_cost,
            needless_cost=needless_cost,
            late_cost=late_cost,
            **policy_env_kwargs(self.policy, variant, max_steps),
        )
        d = self.policy.cfg.d_model
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(d,), dtype=np.float32)
        self.action_space = gym.spaces.Discrete(2)
        self._seed = seed
        self._td = None
        self._decision = None

    def _observe(self) -> np.ndarray:
        with torch.no_grad():
            self._flat = self._td.unsqueeze(0)
            self._decision = self.policy.decide(self._flat)
        return self._decision.gate_input.features[0].numpy().astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        seed = seed if seed is not None else self._seed
        self._seed = None
        if seed is None:
            seed = int(self.np_random.integers(0, 2**31 - 1))
        self.policy.generator.manual_seed(int(seed))
        self._td = self.env.reset(seed=int(seed))
        return self._observe(), {"forced": True}

    def step(self, action):
        if self._td is None:
            raise RuntimeError("call reset() before step()")
        a = int(np.asarray(action).reshape(()))
        if a not in (0, 1):
            raise ValueError(f"GateEnv action must be 0 (KEEP) or 1 (UPDATE), got {action!r}")
        forced = int(self._td.get(keys.N_DECISIONS)) == 0
        update = torch.tensor([bool(a) or forced])
        with torch.no_grad():
            self.policy.act(self._flat, self._decision, update)
        out = self.env.step(self._flat.squeeze(0))
        nxt = out.get("next")
        reward = float(nxt.get(keys.REWARD))
        terminated, truncated = bool(nxt.get(keys.TERMINATED)), bool(nxt.get(keys.TRUNCATED))
        info = {
            "forced": forced,
            "update": bool(update),
            "ssr": float(nxt.get(keys.STAGE_SSR)),
            "success": bool(nxt.get(keys.STAGE_SUCCESS)),
            "regen": int(nxt.get(keys.N_REGEN)),
        }
        self._td = nxt.exclude(keys.REWARD)  # the next root, as TorchRL's step_mdp makes it
        obs = self._observe()
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        if not self.env.is_closed:
            self.env.close()
