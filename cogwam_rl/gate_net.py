"""Exported gate networks: a small MLP from the decision features to 2 outputs (KEEP, UPDATE).

A learner's gate (Stable-Baselines3's policy net and action head, or its Q-network) is exported as plain
linear layers, in safetensors, with a JSON file describing the layout; the ``sb3:<path>`` gate spec loads
it. SB3's own ``.zip`` holds cloudpickled objects and is never loaded by the project.

Folder layout::

    <path>/gate.safetensors   layers.<i>.weight / layers.<i>.bias, float32
    <path>/gate.json          {"format", "sizes": [in, ..., 2], "activation", "output", "source", "sha256"}
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import torch
from safetensors.torch import load_file, save_file
from torch import nn

from .atomic import atomic_dir, write_json_atomic

GATE_NET_FORMAT = "cogwam-rl/gate-net-1"
ACTIVATIONS = {"tanh": nn.Tanh, "relu": nn.ReLU, "identity": nn.Identity}


class GateNet(nn.Module):
    """``features [*, sizes[0]] -> [*, 2]`` (logits, or Q-values: ``output`` says which).

    Args:
        sizes: layer widths, input first, 2 last.
        activation: between hidden layers (``tanh``, ``relu``, ``identity``).
    """

    def __init__(self, sizes: list[int], activation: str = "tanh") -> None:
        super().__init__()
        if len(sizes) < 2 or sizes[-1] != 2:
            raise ValueError(f"a gate net needs sizes [in, ..., 2], got {sizes}")
        if activation not in ACTIVATIONS:
            raise ValueError(f"unknown activation {activation!r}; valid: {', '.join(ACTIVATIONS)}")
        self.sizes, self.activation = [int(x) for x in sizes], activation
        self.layers = nn.ModuleList(nn.Linear(a, b) for a, b in zip(sizes[:-1], sizes[1:], strict=False))
        self.act = ACTIVATIONS[activation]()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for i, layer in enumerate(self.layers):
            x = layer(x)
            if i < len(self.layers) - 1:
                x = self.act(x)
        return x


def _digest(tensors: dict[str, torch.Tensor], meta: dict) -> str:
    h = hashlib.sha256(json.dumps(meta, sort_keys=True).encode())
    for name in sorted(tensors):
        t = tensors[name].contiguous()
        h.update(name.encode())
        h.update(t.numpy().tobytes())
    return h.hexdigest()


def save_gate_net(path: str | Path, net: GateNet, *, output: str = "logits", source: str = "") -> Path:
    """Writes ``net`` to the folder ``path`` (atomically: a temporary folder, then a rename)."""
    tensors = {k: v.detach().float().cpu().contiguous() for k, v in net.state_dict().items()}
    meta = {
        "format": GATE_NET_FORMAT,
        "sizes": net.sizes,
        "activation": net.activation,
        "output": output,
        "source": source,
    }
    meta["sha256"] = _digest(tensors, {k: v for k, v in meta.items()})
    with atomic_dir(path) as tmp:
        save_file(tensors, str(tmp / "gate.safetensors"))
        write_json_atomic(tmp / "gate.json", meta)
    return Path(path)


def load_gate_net(path: str | Path) -> tuple[GateNet, dict]:
    """``(net in eval mode, metadata)`` of an exported gate folder (or of its ``gate.json`` / weights)."""
    root = Path(path)
    if root.is_file():
        root = root.parent
    meta_file, weights = root / "gate.json", root / "gate.safetensors"
    for f in (meta_file, weights):
        if not f.is_file():
            raise FileNotFoundError(f"gate network {path}: missing {f.name}")
    try:
        meta = json.loads(meta_file.read_text())
    except json.JSONDecodeError as err:
        raise ValueError(f"gate network {meta_file}: not valid JSON ({err})") from None
    if meta.get("format") != GATE_NET_FORMAT:
        raise ValueError(f"gate network {meta_file}: unknown format {meta.get('format')!r}")
    net = GateNet(meta["sizes"], meta["activation"])
    try:
        tensors = load_file(str(weights))
        net.load_state_dict(tensors)
    except Exception as err:  # truncated file, wrong shapes or names
        raise ValueError(f"gate network {weights} does not load: {err}") from None
    return net.eval(), meta
