"""On-policy correction of scheduled-sampling exposure: DAgger over the Semantic State.

Data flow of one iteration ``k``:

1. A TorchRL ``Collector`` rolls out the policy with its own gate and predicted states over
   ``expert_relabel`` task envs (:func:`~cogwam_rl.envs.torchrl_env.make_torchrl_env`): every observation
   carries the scripted expert's chunk from that state (rolled out on a snapshot and restored), and with
   probability ``beta_k`` the env executes it instead of the policy's (DAgger's mixing).
2. Every visited decision point becomes a sample (:mod:`.samples`): the observation, the state the policy
   carried before (``S_{t-}``) and after its decision, the env's true state, the labels
   :func:`cogwam_rl.labels.relabel` derives from them, and the expert's chunk as the action target.
3. The samples join a TorchRL replay buffer; each optimisation step draws ``online_ratio`` of its batch
   from it and the rest from demonstrations converted to the same schema. The action (and world) branch
   is conditioned on the visited, predicted state on a ``rho_k`` share of the on-policy rows (the true state
   elsewhere); the semantic head is trained on ``S_{t-}`` with the true labels. Loss: the imitation
   objective of ``cogwam-rl pretrain`` (``algo.train=decision``: the decision cross-entropy alone).

The on-policy decision targets are ``algo.decision_labels``: ``state`` (UPDATE where the carried state is
not the true one) or ``stage`` (the ``oracle`` gate's decision from the policy's own history,
:class:`~.samples.StageLabels`); ``algo.train`` picks the parameters that learn (:func:`trained_parameters`).

Logged per iteration: beta, rho, closed-loop semantic accuracy and SR / SSR of the collected episodes,
the gate's agreement with the ``oracle`` gate's decisions, the share of expert-executed steps, the
on-policy share of the training rows, the losses.
``out/checkpoint`` loads with ``load_policy`` (gate ``event``); ``resume=true`` continues from it (model,
optimizer, iteration and the on-policy buffer, stored beside it).
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

import torch

from cogwam_rl import keys
from cogwam_rl.atomic import atomic_dir, write_json_atomic, write_text_atomic
from cogwam_rl.checkpoint import load_extra, save_checkpoint
from cogwam_rl.config import to_yaml
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.envs import list_tasks
from cogwam_rl.envs.demos import check_demo_versions
from cogwam_rl.envs.torchrl_env import make_torchrl_env, set_beta
from cogwam_rl.envs.torchrl_env import policy_env_kwargs as env_kwargs
from cogwam_rl.graft import freeze_all_but_semantic_path
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for
from cogwam_rl.semantic_state import subtask_matches

from ..bc.objective import decision_loss, total_loss, trim_padding
from ..finetune_config import check_common, check_resumable, fixed_settings
from ..runlog import History, log_row, make_logger, progress_bar, restore_trainer, trainer_state
from .config import ExposureConfig
from .samples import MixedReplay, StageLabels, offline_samples, onpolicy_samples, training_views
from .schedules import BETA_KINDS, RHO_KINDS, beta_at, rho_for

TRAINER = "exposure_trainer"
TRAIN_KINDS = ("all", "semantic", "decision")
LABEL_KINDS = ("state", "stage")


def _check_train(train: str) -> None:
    if train not in TRAIN_KINDS:
        raise ValueError(f"unknown algo.train {train!r}; valid: {', '.join(TRAIN_KINDS)}")


def trained_parameters(model, train: str) -> list[torch.nn.Parameter]:
    """The parameters ``algo.train`` names: ``all`` = every trainable parameter but the frozen teacher's,
    ``semantic`` = :data:`cogwam_rl.graft.SEMANTIC_PATH` (``separate_semantic`` models only: otherwise the
    semantic path is the action path too), ``decision`` = the decision head of the planner the gate reads
    (any model: the head feeds nothing else); ``requires_grad`` is switched off elsewhere."""
    _check_train(train)
    if train == "semantic":
        freeze_all_but_semantic_path(model, "algo.train=semantic")
    elif train == "decision":
        head = {id(p) for p in model.semantic_planner.decision_head.parameters()}
        for p in model.parameters():
            p.requires_grad_(id(p) in head)
    return [p for n, p in model.named_parameters() if p.requires_grad and not n.startswith("teacher.")]


def collection_stats(data, oracle: tuple[torch.Tensor, torch.Tensor] | None = None) -> dict:
    """Closed-loop semantic accuracy (the subtask after the decision equals the true one, per replanning
    step, in percent), the expert-executed share, the UPDATE share, SR / SSR of the episodes that ended and,
    given ``oracle`` (:class:`~.samples.StageLabels`' ``(labels, valid)`` of the batch), the share of the
    later decisions equal to the ``oracle`` gate's (``oracle_agree``, percent), its UPDATE share, and the
    shares of late KEEPs and needless UPDATEs against it (:func:`cogwam_rl.envs.rewards.oracle_errors`)."""
    same = subtask_matches(
        data.get(("next", *keys.SEM_SUBTASK)),
        data.get(("next", *keys.SEM_SUBTASK_LEN)),
        data.get(keys.TRUE_SUBTASK),
        data.get(keys.TRUE_SUBTASK_LEN),
    )
    done = data.get(("next", keys.DONE)).reshape(data.batch_size)
    out = {
        "sem_acc": 100.0 * float(same.float().mean()),
        "expert_executed": float(data.get(("next", *keys.EXPERT_EXECUTED)).float().mean()),
        "update_share": float(data.get(keys.GATE_DECISION).float().mean()),
        "episodes": int(done.sum()),
    }
    if oracle is not None:
        valid = oracle[1] & (data.get(keys.N_DECISIONS) > 0)
        if valid.any():
            labels, taken = oracle[0][valid], data.get(keys.GATE_DECISION)[valid]
            out["oracle_agree"] = 100.0 * float((taken == labels).float().mean())
            out["oracle_update_share"] = float(labels.float().mean())
            out["late_share"] = float(((taken == keys.KEEP) & (labels == keys.UPDATE)).float().mean())
            out["needless_share"] = float(((taken == keys.UPDATE) & (labels == keys.KEEP)).float().mean())
    if done.any():
        nxt = data.get("next")[done]
        out["sr"] = 100.0 * float(nxt.get(keys.STAGE_SUCCESS).float().mean())
        out["ssr"] = 100.0 * float(nxt.get(keys.STAGE_SSR).float().mean())
    return out


def demo_tasks(cfg: ExposureConfig) -> list[str]:
    """The tasks whose demonstrations fill the offline share: ``algo.demo_tasks``, else ``tasks``."""
    return list(cfg.algo.demo_tasks or cfg.tasks)


def demo_folders(cfg: ExposureConfig, progress: bool) -> list[Path]:
    """``algo.data``, or demonstrations of :func:`demo_tasks` generated (and reused) as ``pretrain``
    does."""
    from ..bc.config import PretrainConfig
    from ..bc.train import dataset_folders

    pre = PretrainConfig(
        data=list(cfg.algo.data),
        tasks=demo_tasks(cfg),
        variants=[cfg.variant],
        demo_episodes=cfg.algo.demo_episodes,
        demo_noise=cfg.algo.demo_noise,
    )
    return dataset_folders(pre, progress)


def offline_demos(cfg: ExposureConfig, progress: bool = True) -> DemoDataset:
    """The training episodes of :func:`demo_tasks` over every demonstration folder (versions checked)."""
    tasks = demo_tasks(cfg)
    folders = demo_folders(cfg, progress)
    for folder in folders:
        check_demo_versions(folder, tasks)
    return DemoDataset.concat([DemoDataset(p, "train", tasks=tasks) for p in folders])


def _check(cfg: ExposureConfig) -> None:
    a = cfg.algo
    check_common(cfg)
    valid = list_tasks()
    unknown = [t for t in a.demo_tasks if t not in valid]
    if unknown:
        raise ValueError(f"unknown algo.demo_tasks {unknown}; valid tasks: {', '.join(valid)}")
    if a.beta_schedule not in BETA_KINDS:
        raise ValueError(f"unknown algo.beta_schedule {a.beta_schedule!r}; valid: {', '.join(BETA_KINDS)}")
    if a.rho_schedule not in RHO_KINDS:
        raise ValueError(f"unknown algo.rho_schedule {a.rho_schedule!r}; valid: {', '.join(RHO_KINDS)}")
    _check_train(a.train)
    if a.decision_labels not in LABEL_KINDS:
        valid = ", ".join(LABEL_KINDS)
        raise ValueError(f"unknown algo.decision_labels {a.decision_labels!r}; valid: {valid}")
    for name in ("iterations", "num_envs", "updates", "batch_size", "buffer_size", "offline_samples"):
        if getattr(a, name) < 1:
            raise ValueError(f"algo.{name} must be >= 1, got {getattr(a, name)}")
    if a.num_envs < len(cfg.tasks):
        raise ValueError(f"algo.num_envs={a.num_envs} must be >= the {len(cfg.tasks)} tasks")
    if a.frames_per_batch % a.num_envs or a.frames_per_batch < a.num_envs:
        raise ValueError(f"algo.frames_per_batch={a.frames_per_batch} must be a multiple of algo.num_envs")
    for name in ("beta", "beta_end", "rho", "rho_lo", "rho_hi", "online_ratio"):
        if not 0.0 <= getattr(a, name) <= 1.0:
            raise ValueError(f"algo.{name} must be in [0, 1], got {getattr(a, name)}")


def _fixed(cfg: ExposureConfig) -> dict:
    return fixed_settings(cfg, cfg.algo)


def _save(out: Path, policy, opt, generator, it: int, last: dict, buffer, cfg: ExposureConfig) -> None:
    tensors, meta = trainer_state(opt, generator)
    meta.update(iteration=it, last=last, fixed=_fixed(cfg))
    info = {"algo": "exposure", "base": str(cfg.checkpoint), "iteration": it, "tasks": cfg.tasks}
    info |= {"demo_tasks": demo_tasks(cfg)}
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
    with atomic_dir(out / "onpolicy_buffer") as tmp:
        buffer.online.dumps(tmp)


def finetune(cfg: ExposureConfig, progress: bool = True) -> dict:
    """Runs ``exposure`` (module docs); returns ``{"out", "checkpoint", "history", "seconds"}``."""
    from torchrl.collectors import Collector

    _check(cfg)
    a = cfg.algo
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    generator = torch.Generator().manual_seed(cfg.seed)
    out = Path(cfg.out or os.path.join("runs", cfg.name))
    out.mkdir(parents=True, exist_ok=True)
    policy = load_policy(cfg.checkpoint, seed=cfg.seed, noise_scale=cfg.noise_scale)
    if not policy.cfg.semantic:
        raise ValueError(f"{cfg.checkpoint} has no Semantic State (semantic=false): nothing to expose")
    demos = offline_demos(cfg, progress)
    spec = BatchSpec(horizon=policy.cfg.horizon)
    buffer = MixedReplay(
        offline_samples(demos, a.offline_samples, spec, generator), a.buffer_size, a.online_ratio
    )
    params = trained_parameters(policy.model, a.train)
    opt = torch.optim.AdamW(params, lr=a.lr, betas=(0.9, 0.95), eps=1e-8, weight_decay=a.weight_decay)
    start, last = 0, {}
    if cfg.resume and (out / "checkpoint" / f"{TRAINER}.json").is_file():
        start, last = _resume(out, policy, opt, generator, buffer, cfg)
    write_text_atomic(out / "config.yaml", to_yaml(cfg))
    history = History(out / "history.jsonl", keep_until=start)
    logger = make_logger(cfg.logger, out)
    remaining = a.iterations - start
    print(
        f"[finetune exposure] {cfg.checkpoint} -> {out} ({remaining} iterations x {a.frames_per_batch} steps)"
    )
    if demos.tasks != sorted(cfg.tasks):
        rolled, shown = ", ".join(cfg.tasks), ", ".join(demos.tasks)
        print(f"[finetune exposure] rollouts on {rolled}; demonstrations of {shown}")
    if remaining <= 0:
        return {
            "out": str(out),
            "checkpoint": str(out / "checkpoint"),
            "history": history.rows,
            "seconds": 0.0,
        }
    env = make_torchrl_env(
        cfg.tasks,
        num_envs=a.num_envs,
        expert_relabel=True,
        beta=_beta(cfg, start, last),
        **env_kwargs(policy, cfg.variant, cfg.max_steps),
    )
    collector = Collector(
        env,
        policy,
        frames_per_batch=a.frames_per_batch,
        total_frames=a.frames_per_batch * remaining,
        split_trajs=False,
        auto_register_policy_transforms=False,
    )
    collector.set_seed(seed_for("finetune", 1000 * cfg.seed + 700 + start))
    bar = progress_bar(progress, a.iterations, "finetune exposure", initial=start)
    t0 = time.perf_counter()
    it = start
    stage_labels = StageLabels()
    try:
        for data in collector:
            beta = _beta(cfg, it, last)
            rho = rho_for(
                a.rho_schedule,
                it,
                a.iterations,
                value=a.rho,
                lo=a.rho_lo,
                hi=a.rho_hi,
                sem_acc=last.get("sem_acc"),
            )
            it += 1
            oracle = stage_labels(data)
            stats = collection_stats(data, oracle)
            labels = oracle if a.decision_labels == "stage" else None
            buffer.extend(onpolicy_samples(data, policy.tokenizer, labels))
            losses = _train(policy, buffer, opt, params, a, rho, generator)
            row = {
                "iteration": it,
                "beta": beta,
                "rho": rho,
                **stats,
                **losses,
                "onpolicy_buffer": len(buffer.online),
                "seconds": time.perf_counter() - t0,
            }
            history.append(row)
            log_row(logger, row, it)
            last = {k: row[k] for k in ("sem_acc", "ssr") if k in row}
            if it < a.iterations:
                set_beta(env, _beta(cfg, it, last))  # for the next collection
            if it % a.checkpoint_every == 0 and it < a.iterations:  # the last one is written below
                _save(out, policy, opt, generator, it, last, buffer, cfg)
            if bar is not None:
                bar.update(1)
                bar.set_postfix(
                    beta=f"{beta:.2f}",
                    rho=f"{rho:.2f}",
                    sem=f"{stats['sem_acc']:.0f}",
                    loss=f"{losses['total']:.3f}",
                )
    finally:
        collector.shutdown()
        if bar is not None:
            bar.close()
    policy.model.eval()
    _save(out, policy, opt, generator, it, last, buffer, cfg)
    from .plots import plot_exposure

    plot_exposure(history.rows, out / "plots" / "exposure.png")
    summary = {"out": str(out), "checkpoint": str(out / "checkpoint"), "seconds": time.perf_counter() - t0}
    write_json_atomic(out / "summary.json", summary)
    print(f"[finetune exposure] wrote {out}/checkpoint, history.jsonl, plots/exposure.png")
    return {**summary, "history": history.rows}


def _beta(cfg: ExposureConfig, k: int, last: dict) -> float:
    a = cfg.algo
    return beta_at(
        a.beta_schedule,
        k,
        a.iterations,
        start=a.beta,
        end=a.beta_end,
        decay=a.beta_decay,
        ssr=last.get("ssr"),
    )


def _train(policy, buffer: MixedReplay, opt, params, a, rho: float, generator) -> dict:
    model = policy.model
    head_only = a.train == "decision"  # the head reads the features inference computes: no dropout
    model.train(not head_only)
    model.teacher.eval()
    sums: dict[str, float] = {}
    objective = replace(a.objective)
    for _ in range(a.updates):
        batch = buffer.sample(a.batch_size)
        phys, sem, exposed = training_views(batch, rho, generator)
        if head_only:
            loss = decision_loss(model, trim_padding(sem))
            parts = {"decision": float(loss.detach()), "total": float(loss.detach())}
        else:
            loss, parts = total_loss(model, trim_padding(phys), trim_padding(sem), objective, generator)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(params, a.clip_norm)
        opt.step()
        parts["onpolicy_share"] = float(batch.get("onpolicy").float().mean())
        parts["exposed_share"] = float(exposed.float().mean())
        for k, v in parts.items():
            sums[k] = sums.get(k, 0.0) + v
    model.eval()
    return {k: v / a.updates for k, v in sums.items()}


def _resume(out: Path, policy, opt, generator, buffer: MixedReplay, cfg: ExposureConfig) -> tuple[int, dict]:
    folder = out / "checkpoint"
    tensors, meta = load_extra(folder, TRAINER)
    check_resumable(meta.get("fixed"), cfg, cfg.algo, folder)
    policy.model.load_state_dict(load_policy(folder).model.state_dict())
    restore_trainer(opt, generator, tensors, meta)
    if (out / "onpolicy_buffer").exists():
        buffer.online.loads(out / "onpolicy_buffer")
    return int(meta["iteration"]), dict(meta.get("last", {}))
