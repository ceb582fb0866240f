"""``cogwam-rl graft``: one checkpoint from two, the semantic path of one and the action stream of another.

With ``model.separate_semantic=true`` the semantic path (``sem_encoder``, ``sem_planner``: the KEEP/UPDATE
gate and the Semantic State it writes) shares no parameter with the action stream (``encoder``,
``planner``, ``mot``, ``teacher`` and the normalisation buffers); the two meet only through the state's
tokens. :func:`graft_semantic_path` takes the ``sem_*`` tensors from one checkpoint and everything else from
another, so that a planner can be judged beside another run's action stream (e.g. whether a task is lost
to the planner or to the actions), or gate policies compared on one action stream.

Both checkpoints must be ``separate_semantic`` with the same model config, spec and tokenizer (the same
vocabulary: the state's token ids must mean the same), and the same semantic-path encoder statistics (the
state normalisation the planner was trained with). The result is an ordinary checkpoint (safetensors +
JSON) whose ``extra.graft`` names both sources; the gate and the other metadata are the action stream's.
What it holds is two training runs' work: a results run that reports one counts both runs' training time.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path

import torch

from .checkpoint import load_checkpoint, resolve, save_checkpoint

# the state-dict prefixes of the semantic path (``finetune algo=exposure algo.train=semantic`` trains these)
SEMANTIC_PATH = ("sem_encoder.", "sem_planner.")


def _needs_separate(model, option: str) -> None:
    if not model.cfg.separate_semantic:
        raise ValueError(
            f"{option} needs a model with separate_semantic=true (in a shared-planner model the semantic "
            "path is the action path too)"
        )


def freeze_all_but_semantic_path(model, option: str) -> None:
    """Leaves only the semantic path (:data:`SEMANTIC_PATH`) of ``model`` trainable (``requires_grad``).

    Raises:
        ValueError: ``model`` is not ``separate_semantic`` (its semantic path is the action path too),
            naming ``option``, the setting that asked for it.
    """
    _needs_separate(model, option)
    for name, p in model.named_parameters():
        p.requires_grad_(name.startswith(SEMANTIC_PATH))


def freeze_semantic_path(model, option: str) -> None:
    """Freezes the semantic path of ``model``, leaving the rest as it was (the frozen teacher stays frozen).

    Raises:
        ValueError: as :func:`freeze_all_but_semantic_path`.
    """
    _needs_separate(model, option)
    for name, p in model.named_parameters():
        if name.startswith(SEMANTIC_PATH):
            p.requires_grad_(False)


@dataclass
class GraftConfig:
    """Attributes:
    semantic: run or checkpoint folder whose semantic path (``sem_encoder``, ``sem_planner``) is taken.
    action: run or checkpoint folder whose action stream (everything else) is taken.
    out: the new checkpoint folder (written atomically; an existing checkpoint there is replaced only
        with ``overwrite=true``).
    overwrite: replace a checkpoint already at ``out``.
    """

    semantic: str = ""
    action: str = ""
    out: str = ""
    overwrite: bool = False


def graft_semantic_path(
    semantic: str | os.PathLike, action: str | os.PathLike, out: str | os.PathLike, *, overwrite: bool = False
) -> dict:
    """Writes the checkpoint ``out`` = the semantic path of ``semantic`` + the action stream of ``action``.

    Returns:
        The ``extra.graft`` record written: both source folders, the prefixes, the tensor counts and the
        semantic source's training config (the action stream's stays in ``extra.config``).

    Raises:
        FileNotFoundError / ValueError: a source is missing or corrupt (:func:`load_checkpoint`).
        ValueError: a source is not ``separate_semantic``; the two differ in model config (each differing
            field named), spec, vocabulary, parameter names or shapes, or the semantic encoder's
            statistics; ``out`` is missing, is one of the sources, or holds a checkpoint and ``overwrite``
            is false.
    """
    if not str(semantic) or not str(action):
        raise ValueError("graft needs semantic=<checkpoint> and action=<checkpoint>")
    if not str(out):
        raise ValueError("graft needs out=<folder> for the new checkpoint")
    sem_dir, act_dir, out_dir = resolve(semantic), resolve(action), Path(out)
    if out_dir.resolve() in (sem_dir.resolve(), act_dir.resolve()):
        raise ValueError(f"out={out_dir} is one of the sources; choose a new folder")
    if (out_dir / "policy.json").is_file() and not overwrite:
        raise ValueError(f"{out_dir} already holds a checkpoint; pass overwrite=true to replace it")
    sem_w, sem_cfg, sem_spec, sem_tok, sem_meta = load_checkpoint(sem_dir)
    act_w, act_cfg, act_spec, act_tok, act_meta = load_checkpoint(act_dir)
    for name, cfg in (("semantic", sem_cfg), ("action", act_cfg)):
        if not cfg.separate_semantic:
            raise ValueError(
                f"{name}={sem_dir if name == 'semantic' else act_dir} is not a model.separate_semantic=true "
                "checkpoint: its semantic path shares the action stream's weights"
            )
    sem_fields, act_fields = asdict(sem_cfg), asdict(act_cfg)
    diff = [k for k in act_fields if sem_fields[k] != act_fields[k]]
    if diff:
        detail = "; ".join(f"model.{k}: semantic {sem_fields[k]!r} vs action {act_fields[k]!r}" for k in diff)
        raise ValueError(f"the two checkpoints' model configs differ ({detail})")
    if sem_spec.to_dict() != act_spec.to_dict():
        raise ValueError("the two checkpoints' policy specs differ (observation, action or camera layout)")
    if sem_tok.hash != act_tok.hash:
        raise ValueError("the two checkpoints' vocabularies differ: the state's token ids would not match")
    if set(sem_w) != set(act_w):
        raise ValueError(
            f"the two checkpoints hold different parameters: {sorted(set(sem_w) ^ set(act_w))[:5]}"
        )
    shapes = [k for k in act_w if sem_w[k].shape != act_w[k].shape]
    if shapes:
        raise ValueError(f"the two checkpoints' parameter shapes differ: {shapes[:5]}")
    # the planner reads the state through its encoder's normalisation: it must be the one it learnt with
    stats = [k for k in act_w if k.startswith("sem_encoder.") and k.endswith(("_mean", "_std"))]
    moved_stats = [k for k in stats if not torch.equal(sem_w[k], act_w[k])]
    if moved_stats:
        raise ValueError(
            f"the semantic encoders' normalisation statistics differ ({', '.join(moved_stats)}): "
            "the two runs were trained on different data"
        )
    weights = {k: (sem_w[k] if k.startswith(SEMANTIC_PATH) else v) for k, v in act_w.items()}
    moved = sum(k.startswith(SEMANTIC_PATH) for k in weights)
    record = {
        "semantic": str(sem_dir),
        "action": str(act_dir),
        "semantic_prefixes": list(SEMANTIC_PATH),
        "semantic_tensors": moved,
        "action_tensors": len(weights) - moved,
        "semantic_config": sem_meta.get("extra", {}).get("config", {}),  # the semantic source's training
    }
    extra = {**act_meta.get("extra", {}), "graft": record}
    save_checkpoint(
        out_dir, weights, act_cfg, act_spec, act_tok, gate=act_meta.get("gate", "event"), extra=extra
    )
    return record


def run_graft(cfg: GraftConfig) -> dict:
    """``cogwam-rl graft``: :func:`graft_semantic_path` from a config; prints what it wrote."""
    record = graft_semantic_path(cfg.semantic, cfg.action, cfg.out, overwrite=cfg.overwrite)
    print(
        f"graft: wrote {cfg.out}: {record['semantic_tensors']} semantic-path tensors from "
        f"{record['semantic']}, {record['action_tensors']} action-stream tensors from {record['action']}"
    )
    return record
