"""PPO on the KEEP/UPDATE gate, in closed loop, with TorchRL's collector, GAE and ``ClipPPOLoss``.

Data flow of one iteration:

1. A TorchRL ``Collector`` steps a batch of task envs (``SerialEnv``, or ``ParallelEnv`` workers) with the
   frozen CogWAM policy whose gate is an :class:`~cogwam_rl.gates.ActorGate`: a ``ProbabilisticActor``
   over KEEP/UPDATE whose logits are the pretrained decision head on ``("gate", "features")``. The policy
   records the features, the decision and its log-probability; the env's :class:`StageProgressReward`
   gives stage progress minus ``regen_cost`` per UPDATE (and optionally a staleness cost, and
   ``noop_cost`` per UPDATE that wrote the carried state back unchanged, ``needless_cost`` per UPDATE that
   no true stage change asked for, ``late_cost`` per KEEP while one waits for its UPDATE).
2. ``("next", "gate", "features")`` is filled from the next step's root features (one extra batched
   ``decide`` for trajectory ends), then TorchRL's ``GAE`` (``shifted=False``, ``deactivate_vmap=True``)
   computes advantages with a value head on the same features.
3. Forced first UPDATEs (not the actor's choice) are dropped; the rest goes into a TorchRL replay buffer
   with ``SamplerWithoutReplacement``, and ``ClipPPOLoss`` re-evaluates the actor on the stored features
   (exact: the planner that made them is frozen), plus ``kl_coef`` x KL(gate || pretrained gate).
4. Budgeted variant: the per-UPDATE cost is a Lagrange multiplier moved toward a regenerations-per-episode
   budget after every iteration.

Only the decision head (``model.semantic_planner.decision_head``) and the value head train.
``out/checkpoint`` is an ordinary policy checkpoint (``load_policy(out, gate="event")`` runs the fine-tuned
head) with the value head, optimizer and schedule state beside it (``gate_trainer.safetensors`` /
``.json``) for ``resume=true``.
"""

from __future__ import annotations

import copy
import math
import os
import time
from pathlib import Path

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule
from torch import nn

from cogwam_rl import keys
from cogwam_rl.atomic import write_json_atomic, write_text_atomic
from cogwam_rl.checkpoint import load_extra, save_checkpoint
from cogwam_rl.config import to_yaml
from cogwam_rl.envs.rewards import noop_steps
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.envs.torchrl_env import policy_env_kwargs as env_kwargs
from cogwam_rl.gates import ActorGate
from cogwam_rl.policy import CogWAMPolicy, load_policy
from cogwam_rl.seeds import seed_for

from ..finetune_config import check_common, check_costs, check_resumable, fixed_settings, reward_costs
from ..runlog import History, log_row, make_logger, progress_bar, restore_trainer, trainer_state
from .config import PPOGateConfig

VALUE = "state_value"
TRAINER = "gate_trainer"
TRAINED = ("planner.decision_head",)
"""The model parameters ``ppo_gate`` trains (prefixes of ``model.state_dict()`` names) of a shared-planner
model; :func:`trained_prefixes` gives them for any model (``sem_planner.decision_head`` with
``separate_semantic``)."""


def trained_prefixes(model) -> tuple[str, ...]:
    """The state-dict prefixes ``ppo_gate`` trains in ``model``: its semantic planner's decision head."""
    return ("sem_planner.decision_head",) if model.cfg.separate_semantic else TRAINED


def make_gate_actor(policy: CogWAMPolicy):
    """The gate as a TorchRL ``ProbabilisticActor``: categorical over KEEP/UPDATE with logits
    ``decision_head(("gate", "features"))``, writing ``("gate", "decision")`` and its log-probability
    ``("gate", "log_prob")``. The head is the policy's own module (training it trains the policy)."""
    from torchrl.data import Categorical as CategoricalSpec
    from torchrl.modules import ProbabilisticActor

    head = policy.model.semantic_planner.decision_head
    module = TensorDictModule(head, in_keys=[keys.GATE_FEATURES], out_keys=[keys.GATE_LOGITS])
    return ProbabilisticActor(
        module,
        in_keys={"logits": keys.GATE_LOGITS},
        out_keys=[keys.GATE_DECISION],
        spec=CategoricalSpec(2),
        distribution_class=torch.distributions.Categorical,
        return_log_prob=True,
        log_prob_key=keys.GATE_LOG_PROB,
    )


