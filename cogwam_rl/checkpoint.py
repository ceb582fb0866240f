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
from dataclasses import asdict
from pathlib import Path
from typing import Any

import torch
from safetensors.torch import load_file, save_file

from .atomic import atomic_dir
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
    extra_tensors: dict[str, dict[str, torch.Tensor]] | None = None,
    extra_json: dict[str, Any] | None = None,
    extra_dirs: dict[str, str | os.PathLike] | None = None,
) -> Path:
    """Writes a checkpoint folder atomically (replacing an existing one).

    Args:
        extra: metadata stored in ``policy.json`` under ``"extra"`` (JSON-able).
        extra_tensors: more safetensors files, ``{stem: tensors}`` -> ``<stem>.safetensors`` (a trainer
            writes its optimizer moments and RNG states here).
        extra_json: more JSON files, ``{stem: data}`` -> ``<stem>.json``; written last, so a folder
            holding them is complete.
        extra_dirs: folders copied in, ``{name: source}`` -> ``<name>/`` (e.g. an exported gate network
            that the gate spec ``sb3:<name>`` names relative to the checkpoint).
    """
    path = Path(path)
    with atomic_dir(path) as tmp:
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
        for stem, tensors in (extra_tensors or {}).items():
            save_file(
                {k: v.detach().cpu().contiguous() for k, v in tensors.items()},
                str(tmp / f"{stem}.safetensors"),
            )
        for name, source in (extra_dirs or {}).items():
            shutil.copytree(source, tmp / name)
        for stem, data in (extra_json or {}).items():
            (tmp / f"{stem}.json").write_text(json.dumps(data, indent=2))
    return path


def load_extra(path: str | os.PathLike, stem: str) -> tuple[dict[str, torch.Tensor], dict]:
    """``(tensors, data)`` of ``<stem>.safetensors`` / ``<stem>.json`` in a checkpoint folder (either may be
    absent: empty)."""
    folder = Path(path)
    tensors = (
        load_file(str(folder / f"{stem}.safetensors")) if (folder / f"{stem}.safetensors").is_file() else {}
    )
    meta_file = folder / f"{stem}.json"
    data = json.loads(meta_file.read_text()) if meta_file.is_file() else {}
    return tensors, data


def load_checkpoint(
    path: str | os.PathLike,
) -> tuple[dict[str, torch.Tensor], ModelConfig, PolicySpec, Tokenizer, dict]:
    """``(state_dict, model config, spec, tokenizer, metadata)`` of a checkpoint folder or run.

    Raises:
        FileNotFoundError: no checkpoint there, or a file of it is missing.
        ValueError: a file is corrupt (truncated, not JSON, not safetensors) or the pieces do not match;
            the message names the file.
    """
    folder = resolve(path)
    for name in (WEIGHTS, TOKENIZER):
        if not (folder / name).is_file():
            raise FileNotFoundError(f"{folder}: checkpoint file {name} is missing")
    try:
        meta = json.loads((folder / META).read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{folder / META} is corrupt (not JSON: {err})") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        got = meta.get("format") if isinstance(meta, dict) else type(meta).__name__
        raise ValueError(f"{folder}: unknown checkpoint format {got!r}, expected {FORMAT!r}")
    try:
        tokenizer = Tokenizer.load(folder / TOKENIZER)
    except (json.JSONDecodeError, UnicodeDecodeError, KeyError) as err:
        raise ValueError(f"{folder / TOKENIZER} is corrupt ({type(err).__name__}: {err})") from None
    try:
        spec = PolicySpec.from_dict(meta["spec"])
        cfg = ModelConfig(**meta["model"])
    except (KeyError, TypeError) as err:
        raise ValueError(f"{folder / META}: model or spec entry is malformed ({err})") from None
    if spec.vocab_hash and spec.vocab_hash != tokenizer.hash:
        raise ValueError(f"{folder}: tokenizer.json does not match the vocabulary the model was built with")
    try:
        weights = load_file(str(folder / WEIGHTS))
    except Exception as err:  # safetensors raises its own error type for truncated or garbled files
        raise ValueError(f"{folder / WEIGHTS} is corrupt ({type(err).__name__}: {err})") from None
    return weights, cfg, spec, tokenizer, meta
