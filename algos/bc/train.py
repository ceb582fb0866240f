"""``cogwam-rl pretrain``: imitation pretraining of the CogWAM policy (paper Sec. 3.5, App. B-C).

One step = a physical batch over frames and a semantic batch from the boundary-aware sampler, the joint
loss ``L_action + lambda_world L_world + lambda_sem L_sem``, AdamW with a clipped global norm. A share
``rho_k`` of the physical batch is conditioned on the planner's own predicted Semantic State
(``sampling.py``). The run folder holds::

    config.yaml            the composed config
    scalars/ (csv), tb     TorchRL logger output          history.jsonl   every logged row (plots)
    plots/training.png     losses, validation, schedules  summary.json    the final figures
    checkpoints/step_<N>/  model + optimizer + RNG states (resumable), the newest ``keep_checkpoints``
    checkpoint/            the latest complete model (``load_policy(run)``), without optimizer state

Every folder is written under a temporary name and renamed, so a SIGKILL loses at most the steps since
the last checkpoint; ``resume=true`` continues from it at the same schedule position and RNG state.
"""

from __future__ import annotations

import json
import os
import shutil
import time
from dataclasses import asdict, replace
from pathlib import Path

import torch
from torch import nn

from cogwam_rl.atomic import write_text_atomic
from cogwam_rl.checkpoint import load_extra, save_checkpoint
from cogwam_rl.config import to_yaml
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.device import module_device, resolve_device
from cogwam_rl.graft import freeze_all_but_semantic_path, freeze_semantic_path
from cogwam_rl.model_config import ModelConfig
from cogwam_rl.policy import CogWAMModel
from cogwam_rl.spec import PolicySpec

from ..runlog import History, log_row, make_logger, progress_bar, restore_trainer, trainer_state
from .config import PretrainConfig
from .objective import physical_losses, semantic_losses, total_loss, trim_padding
from .plots import plot_training
from .sampling import MODES, condition_on_predictions
from .schedule import check_points, lr_factor, rho_at
from .validate import validate

TRAINER = "trainer"  # trainer.safetensors / trainer.json inside checkpoints/step_<N>
GROUPS = ("planner", "queries", "world_action")
TRAIN_KINDS = ("all", "semantic", "action")  # cfg.train: the joint objective, or one path alone


# -- data --------------------------------------------------------------------------------------------
def dataset_folders(cfg: PretrainConfig, progress: bool = True) -> list[Path]:
    """The dataset folders of a run: ``cfg.data``, or demonstrations generated (and reused) for it."""
    if cfg.data:
        return [Path(p) for p in cfg.data]
    from cogwam_rl.envs import list_tasks
    from cogwam_rl.envs.demos import DemosConfig, check_demo_versions, make_demos

    tasks = list(cfg.tasks) or list_tasks()
    tag = "all" if not cfg.tasks else "-".join(sorted(tasks))
    noise = f"-noise{cfg.demo_noise:g}" if cfg.demo_noise else ""
    out = Path("data") / f"demos-{tag}-{'-'.join(cfg.variants)}-{cfg.demo_episodes}{noise}"
    meta = json.loads((out / "metadata.json").read_text()) if (out / "metadata.json").is_file() else {}
    try:
        check_demo_versions(out)
    except ValueError as err:  # this run's own generated folder: set it aside (nothing is deleted)
        stale = out.with_name(f"{out.name}.stale-{int(time.time())}")
        print(f"pretrain: {err}; moving it to {stale}")
        out.rename(stale)
        meta = {}
    if not meta.get("complete"):
        print(f"pretrain: generating {cfg.demo_episodes} demonstrations per task and variant into {out}")
        demos = DemosConfig(
            tasks=tasks,
            variants=list(cfg.variants),
            episodes=cfg.demo_episodes,
            noise_std=cfg.demo_noise,
            out=str(out),
        )
        make_demos(demos, progress=progress)
    return [out]


def load_data(
    cfg: PretrainConfig, progress: bool = True
) -> tuple[DemoDataset, DemoDataset | None, list[Path]]:
    """``(train, val, folders)`` over every folder, restricted to ``cfg.tasks``; ``val`` is None when no
    held-out episode exists (validation is then skipped)."""
    from cogwam_rl.envs.demos import check_demo_versions

    folders = dataset_folders(cfg, progress)
    for folder in folders:
        check_demo_versions(folder, cfg.tasks)
    tasks = list(cfg.tasks) or None
    train = DemoDataset.concat([DemoDataset(p, "train", tasks=tasks) for p in folders])
    try:
        val = DemoDataset.concat(
            [DemoDataset(p, "val", tasks=tasks, allow_update_share=True) for p in folders]
        )
    except ValueError as err:
        print(f"pretrain: no validation ({err})")
        val = None
    return train, val, folders