def make_value_head(d_model: int, hidden: int):
    """``V(("gate", "features"))`` as a TorchRL ``ValueOperator`` (LayerNorm, one hidden tanh layer)."""
    from torchrl.modules import ValueOperator

    net = nn.Sequential(nn.LayerNorm(d_model), nn.Linear(d_model, hidden), nn.Tanh(), nn.Linear(hidden, 1))
    return ValueOperator(net, in_keys=[keys.GATE_FEATURES], out_keys=[VALUE])


def freeze_all_but_gate(policy: CogWAMPolicy) -> list[nn.Parameter]:
    """Sets ``requires_grad`` on the decision head only; returns its parameters."""
    trained, prefixes = [], trained_prefixes(policy.model)
    for name, p in policy.model.named_parameters():
        p.requires_grad_(name.startswith(prefixes))
        if p.requires_grad:
            trained.append(p)
    return trained


@torch.no_grad()
def temper_decision_head(policy: CogWAMPolicy, temperature: float) -> None:
    """Divides the decision head's logits by ``temperature`` (its output layer's weight and bias, in
    place) and moves the model's ``decision_threshold`` p to ``sigmoid(logit(p) / temperature)``, so that
    the ``event`` gate takes the same decisions: with two classes P(UPDATE) = sigmoid(l_U - l_K), and
    ``P >= p`` holds exactly when ``(l_U - l_K) / T >= logit(p) / T``. Only sampling gets softer."""
    _check_temperature(temperature)
    head = policy.model.semantic_planner.decision_head
    head.linear.weight.div_(temperature)
    head.linear.bias.div_(temperature)
    p = policy.cfg.decision_threshold
    policy.cfg.decision_threshold = 1.0 / (1.0 + math.exp(-math.log(p / (1.0 - p)) / temperature))
    policy.set_gate(policy.gate)


@torch.no_grad()
def fill_next_features(policy: CogWAMPolicy, data: TensorDictBase) -> None:
    """Writes ``("next", "gate", "features")`` of a ``[N, T]`` collector batch: the next step's root
    features inside a trajectory, one batched ``decide`` on the next observation at trajectory ends (done,
    or the last step of the batch)."""
    feats = data.get(keys.GATE_FEATURES)
    nxt = torch.roll(feats, shifts=-1, dims=1).clone()
    need = data.get(("next", keys.DONE)).reshape(data.batch_size).clone()
    need[:, -1] = True
    sub = data.get("next")[need].clone()
    nxt[need] = policy.decide(sub).gate_input.features.to(nxt.dtype)
    data.set(("next", *keys.GATE_FEATURES), nxt)


def batch_stats(data: TensorDictBase) -> dict:
    """Gate and episode statistics of a collector batch (episodes: those that ended in it). ``noop_share``:
    the share of the non-forced decisions that were UPDATEs writing the state back unchanged."""
    forced = data.get(keys.N_DECISIONS) == 0
    decision = data.get(keys.GATE_DECISION).float()
    done = data.get(("next", keys.DONE)).reshape(data.batch_size)
    noop = noop_steps(data).float()
    out = {
        "frames": int(data.numel()),
        "reward_mean": float(data.get(("next", keys.REWARD)).mean()),
        "update_share": float(decision[~forced].mean()) if (~forced).any() else 0.0,
        "noop_share": float(noop[~forced].mean()) if (~forced).any() else 0.0,
        "episodes": int(done.sum()),
    }
    if done.any():
        nxt = data.get("next")[done]
        out.update(
            sr=100.0 * float(nxt.get(keys.STAGE_SUCCESS).float().mean()),
            ssr=100.0 * float(nxt.get(keys.STAGE_SSR).float().mean()),
            regen_per_episode=float(nxt.get(keys.N_REGEN).float().mean()),
            decisions_per_episode=float(nxt.get(keys.N_DECISIONS).float().mean()),
        )
    return out


def kl_to_reference(logits: torch.Tensor, ref_logits: torch.Tensor) -> torch.Tensor:
    """Mean KL(softmax(logits) || softmax(ref_logits)) over the batch."""
    logp, ref = torch.log_softmax(logits, -1), torch.log_softmax(ref_logits, -1)
    return (logp.exp() * (logp - ref)).sum(-1).mean()


