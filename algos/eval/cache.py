"""Episode cache: one JSON record (and one ``.npz`` replay trace) per evaluated episode.

Layout::

    <root>/<key>/key.json                        what the key stands for (model hash, gate, limits)
    <root>/<key>/<task>/<variant>/<seed>.json    the episode record
    <root>/<key>/<task>/<variant>/<seed>.npz     its trace (executed actions, semantic texts per tick)

``key`` hashes the policy's content (:func:`policy_fingerprint`: weights, model config, spec and
vocabulary, so a checkpoint and the same policy in memory share entries), the gate spec, the step limit,
the expert's share of the acting (when not 0), the device when it is not the CPU (a GPU's numerics and
latencies differ), the CPU's torch thread count when not 1 (the order of the reductions, and so an
episode's sampled chunks, can change with it), the batch width (``workers``: batched records depend on
their batch partners, see ``rollout``), the task versions (:func:`cogwam_rl.envs.task_versions`) and
:data:`RECORD_FORMAT`, bumped whenever the record's fields or the rollout change.
"""

from __future__ import annotations

import hashlib
import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from cogwam_rl.atomic import write_bytes_atomic, write_json_atomic
from cogwam_rl.envs import task_versions

RECORD_FORMAT = "cogwam-rl/eval-episode-1"
LATER_MODEL_FIELDS = {"relative_slots": False, "separate_semantic": False, "sem_relative_slots": True}
"""``ModelConfig`` fields added after records were first cached, with their defaults: a policy at the
default leaves them out of its fingerprint, so its earlier records stay valid. Add each new field here."""


def policy_fingerprint(policy) -> str:
    """sha256 over the state dict (names, dtypes, shapes, bytes), model config, spec, vocabulary and a
    sampler ``noise_scale`` other than 1."""
    h = hashlib.sha256()
    model = asdict(policy.cfg)
    for name, default in LATER_MODEL_FIELDS.items():  # at their defaults they hash as before they existed
        if model.get(name) == default:
            model.pop(name, None)
    meta = {"model": model, "spec": policy.policy_spec.to_dict(), "vocab": policy.tokenizer.hash}
    if policy.noise_scale != 1.0:  # the default leaves the keys of earlier runs as they were
        meta["noise_scale"] = float(policy.noise_scale)
    h.update(json.dumps(meta, sort_keys=True, default=str).encode())
    for name, tensor in sorted(policy.model.state_dict().items()):
        t = tensor.detach().cpu().contiguous()
        h.update(f"{name}|{t.dtype}|{tuple(t.shape)}".encode())
        h.update(t.view(-1).view(torch.uint8).numpy().tobytes())  # byte view: bfloat16 has no numpy twin
    return h.hexdigest()


def device_tag(device: torch.device) -> str:
    """The device part of a cache key: ``"cpu"`` for any CPU, ``"<type>:<name>"`` for a CUDA GPU (its model),
    the device type otherwise."""
    if device.type == "cuda":
        return f"cuda:{torch.cuda.get_device_name(device)}"
    return device.type


class EpisodeCache:
    """Records and traces of one evaluation condition (see the module docs).

    Args:
        root: cache folder (``runs/eval_cache``).
        model: the policy's fingerprint (or a caller's own key for an in-memory policy).
        gate: gate spec.
        max_steps: step limit (0 = the task's).
        workers: batch width of the rollouts.
        expert_beta: share of steps the scripted expert acts (part of the key when not 0).
        device: where the policy runs, e.g. ``"cuda:NVIDIA H100"`` (part of the key when not ``"cpu"``;
            :func:`device_tag`).
        threads: torch's CPU thread count during the rollouts (part of the key when not 1, on the CPU only).
    """

    def __init__(
        self,
        root: str | Path,
        *,
        model: str,
        gate: str,
        max_steps: int,
        workers: int,
        expert_beta: float = 0.0,
        device: str = "cpu",
        threads: int = 1,
    ) -> None:
        if threads < 1:
            raise ValueError(f"threads must be >= 1, got {threads}")
        self.fields = {
            "format": RECORD_FORMAT,
            "model": model,
            "gate": gate,
            "max_steps": int(max_steps),
            "workers": int(workers),
            "tasks": task_versions(),
        }
        if expert_beta:  # the default leaves the keys of earlier runs as they were
            self.fields["expert_beta"] = float(expert_beta)
            self.fields["expert_trace"] = "executed"  # earlier traces held the policy's chunk
        if device != "cpu":  # likewise
            self.fields["device"] = device
        elif threads != 1:  # likewise: the keys of single-thread runs stay as they were
            self.fields["threads"] = int(threads)
        self.key = hashlib.sha256(json.dumps(self.fields, sort_keys=True).encode()).hexdigest()[:16]
        self.folder = Path(root) / self.key

    def _path(self, task: str, variant: str, seed: int, suffix: str) -> Path:
        return self.folder / task / variant / f"{int(seed)}{suffix}"

    def get(self, task: str, variant: str, seed: int) -> dict | None:
        path = self._path(task, variant, seed, ".json")
        if not path.is_file():
            return None
        try:
            return json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):  # a damaged entry is recomputed
            return None

    def get_trace(self, task: str, variant: str, seed: int) -> dict[str, np.ndarray] | None:
        path = self._path(task, variant, seed, ".npz")
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as data:
                return {k: data[k] for k in data.files}
        except (OSError, ValueError):
            return None

    def put(self, record: dict, trace: dict[str, np.ndarray] | None = None) -> None:
        if not (self.folder / "key.json").is_file():
            write_json_atomic(self.folder / "key.json", self.fields)
        task, variant, seed = record["task"], record["variant"], record["seed"]
        if trace is not None:  # the trace first: a record on disk always has its trace
            buf = io.BytesIO()
            np.savez_compressed(buf, **trace)
            write_bytes_atomic(self._path(task, variant, seed, ".npz"), buf.getvalue())
        write_json_atomic(self._path(task, variant, seed, ".json"), record)
