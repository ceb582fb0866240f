"""Run bookkeeping shared by the trainers: ``history.jsonl``, the TorchRL logger, and the optimizer /
RNG state as safetensors tensors plus JSON (nothing pickled)."""

from __future__ import annotations

import json
from pathlib import Path

import torch

from cogwam_rl.atomic import write_text_atomic

IMPL_FLAGS = ("foreach", "fused", "capturable", "differentiable")  # how an optimizer steps, not state


def trainer_state(opt, generator: torch.Generator) -> tuple[dict[str, torch.Tensor], dict]:
    """``(tensors, json)`` of an optimizer and an RNG generator (plus torch's global RNG)."""
    state = opt.state_dict()
    tensors: dict[str, torch.Tensor] = {
        "rng.generator": generator.get_state(),
        "rng.torch": torch.get_rng_state(),
    }
    scalars: dict[str, dict[str, float]] = {}
    for idx, entry in state["state"].items():
        for key, value in entry.items():
            if torch.is_tensor(value) and value.dim() > 0:
                tensors[f"optim.{idx}.{key}"] = value
            else:
                scalars.setdefault(str(idx), {})[key] = float(value)
    groups = [{k: v for k, v in g.items()} for g in state["param_groups"]]
    return tensors, {"param_groups": groups, "scalars": scalars}


def restore_trainer(opt, generator: torch.Generator, tensors: dict, meta: dict) -> None:
    """Inverse of :func:`trainer_state`."""
    n = sum(len(g["params"]) for g in meta["param_groups"])
    state: dict[int, dict] = {}
    for idx in range(n):
        entry = {k: torch.tensor(v) for k, v in meta["scalars"].get(str(idx), {}).items()}
        entry.update({k.split(".", 2)[2]: t for k, t in tensors.items() if k.startswith(f"optim.{idx}.")})
        if entry:
            state[idx] = entry
    # the implementation flags (foreach, fused, ...) are the running code's choice, not saved state
    impl = [{k: g[k] for k in IMPL_FLAGS if k in g} for g in opt.param_groups]
    opt.load_state_dict({"state": state, "param_groups": meta["param_groups"]})
    for group, flags in zip(opt.param_groups, impl, strict=True):
        group.update(flags)
    generator.set_state(tensors["rng.generator"])
    torch.set_rng_state(tensors["rng.torch"])


class History:
    """``history.jsonl``: one JSON row per logged step, truncated to the resumed step."""

    def __init__(self, path: Path, keep_until: int) -> None:
        self.path = path
        self.rows: list[dict] = []
        if path.is_file() and keep_until > 0:
            for line in path.read_text().splitlines():
                try:
                    row = json.loads(line)
                except json.JSONDecodeError:  # a line cut by a kill
                    continue
                if row.get("step", 0) <= keep_until:
                    self.rows.append(row)
        write_text_atomic(path, "".join(json.dumps(r) + "\n" for r in self.rows))

    def append(self, row: dict) -> None:
        self.rows.append(row)
        with open(self.path, "a") as f:
            f.write(json.dumps(row) + "\n")


def make_logger(kind: str, out: Path):
    """A TorchRL logger writing under ``out/logs`` (``csv``, ``tensorboard``, ``wandb``; ``""`` = none)."""
    if not kind:
        return None
    from torchrl.record.loggers import get_logger

    if kind not in ("csv", "tensorboard", "wandb"):
        raise ValueError(f"unknown logger {kind!r}; valid: csv, tensorboard, wandb, '' (none)")
    kwargs = {"wandb_kwargs": {"project": "cogwam-rl", "dir": str(out)}} if kind == "wandb" else {}
    return get_logger(kind, logger_name=str(out), experiment_name="logs", **kwargs)


def log_row(logger, row: dict, step: int) -> None:
    if logger is None:
        return
    for key, value in row.items():
        if key != "step" and isinstance(value, (int, float)):
            logger.log_scalar(key, float(value), step=step)


def progress_bar(progress: bool, total: int, desc: str, *, initial: int = 0, unit: str = "it"):
    """A tqdm bar (None when ``progress`` is off)."""
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, initial=initial, desc=desc, unit=unit, dynamic_ncols=True)