class LagrangeCost:
    """The per-UPDATE cost of the budgeted variant: ``lambda <- clip(lambda + lr x (regen/episode -
    budget), 0, max)`` (dual ascent on ``E[regenerations per episode] <= budget``)."""

    def __init__(self, budget: float, lr: float, start: float, maximum: float) -> None:
        if budget <= 0:
            raise ValueError(f"budget must be > 0, got {budget}")
        self.budget, self.lr, self.value, self.maximum = (
            float(budget),
            float(lr),
            float(start),
            float(maximum),
        )

    def update(self, regen_per_episode: float) -> float:
        self.value = min(self.maximum, max(0.0, self.value + self.lr * (regen_per_episode - self.budget)))
        return self.value


def regen_estimate(stats: dict, mean_decisions: float) -> float:
    """Regenerations per episode of a batch: measured on its finished episodes, else the UPDATE share
    times the mean episode length in decisions (+ the forced first UPDATE)."""
    if stats.get("episodes", 0) and "regen_per_episode" in stats:
        return stats["regen_per_episode"]
    return 1.0 + stats["update_share"] * max(0.0, mean_decisions - 1.0)


def run_folder(cfg: PPOGateConfig) -> Path:
    return Path(cfg.out or os.path.join("runs", cfg.name))


def _check_config(cfg: PPOGateConfig) -> None:
    a = cfg.algo
    check_common(cfg)
    ints = {"iterations": a.iterations, "num_envs": a.num_envs, "epochs": a.epochs, "minibatch": a.minibatch}
    bad = [f"{k}={v}" for k, v in ints.items() if v < 1]
    if bad:
        raise ValueError(f"algo.{', algo.'.join(bad)}: must be >= 1")
    if a.num_envs < len(cfg.tasks):
        raise ValueError(
            f"algo.num_envs={a.num_envs} must be >= the {len(cfg.tasks)} tasks (one env per task)"
        )
    if a.frames_per_batch % a.num_envs or a.frames_per_batch < a.num_envs:
        raise ValueError(
            f"algo.frames_per_batch={a.frames_per_batch} must be a positive multiple of "
            f"algo.num_envs={a.num_envs}"
        )
    check_costs(a, extra=("budget", "kl_coef"))
    _check_temperature(a.temperature)


def _check_temperature(temperature: float) -> None:
    if not temperature > 0.0 or not math.isfinite(temperature):
        raise ValueError(f"algo.temperature={temperature}: must be a finite number > 0")


def _fixed(cfg: PPOGateConfig) -> dict:
    return fixed_settings(cfg, cfg.algo)


def _save(out: Path, policy, critic, opt, it: int, cost: float, cfg: PPOGateConfig, mean_dec: float) -> None:
    tensors, meta = trainer_state(opt, policy.generator)
    tensors.update({f"value.{k}": v for k, v in critic.state_dict().items()})
    meta.update(iteration=it, regen_cost=cost, mean_decisions=mean_dec, fixed=_fixed(cfg))
    info = {
        "algo": cfg.algo.name,
        "base": str(cfg.checkpoint),
        "iteration": it,
        "trained": list(trained_prefixes(policy.model)),
        "regen_cost": cost,
        "budget": cfg.algo.budget,
        "tasks": cfg.tasks,
    }
    save_checkpoint(
        out / "checkpoint",
        policy.model.state_dict(),
        policy.cfg,
        policy.policy_spec,
        policy.tokenizer,
        gate="event",
        extra={"finetune": info},
        extra_tensors={TRAINER: tensors},
        extra_json={TRAINER: meta},
    )


def _resume(out: Path, policy, critic, opt, cfg: PPOGateConfig) -> tuple[int, float, float]:
    folder = out / "checkpoint"
    tensors, meta = load_extra(folder, TRAINER)
    if not meta:
        raise FileNotFoundError(f"resume=true but {folder} holds no {TRAINER}.json (not a ppo_gate run)")
    check_resumable(meta.get("fixed"), cfg, cfg.algo, folder)
    trained = load_policy(folder)
    policy.model.load_state_dict(trained.model.state_dict())
    critic.load_state_dict({k[len("value.") :]: v for k, v in tensors.items() if k.startswith("value.")})
    restore_trainer(opt, policy.generator, tensors, meta)
    return int(meta["iteration"]), float(meta["regen_cost"]), float(meta["mean_decisions"])