# -- model and optimiser -----------------------------------------------------------------------------
def build_model(cfg: PretrainConfig, train: DemoDataset) -> CogWAMModel:
    """A fresh model for the data's vocabulary, its encoder normalised by the training frames' statistics
    (they travel in the checkpoint as encoder buffers)."""
    spec = PolicySpec(vocab_size=len(train.tokenizer), vocab_hash=train.tokenizer.hash)
    torch.manual_seed(cfg.seed)
    model = CogWAMModel(replace(cfg.model, horizon=spec.horizon, action_dim=spec.action_dim), spec)
    mean, std = train.state_stats()
    model.set_state_normalization(mean, std)
    actions = train.td.get("action").double()
    model.set_action_normalization(actions.mean(0).float(), actions.std(0).float())
    return model


def init_weights(model: CogWAMModel, path: str, tokenizer) -> Path:
    """Loads the weights of the checkpoint at ``path`` (a run or checkpoint folder) into ``model``, its
    normalisation buffers included; returns the checkpoint folder.

    Raises:
        FileNotFoundError / ValueError: no checkpoint there or a corrupt one (:func:`load_checkpoint`).
        ValueError: the checkpoint's model config or vocabulary differs from this run's, naming each
            differing model field with both values.
    """
    from cogwam_rl.checkpoint import load_checkpoint, resolve

    folder = resolve(path)
    state, saved_cfg, spec, _, _ = load_checkpoint(folder)
    mine = asdict(model.cfg)
    detail = _differences(asdict(saved_cfg), mine, mine, prefix="model.")
    if detail:
        raise ValueError(f"cannot init from {folder}: pass the model it was trained with ({detail})")
    if spec.vocab_hash != tokenizer.hash:
        raise ValueError(f"cannot init from {folder}: the data's vocabulary differs from the checkpoint's")
    try:
        model.load_state_dict(state)
    except RuntimeError as err:
        raise ValueError(f"cannot init from {folder}: its weights do not fit this model ({err})") from None
    return folder


def param_groups(model: CogWAMModel) -> dict[str, list[nn.Parameter]]:
    """Parameters per learning-rate group (the frozen teacher has none)."""
    query_names = {"planner.world_queries", "planner.action_queries", "planner.shared_queries"}
    groups: dict[str, list[nn.Parameter]] = {g: [] for g in GROUPS}
    for name, p in model.named_parameters():
        if not p.requires_grad:
            continue
        if name in query_names:
            groups["queries"].append(p)
        elif name.startswith("mot."):
            groups["world_action"].append(p)
        else:
            groups["planner"].append(p)
    return groups


def make_optimizer(model: CogWAMModel, cfg: PretrainConfig) -> torch.optim.AdamW:
    o = cfg.optim
    lrs = {"planner": o.lr_planner, "queries": o.lr_queries, "world_action": o.lr_world_action}
    groups = [
        {"params": ps, "lr": lrs[name], "peak_lr": lrs[name], "name": name}
        for name, ps in param_groups(model).items()
        if ps
    ]
    # foreach: the same updates bit for bit as the per-tensor loop torch picks on CPU (tested in
    # tests/test_bc_train.py), 11 instead of 16 ms per `tiny` step here; fused (3 ms) rounds differently
    return torch.optim.AdamW(
        groups, betas=tuple(o.betas), eps=o.eps, weight_decay=o.weight_decay, foreach=True
    )


