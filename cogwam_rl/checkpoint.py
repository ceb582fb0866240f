"""Checkpoint files: weights in safetensors, everything else in JSON. Nothing is ever unpickled.

A checkpoint is a folder::

    model.safetensors   the CogWAM model's state dict
    policy.json         format version, model config, spec bundle, gate spec, extra metadata
    tokenizer.json      the planner's vocabulary (versioned, hashed)

It is written into a temporary folder that is renamed into place, so a crash never leaves a
half-written checkpoint under the final name. ``policy.py`` builds policies from these pieces;
this module only reads and writes files.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file

from .model_config import ModelConfig
from .spec import PolicySpec
from .tokenizer import Tokenizer

FORMAT = "cogwam-rl/checkpoint-1"
WEIGHTS, META, TOKENIZER = "model.safetensors", "policy.json", "tokenizer.json"


def resolve(path: str | os.PathLike) -> Path:
    """A checkpoint folder from a checkpoint path or a run folder (``<run>/checkpoint``)."""
    path = Path(path)
    for candidate in (path, path / "checkpoint"):
        if (candidate / META).is_file():
            return candidate
    raise FileNotFoundError(f"no checkpoint at {path} (expected {META} there or in {path / 'checkpoint'})")


def save_checkpoint(
    path: str | os.PathLike,
    state_dict: dict[str, torch.Tensor],
    cfg: ModelConfig,
    spec: PolicySpec,
    tokenizer: Tokenizer,
    *,
    gate: str = "event",
    extra: dict[str, Any] | None = None,
) -> Path:
    """Writes a checkpoint folder atomically (replacing an existing one)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        tensors = {k: v.detach().cpu().contiguous().clone() for k, v in state_dict.items()}
        save_file(tensors, str(tmp / WEIGHTS))
        meta = {
            "format": FORMAT,
            "model": asdict(cfg),
            "spec": spec.to_dict(),
            "gate": gate,
            "extra": extra or {},
        }
        (tmp / META).write_text(json.dumps(meta, indent=2))
        tokenizer.save(tmp / TOKENIZER)
        old = path.with_name(f".{path.name}.old")
        if path.exists():
            shutil.rmtree(old, ignore_errors=True)
            path.rename(old)
        tmp.rename(path)
        shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return path


def load_checkpoint(
    path: str | os.PathLike,
) -> tuple[dict[str, torch.Tensor], ModelConfig, PolicySpec, Tokenizer, dict]:
    """``(state_dict, model config, spec, tokenizer, metadata)`` of a checkpoint folder or run."""
    folder = resolve(path)
    meta = json.loads((folder / META).read_text())
    if meta.get("format") != FORMAT:
        raise ValueError(f"{folder}: unknown checkpoint format {meta.get('format')!r}, expected {FORMAT!r}")
    tokenizer = Tokenizer.load(folder / TOKENIZER)
    spec = PolicySpec.from_dict(meta["spec"])
    if spec.vocab_hash and spec.vocab_hash != tokenizer.hash:
        raise ValueError(f"{folder}: tokenizer.json does not match the vocabulary the model was built with")
    cfg = ModelConfig(**meta["model"])
    return load_file(str(folder / WEIGHTS)), cfg, spec, tokenizer, meta
