"""Gate learners from Stable-Baselines3 (PPO, A2C, DQN) on :class:`~cogwam_rl.envs.GateEnv`.

SB3 trains on a ``DummyVecEnv`` of one ``GateEnv`` per task (the frozen CogWAM policy runs inside each).
The trained network is exported as a :class:`~cogwam_rl.gate_net.GateNet` (plain linear layers in
safetensors + JSON): PPO / A2C as ``mlp_extractor.policy_net`` + ``action_net`` (logits), DQN as its
``q_net`` (Q-values). SB3's own ``.zip`` holds cloudpickled objects; it is not written and never loaded.

Outputs: ``out/checkpoint/`` = the base policy with the gate spec ``sb3:gate`` and the network in
``out/checkpoint/gate/`` (``load_policy(out)`` uses it), ``out/gate/`` (the same network, for
``gate=sb3:out/gate`` with other checkpoints), ``history.jsonl`` (episode returns), ``config.yaml``.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback
from torch import nn

from cogwam_rl.atomic import write_json_atomic, write_text_atomic
from cogwam_rl.checkpoint import load_checkpoint, save_checkpoint
from cogwam_rl.config import to_yaml
from cogwam_rl.gate_net import GateNet, save_gate_net
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

from ..finetune_config import FinetuneCommon, check_common, check_costs, reward_costs
from ..runlog import History, log_row, make_logger, progress_bar

LEARNERS = ("PPO", "A2C", "DQN")


@dataclass
class SB3GateAlgo:
    """Attributes:
    learner: ``PPO``, ``A2C`` or ``DQN``.
    total_timesteps: gate decisions trained on (all envs together).
    net_arch: hidden widths of the gate network (and, for PPO/A2C, of the value network).
    learning_rate, gamma: the learner's.
    n_steps: PPO / A2C rollout length per env.
    batch_size: PPO / DQN minibatch.
    regen_cost / stale_cost / noop_cost / needless_cost / late_cost: reward costs of the ``GateEnv``.
    """

    name: str = "sb3"
    learner: str = "PPO"
    total_timesteps: int = 2048
    net_arch: list[int] = field(default_factory=lambda: [64])
    learning_rate: float = 3e-4
    gamma: float = 0.99
    n_steps: int = 128
    batch_size: int = 64
    regen_cost: float = 0.05
    stale_cost: float = 0.0
    noop_cost: float = 0.0
    needless_cost: float = 0.0
    late_cost: float = 0.0


@dataclass
class SB3GateConfig(FinetuneCommon):
    name: str = "sb3"
    algo: SB3GateAlgo = field(default_factory=SB3GateAlgo)


def export_gate(model, learner: str) -> tuple[GateNet, str]:
    """``(GateNet, output kind)`` holding the SB3 model's gate network weights (see the module docs)."""
    pol = model.policy
    if learner == "DQN":
        linears = [m for m in pol.q_net.q_net if isinstance(m, nn.Linear)]
        acts = [m for m in pol.q_net.q_net if not isinstance(m, nn.Linear)]
        output = "q_values"
    else:
        linears = [m for m in pol.mlp_extractor.policy_net if isinstance(m, nn.Linear)] + [pol.action_net]
        acts = [m for m in pol.mlp_extractor.policy_net if not isinstance(m, nn.Linear)]
        output = "logits"
    kinds = {type(a).__name__.lower() for a in acts} or {"identity"}
    if len(kinds) != 1 or not kinds <= {"tanh", "relu"} | {"identity"}:
        raise ValueError(f"cannot export a gate network with activations {sorted(kinds)}")
    sizes = [linears[0].in_features] + [lin.out_features for lin in linears]
    net = GateNet(sizes, kinds.pop())
    with torch.no_grad():
        for mine, theirs in zip(net.layers, linears, strict=True):
            mine.weight.copy_(theirs.weight.detach().cpu())
            mine.bias.copy_(theirs.bias.detach().cpu())
    return net.eval(), output


def _check(cfg: SB3GateConfig) -> None:
    check_common(cfg)
    check_costs(cfg.algo)
    if cfg.algo.learner not in LEARNERS:
        raise ValueError(f"unknown algo.learner {cfg.algo.learner!r}; valid: {', '.join(LEARNERS)}")
    if cfg.algo.total_timesteps < 1 or cfg.algo.n_steps < 1 or cfg.algo.batch_size < 1:
        raise ValueError("algo.total_timesteps, algo.n_steps and algo.batch_size must be >= 1")