def set_lr(opt: torch.optim.Optimizer, cfg: PretrainConfig, step: int) -> float:
    """Sets each group's learning rate for ``step``; returns the planner group's."""
    warmup = min(cfg.optim.warmup_steps, max(1, cfg.steps // 10))
    for group in opt.param_groups:
        floor = min(1.0, cfg.optim.lr_floor / group["peak_lr"])
        group["lr"] = group["peak_lr"] * lr_factor(step, cfg.steps, warmup, floor)
    return opt.param_groups[0]["lr"]


# -- checkpoints -------------------------------------------------------------------------------------
def save_run_checkpoint(
    out: Path, model, tokenizer, cfg: PretrainConfig, step: int, opt, generator, extra: dict
) -> Path:
    """``checkpoints/step_<step>`` (resumable) and ``checkpoint/`` (the model); both atomic."""
    meta = {**extra, "step": step, "config": asdict(cfg)}
    tensors, trainer = trainer_state(opt, generator)
    trainer = {**trainer, "step": step, "config": asdict(cfg)}
    folder = out / "checkpoints" / f"step_{step}"
    common = dict(cfg=model.cfg, spec=model.policy_spec, tokenizer=tokenizer, gate="event", extra=meta)
    state = model.state_dict()
    save_checkpoint(folder, state, **common, extra_tensors={TRAINER: tensors}, extra_json={TRAINER: trainer})
    save_checkpoint(out / "checkpoint", state, **common)
    old = complete_checkpoints(out)
    for stale in old[: max(0, len(old) - max(1, cfg.keep_checkpoints))]:
        shutil.rmtree(stale, ignore_errors=True)
    return folder


def checkpoint_step(folder: Path) -> int:
    """``N`` of a ``checkpoints/step_<N>`` folder."""
    return int(folder.name.split("_")[1])


def complete_checkpoints(out: Path) -> list[Path]:
    """The ``checkpoints/step_<N>`` folders that hold a trainer state (renamed into place = complete),
    oldest step first."""
    root = out / "checkpoints"
    if not root.is_dir():
        return []
    return sorted((p for p in root.glob("step_*") if (p / f"{TRAINER}.json").is_file()), key=checkpoint_step)


def check_same_config(folder: Path, cfg: PretrainConfig) -> None:
    """Checks that the complete checkpoint ``folder`` was made with ``cfg``'s fixed fields (model, data,
    tasks, batch size, semantic counts, steps, seed, objective, rho schedule), the ones a resume keeps.

    Raises:
        ValueError: naming each field that differs, with both values.
    """
    trainer = json.loads((folder / f"{TRAINER}.json").read_text())
    _check_resumable(trainer.get("config", {}), cfg, folder)


def _check_resumable(saved: dict, cfg: PretrainConfig, folder: Path) -> None:
    now = asdict(cfg)
    fixed = ("model", "data", "tasks", "task_weights", "task_weights_semantic", "batch_size")
    fixed += ("semantic_counts", "steps", "seed", "objective", "rho", "init", "train")
    if isinstance(saved.get("model"), dict):  # a model field the run predates counts as its default
        saved = {**saved, "model": {**asdict(ModelConfig()), **saved["model"]}}
    saved = {"task_weights": {}, "task_weights_semantic": True, "init": "", "train": "all", **saved}  # older
    now = {k: json.loads(json.dumps(now[k])) for k in fixed}  # as stored (tuples become lists)
    detail = _differences(saved, now, fixed)
    if detail:
        raise ValueError(f"cannot resume from {folder}: the config differs in {detail}")


def _differences(saved: dict, now: dict, keys, prefix: str = "") -> str:
    """``"<prefix>k: checkpoint A vs now B; ..."`` for each of ``keys`` whose values differ ('' if none)."""
    diff = [k for k in keys if now[k] != saved.get(k)]
    return "; ".join(f"{prefix}{k}: checkpoint {saved.get(k)!r} vs now {now[k]!r}" for k in diff)


# -- the run -----------------------------------------------------------------------------------------
def run_folder(cfg: PretrainConfig) -> Path:
    return Path(cfg.out or os.path.join("runs", cfg.name))


def train(cfg: PretrainConfig, progress: bool = True) -> dict:
    """Runs (or resumes) a pretraining run; returns its summary (also in ``<out>/summary.json``).

    Raises:
        ValueError: bad config values, unusable data, or a checkpoint that cannot be resumed.
    """
    _check_config(cfg)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    out = run_folder(cfg)
    existing = complete_checkpoints(out)
    if existing and not cfg.resume:
        raise ValueError(f"{out} already holds a run; pass resume=true to continue it or choose another out=")
    device = resolve_device(cfg.device)
    train_ds, val_ds, folders = load_data(cfg, progress)
    shares = train_ds.set_task_weights(cfg.task_weights, cfg.task_weights_semantic)  # checked before building
    model = build_model(cfg, train_ds)
    if cfg.init and not (cfg.resume and existing):  # a resumed run carries its own weights
        folder = init_weights(model, cfg.init, train_ds.tokenizer)
        print(f"pretrain: weights from {folder} (fresh optimiser and schedule)")
    if cfg.train == "semantic":
        freeze_all_but_semantic_path(model, "train=semantic")
    elif cfg.train == "action":
        freeze_semantic_path(model, "train=action")
    model = model.to(device)
    opt = make_optimizer(model, cfg)
    g = torch.Generator().manual_seed(cfg.seed)
    start = 0
    if cfg.resume and existing:
        folder = existing[-1]
        start = _resume(folder, model, opt, g, cfg)
        print(f"pretrain: resumed from {folder} at step {start}")
    out.mkdir(parents=True, exist_ok=True)
    write_text_atomic(out / "config.yaml", to_yaml(cfg))
    history = History(out / "history.jsonl", keep_until=start)
    logger = make_logger(cfg.logger, out)
    spec = BatchSpec(
        horizon=model.cfg.horizon, future_stride=cfg.future_stride, semantic_counts=tuple(cfg.semantic_counts)
    )
    enc = model.encoder.state_encoder  # the statistics the model normalises with (std floored)
    from cogwam_rl.envs import task_versions

    # the data's task versions (check_demo_versions refused older ones); evaluate warns on a changed task
    extra = {
        "tasks": train_ds.tasks,
        "task_versions": task_versions(train_ds.tasks),
        "data": [str(p) for p in folders],
    }
    extra["state_stats"] = {"mean": enc.state_mean.tolist(), "std": enc.state_std.tolist()}
    if cfg.init:
        extra["init"] = cfg.init  # provenance: the weights this run started from
    if cfg.task_weights:
        extra["task_shares"] = shares
        print(
            f"pretrain: task weights {cfg.task_weights}: physical batch shares "
            + ", ".join(f"{t} {v:.2f}" for t, v in shares.items())
            + ("" if cfg.task_weights_semantic else "; the semantic batch uniform over frames")
            + (
                "; train=semantic draws no physical batch, the weights act on the semantic one"
                if cfg.train == "semantic"
                else ""
            )
        )
    n_params = model.num_parameters()
    print(
        f"pretrain: {len(train_ds)} frames of {', '.join(train_ds.tasks)}; "
        f"{n_params['trainable']:,} parameters on {device}"
    )
    bar = progress_bar(progress, cfg.steps, f"pretrain {cfg.name}", initial=start, unit="step")
    t0, last_val = time.perf_counter(), {}
    model.train()
    for step in range(start, cfg.steps):
        row = train_step(model, opt, train_ds, spec, cfg, step, g)
        done = row["step"]
        # log, validate, checkpoint
        if val_ds is not None and cfg.val.every and (done % cfg.val.every == 0 or done == cfg.steps):
            last_val = {f"val/{k}": v for k, v in validate(model, val_ds, cfg.val, seed=cfg.seed).items()}
            row.update(last_val)
        if done % cfg.log_every == 0 or done == cfg.steps or last_val.keys() & row.keys():
            row["steps_per_s"] = (done - start) / (time.perf_counter() - t0)
            history.append(row)
            log_row(logger, row, done)
        if done % cfg.checkpoint_every == 0 or done == cfg.steps:
            save_run_checkpoint(out, model, train_ds.tokenizer, cfg, done, opt, g, extra)
            plot_training(history.rows, out / "plots" / "training.png")
        if bar is None and (done % cfg.checkpoint_every == 0 or done == cfg.steps):
            shown = {k: v for k, v in row.items() if k in ("total", "action") or k.startswith("val/")}
            print(f"pretrain: step {done}/{cfg.steps} " + " ".join(f"{k}={v:.4g}" for k, v in shown.items()))
        if bar is not None:
            bar.update(1)
            name, part = ("act", row["action"]) if "action" in row else ("gen", row["generation"])
            bar.set_postfix({"loss": f"{row['total']:.3f}", name: f"{part:.3f}", "rho": f"{row['rho']:.2f}"})
    if bar is not None:
        bar.close()
    summary = {
        "out": str(out),
        "steps": cfg.steps,
        "resumed_from": start,
        "tasks": train_ds.tasks,
        "frames": len(train_ds),
        "parameters": n_params,
        "seconds": time.perf_counter() - t0,
        "final": history.rows[-1] if history.rows else {},
        "validation": last_val,
    }
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=2))
    print(f"pretrain: wrote {out} (checkpoint: {out / 'checkpoint'})")
    return summary