def finetune(cfg: PPOGateConfig, progress: bool = True) -> dict:
    """Runs ``ppo_gate`` (see the module docs); returns ``{"out", "checkpoint", "history", "seconds"}``."""
    from torchrl.collectors import Collector
    from torchrl.data import LazyTensorStorage, ReplayBuffer
    from torchrl.data.replay_buffers import SamplerWithoutReplacement
    from torchrl.envs.utils import ExplorationType
    from torchrl.objectives import ClipPPOLoss
    from torchrl.objectives.value import GAE

    _check_config(cfg)
    a = cfg.algo
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    out = run_folder(cfg)
    out.mkdir(parents=True, exist_ok=True)
    policy = load_policy(cfg.checkpoint, seed=cfg.seed, noise_scale=cfg.noise_scale)
    if not policy.cfg.semantic:
        raise ValueError(
            f"{cfg.checkpoint} has no Semantic State (semantic=false): there is no gate to train"
        )
    if a.temperature != 1.0:  # before the KL reference is taken, and before a resume loads its head
        temper_decision_head(policy, a.temperature)
    reference = copy.deepcopy(policy.model.semantic_planner.decision_head).requires_grad_(False)
    trained = freeze_all_but_gate(policy)
    actor = make_gate_actor(policy)
    critic = make_value_head(policy.cfg.d_model, a.value_hidden)
    opt = torch.optim.Adam(
        [{"params": trained, "lr": a.lr}, {"params": critic.parameters(), "lr": a.value_lr}]
    )
    start, cost, mean_dec = 0, float(a.regen_cost), 0.0
    if cfg.resume and (out / "checkpoint" / f"{TRAINER}.json").is_file():
        start, cost, mean_dec = _resume(out, policy, critic, opt, cfg)
    write_text_atomic(out / "config.yaml", to_yaml(cfg))
    lagrange = LagrangeCost(a.budget, a.lagrange_lr, cost, a.lagrange_max) if a.budget > 0 else None

    env = make_torchrl_env(
        cfg.tasks,
        num_envs=a.num_envs,
        parallel=a.parallel,
        **(reward_costs(a) | {"regen_cost": cost}),  # a resumed budgeted run restores its multiplier
        dense_scale=a.dense_scale,
        **env_kwargs(policy, cfg.variant, cfg.max_steps),
    )
    reward_tf = env.transform[-1]
    policy.set_gate(ActorGate(actor, spec=a.name))
    remaining = a.iterations - start
    history = History(out / "history.jsonl", keep_until=start)
    logger = make_logger(cfg.logger, out)
    print(
        f"[finetune {a.name}] {cfg.checkpoint} -> {out} ({remaining} iterations x {a.frames_per_batch} steps)"
    )
    if remaining <= 0:
        env.close()
        return {
            "out": str(out),
            "checkpoint": str(out / "checkpoint"),
            "history": history.rows,
            "seconds": 0.0,
        }

    gae = GAE(gamma=a.gamma, lmbda=a.lmbda, value_network=critic, shifted=False, deactivate_vmap=True)
    loss_module = ClipPPOLoss(
        actor,
        critic,
        clip_epsilon=a.clip_epsilon,
        entropy_coeff=a.entropy_coeff,
        critic_coeff=a.critic_coeff,
        normalize_advantage=True,
    )
    loss_module.set_keys(action=keys.GATE_DECISION, sample_log_prob=keys.GATE_LOG_PROB, value=VALUE)
    buffer = ReplayBuffer(
        storage=LazyTensorStorage(a.frames_per_batch),
        sampler=SamplerWithoutReplacement(),
        batch_size=a.minibatch,
    )
    collector = Collector(
        env,
        policy,
        frames_per_batch=a.frames_per_batch,
        total_frames=a.frames_per_batch * remaining,
        exploration_type=ExplorationType.RANDOM,
        split_trajs=False,
        auto_register_policy_transforms=False,  # the env already holds the semantic primer
    )
    collector.set_seed(seed_for("finetune", 1000 * cfg.seed + start))
    bar = progress_bar(progress, a.iterations, f"finetune {a.name}", initial=start)
    t0 = time.perf_counter()
    it, seen = start, {"needless": 0, "late": 0}
    try:
        for data in collector:
            it += 1
            t_collect = time.perf_counter()
            stats = batch_stats(data)
            later = int((data.get(keys.N_DECISIONS) > 0).sum())
            for kind in (k for k in seen if getattr(a, f"{k}_cost")):  # the reward's own counts, which
                total = getattr(reward_tf, f"{kind}_total")  # carry each env's last UPDATE across batches
                stats[f"{kind}_share"], seen[kind] = (total - seen[kind]) / max(1, later), total
            if "decisions_per_episode" in stats:
                mean_dec = (
                    stats["decisions_per_episode"]
                    if not mean_dec
                    else 0.8 * mean_dec + 0.2 * stats["decisions_per_episode"]
                )
            fill_next_features(policy, data)
            with torch.no_grad():
                gae(data)
            flat = data.reshape(-1)
            flat = flat[flat.get(keys.N_DECISIONS) > 0]  # forced first UPDATEs are not the actor's choice
            buffer.empty()
            buffer.extend(flat.select(*_loss_keys()))
            losses = _update(
                loss_module, policy.model.semantic_planner.decision_head, reference, buffer, opt, a, len(flat)
            )
            if lagrange is not None:
                cost = lagrange.update(regen_estimate(stats, mean_dec or 36.0))
                reward_tf.regen_cost = cost
            row = {
                "iteration": it,
                **stats,
                **losses,
                "regen_cost": cost,
                "seconds": time.perf_counter() - t0,
                "update_seconds": time.perf_counter() - t_collect,
            }
            history.append(row)
            log_row(logger, row, it)
            if it % a.checkpoint_every == 0 and it < a.iterations:  # the last one is written below
                _save(out, policy, critic, opt, it, cost, cfg, mean_dec)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(
                    upd=f"{stats['update_share']:.2f}",
                    regen=f"{stats.get('regen_per_episode', float('nan')):.1f}",
                    ssr=f"{stats.get('ssr', float('nan')):.0f}",
                    cost=f"{cost:.3f}",
                )
    finally:
        collector.shutdown()
        if bar is not None:
            bar.close()
        if not env.is_closed:
            env.close()
    _save(out, policy, critic, opt, it, cost, cfg, mean_dec)
    from .plots import plot_finetune

    plot_finetune(history.rows, out / "plots" / "finetune.png")
    summary = {
        "out": str(out),
        "checkpoint": str(out / "checkpoint"),
        "history": history.rows,
        "seconds": time.perf_counter() - t0,
    }
    write_json_atomic(out / "summary.json", {k: v for k, v in summary.items() if k != "history"})
    print(f"[finetune {a.name}] wrote {out}/checkpoint, history.jsonl, plots/finetune.png")
    return summary