class EpisodeLog(BaseCallback):
    """SB3 callback: one ``history.jsonl`` row (and logger scalars) per finished episode; moves the bar."""

    def __init__(self, history: History, logger, bar) -> None:
        super().__init__()
        self.history, self.tb, self.bar, self.count = history, logger, bar, 0

    def _on_step(self) -> bool:
        for done, info in zip(self.locals["dones"], self.locals["infos"], strict=True):
            if done:
                self.count += 1
                row = {
                    "episode": self.count,
                    "timesteps": int(self.num_timesteps),
                    "return": float(info.get("episode", {}).get("r", np.nan)),
                    "ssr": 100.0 * info["ssr"],
                    "sr": 100.0 * float(info["success"]),
                    "regen_per_episode": info["regen"],
                }
                self.history.append(row)
                log_row(self.tb, row, int(self.num_timesteps))
        if self.bar is not None:
            self.bar.n = min(self.bar.total, self.num_timesteps)
            self.bar.refresh()
        return True


def finetune(cfg: SB3GateConfig, progress: bool = True) -> dict:
    """Trains and exports an SB3 gate (module docs); returns ``{"out", "checkpoint", "gate", ...}``."""
    import stable_baselines3 as sb3
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    from cogwam_rl.envs.gate_env import GateEnv

    _check(cfg)
    a = cfg.algo
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    out = Path(cfg.out or os.path.join("runs", cfg.name))
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "config.yaml", to_yaml(cfg))
    policy = load_policy(cfg.checkpoint, seed=cfg.seed, noise_scale=cfg.noise_scale)
    base_seed = seed_for("finetune", 1000 * cfg.seed + 500)

    def factory(i: int):
        task = cfg.tasks[i]
        return lambda: Monitor(
            GateEnv(
                task,
                policy,
                variant=cfg.variant,
                max_steps=cfg.max_steps,
                **reward_costs(a),
                seed=base_seed + 100 * i,
            )
        )

    venv = DummyVecEnv([factory(i) for i in range(len(cfg.tasks))])
    kwargs: dict = dict(
        learning_rate=a.learning_rate,
        gamma=a.gamma,
        seed=cfg.seed,
        device="cpu",
        verbose=0,
        policy_kwargs={"net_arch": list(a.net_arch)},
    )
    if a.learner == "PPO":
        kwargs.update(n_steps=a.n_steps, batch_size=a.batch_size)
    elif a.learner == "A2C":
        kwargs.update(n_steps=a.n_steps)
    else:
        kwargs.update(
            batch_size=a.batch_size,
            learning_starts=min(256, a.total_timesteps // 4),
            buffer_size=max(1000, a.total_timesteps),
            train_freq=4,
            target_update_interval=250,
        )
    model = getattr(sb3, a.learner)("MlpPolicy", venv, **kwargs)
    history = History(out / "history.jsonl", keep_until=0)
    logger = make_logger(cfg.logger, out)
    bar = progress_bar(progress, a.total_timesteps, f"finetune sb3 {a.learner}", unit="step")
    episodes = EpisodeLog(history, logger, bar)
    print(f"[finetune sb3] {a.learner} on GateEnv x {len(cfg.tasks)} from {cfg.checkpoint} -> {out}")
    t0 = time.perf_counter()
    try:
        model.learn(total_timesteps=a.total_timesteps, callback=episodes)
    finally:
        if bar is not None:
            bar.close()
        venv.close()
    net, output = export_gate(model, a.learner)
    source = f"stable-baselines3 {sb3.__version__} {a.learner}"
    save_gate_net(out / "gate", net, output=output, source=source)
    # the checkpoint: the base policy (unchanged weights) whose saved gate is the exported network
    state, model_cfg, spec, tokenizer, meta = load_checkpoint(cfg.checkpoint)
    extra = {**meta.get("extra", {}), "finetune": {"algo": f"sb3:{a.learner}", "base": str(cfg.checkpoint)}}
    ckpt = save_checkpoint(
        out / "checkpoint",
        state,
        model_cfg,
        spec,
        tokenizer,
        gate="sb3:gate",
        extra=extra,
        extra_dirs={"gate": out / "gate"},
    )
    summary = {
        "out": str(out),
        "checkpoint": str(ckpt),
        "gate": str(out / "gate"),
        "episodes": episodes.count,
        "seconds": time.perf_counter() - t0,
    }
    write_json_atomic(out / "summary.json", summary)
    print(f"[finetune sb3] wrote {out}/checkpoint (gate sb3:gate), {out}/gate, history.jsonl")
    return summary