def train_step(
    model: CogWAMModel,
    opt: torch.optim.Optimizer,
    data: DemoDataset,
    spec: BatchSpec,
    cfg: PretrainConfig,
    step: int,
    generator: torch.Generator,
) -> dict[str, float]:
    """One optimisation step, ``step`` (0-based) of ``cfg.steps``: the schedules' values, a physical and a
    semantic batch, scheduled sampling, the joint loss and a clipped AdamW update.

    Returns:
        The step's log row: ``step`` (= ``step + 1``), the loss parts, ``grad_norm``, ``lr``, ``rho`` and the
        scheduled-sampling statistics.
    """
    # batches: physical frames + boundary-aware semantic points (drawn on the CPU, then moved)
    lr = set_lr(opt, cfg, step)
    device = module_device(model)
    if cfg.train == "semantic":
        return _semantic_step(model, opt, data, spec, cfg, step, generator) | {"lr": lr}
    physical = data.physical_batch(cfg.batch_size, spec, generator=generator)
    semantic = None
    if cfg.train == "all":  # train=action: the frozen semantic path needs no semantic batch
        semantic = trim_padding(data.semantic_batch(spec, generator=generator)).to(device)
    # scheduled sampling: a share rho_k conditioned on the planner's own state
    rho = rho_at(step / cfg.steps, cfg.rho) if model.cfg.semantic else 0.0
    ss = condition_on_predictions(model, data, physical, rho, generator, cfg.ss_mode)
    physical = trim_padding(physical).to(device)
    # update
    if semantic is None:
        phys = physical_losses(model, physical, generator)
        loss = phys["action"] + cfg.objective.lambda_world * phys["world"]
        parts = {k: float(v.detach()) for k, v in phys.items()}  # no semantic batch: no L_sem
        parts["total"] = float(loss.detach())
    else:
        loss, parts = total_loss(model, physical, semantic, cfg.objective, generator)
    grad_norm = _update(model, opt, loss, cfg)
    return {"step": step + 1, **parts, "grad_norm": grad_norm, "lr": lr, "rho": rho, **ss}


