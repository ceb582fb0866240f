"""Configuration of ``cogwam-rl finetune algo=ppo_gate`` (``configs/algo/ppo_gate.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..finetune_config import FinetuneCommon


@dataclass
class PPOGateAlgo:
    """PPO on the KEEP/UPDATE gate (only the decision head and a value head train).

    Attributes:
        iterations: collection + update rounds.
        num_envs: envs stepped side by side (one batched policy call per replanning step).
        frames_per_batch: replanning steps collected per iteration, all envs together (a multiple of
            ``num_envs``).
        epochs / minibatch: PPO passes over each batch and their minibatch size
            (``SamplerWithoutReplacement``).
        lr / value_lr: learning rates of the decision head and of the value head.
        clip_epsilon, gamma, lmbda, entropy_coeff, critic_coeff, max_grad_norm: PPO / GAE settings.
        kl_coef: weight of KL(gate || pretrained gate) on the stored features (keeps the gate from
            collapsing to always-KEEP or always-UPDATE).
        value_hidden: width of the value head's hidden layer.
        temperature: > 1 softens the pretrained decision head before training (its logits divided by
            it, :func:`~cogwam_rl.algos.ppo_gate.temper_decision_head`), so that on-policy sampling
            explores a gate that imitation left almost deterministic; the event gate's decisions are
            unchanged by it (the saved ``decision_threshold`` moves with the logits) and the KL
            reference is the softened head. 1 = off.
        regen_cost: reward cost per UPDATE (the fixed-cost variant).
        stale_cost: reward cost per KEEP on a stale state (0 = off).
        noop_cost: reward cost per UPDATE that wrote the carried state back unchanged, a regeneration that
            changed nothing (0 = off; :func:`cogwam_rl.envs.rewards.noop_steps`). Unlike
            ``regen_cost`` it spares the UPDATEs that change the state.
        needless_cost: reward cost per UPDATE that no true transition asked for: neither the forced
            first one nor the first since the sim's true stage count changed (0 = off;
            :func:`cogwam_rl.envs.rewards.oracle_errors`, the evaluation's ``needless_per_episode``).
        late_cost: reward cost per KEEP while a true stage change waits for its UPDATE, one per tick of the
            transition delay (0 = off; :func:`~cogwam_rl.envs.rewards.oracle_errors`). With
            ``needless_cost`` it rewards the ``oracle`` gate's decisions. Both read privileged sim truth,
            like ``stale_cost``.
        dense_scale: weight of the in-stage shaping reward (0 = stage progress only).
        budget: > 0 turns on the budgeted variant: a target of regenerations per episode, enforced by a
            Lagrange multiplier that replaces ``regen_cost`` (``lambda += lagrange_lr x (regen/episode -
            budget)``, clipped to ``[0, lagrange_max]``, starting at ``regen_cost``).
        parallel: envs in ``ParallelEnv`` worker processes instead of one ``SerialEnv``.
        checkpoint_every: iterations between checkpoints (the last one is always written).
    """

    name: str = "ppo_gate"
    iterations: int = 40
    num_envs: int = 10
    frames_per_batch: int = 360
    epochs: int = 4
    minibatch: int = 64
    lr: float = 3e-4
    value_lr: float = 1e-3
    clip_epsilon: float = 0.2
    gamma: float = 0.99
    lmbda: float = 0.95
    entropy_coeff: float = 0.01
    critic_coeff: float = 0.5
    max_grad_norm: float = 1.0
    kl_coef: float = 0.1
    value_hidden: int = 64
    temperature: float = 1.0
    regen_cost: float = 0.05
    stale_cost: float = 0.0
    noop_cost: float = 0.0
    needless_cost: float = 0.0
    late_cost: float = 0.0
    dense_scale: float = 0.0
    budget: float = 0.0
    lagrange_lr: float = 0.05
    lagrange_max: float = 2.0
    parallel: bool = False
    checkpoint_every: int = 5


@dataclass
class PPOGateConfig(FinetuneCommon):
    name: str = "ppo_gate"
    algo: PPOGateAlgo = field(default_factory=PPOGateAlgo)