def _loss_keys() -> list:
    return [
        keys.GATE_FEATURES,
        keys.GATE_DECISION,
        keys.GATE_LOG_PROB,
        "advantage",
        "value_target",
        VALUE,
    ]


def _update(loss_module, head, reference, buffer, opt, a, n: int) -> dict:
    """``epochs`` passes of minibatches; returns the mean of each loss term."""
    sums: dict[str, float] = {}
    count = 0
    params = [p for g in opt.param_groups for p in g["params"]]
    for _ in range(a.epochs):
        for _ in range(max(1, n // a.minibatch)):
            batch = buffer.sample()
            out = loss_module(batch)
            features = batch.get(keys.GATE_FEATURES)
            kl = kl_to_reference(head(features), reference(features))
            total = out["loss_objective"] + out["loss_critic"] + out["loss_entropy"] + a.kl_coef * kl
            opt.zero_grad()
            total.backward()
            grad_norm = torch.nn.utils.clip_grad_norm_(params, a.max_grad_norm)
            opt.step()
            terms = {
                "loss_objective": out["loss_objective"],
                "loss_critic": out["loss_critic"],
                "loss_entropy": out["loss_entropy"],
                "entropy": out["entropy"],
                "clip_fraction": out["clip_fraction"],
                "kl_ref": kl,
                "grad_norm": grad_norm,
            }
            for k, v in terms.items():
                sums[k] = sums.get(k, 0.0) + float(v.detach().mean())
            count += 1
    return {k: v / max(1, count) for k, v in sums.items()}