def _update(model: CogWAMModel, opt: torch.optim.Optimizer, loss: torch.Tensor, cfg: PretrainConfig) -> float:
    """Backward, global-norm clipping (frozen parameters hold no gradient) and the AdamW step; the norm."""
    opt.zero_grad(set_to_none=True)
    loss.backward()
    grad_norm = float(nn.utils.clip_grad_norm_(model.parameters(), cfg.optim.clip_norm))
    opt.step()
    return grad_norm


def _semantic_step(model, opt, data, spec, cfg: PretrainConfig, step: int, generator) -> dict[str, float]:
    """``train=semantic``: the semantic batch and ``lambda_sem L_sem`` only (the action stream frozen)."""
    semantic = trim_padding(data.semantic_batch(spec, generator=generator)).to(module_device(model))
    sem = semantic_losses(model, semantic, cfg.objective, generator)
    loss = cfg.objective.lambda_sem * (sem["decision"] + sem["generation"])
    grad_norm = _update(model, opt, loss, cfg)
    parts = {k: float(v.detach()) for k, v in sem.items()}  # no physical batch: no action or world loss
    return {"step": step + 1, **parts, "total": float(loss.detach()), "grad_norm": grad_norm, "rho": 0.0}


def _check_config(cfg: PretrainConfig) -> None:
    if cfg.steps < 1 or cfg.batch_size < 1:
        raise ValueError(f"steps and batch_size must be >= 1, got {cfg.steps} and {cfg.batch_size}")
    if len(cfg.semantic_counts) != 3 or min(cfg.semantic_counts) < 0:
        raise ValueError(f"semantic_counts must be 3 counts >= 0, got {cfg.semantic_counts}")
    if cfg.train not in TRAIN_KINDS:
        raise ValueError(f"unknown train {cfg.train!r}; valid: {', '.join(TRAIN_KINDS)}")
    if cfg.train == "semantic" and cfg.task_weights and not cfg.task_weights_semantic:
        raise ValueError(
            "train=semantic draws no physical batch: task_weights_semantic=false leaves the weights unused"
        )
    if cfg.ss_mode not in MODES:
        raise ValueError(f"unknown ss_mode {cfg.ss_mode!r}; valid: {', '.join(MODES)}")
    if cfg.checkpoint_every < 1 or cfg.log_every < 1:
        raise ValueError("checkpoint_every and log_every must be >= 1")
    check_points(cfg.rho)
    resolve_device(cfg.device)


def _resume(folder: Path, model, opt, g, cfg: PretrainConfig) -> int:
    from cogwam_rl.checkpoint import load_checkpoint

    state, *_ = load_checkpoint(folder)
    tensors, trainer = load_extra(folder, TRAINER)
    _check_resumable(trainer.get("config", {}), cfg, folder)
    try:
        model.load_state_dict(state)
        restore_trainer(opt, g, tensors, trainer)
    except (RuntimeError, KeyError, ValueError) as err:
        raise ValueError(f"cannot resume from {folder}: its state does not fit this model ({err})") from None
    return int(trainer["step"])
