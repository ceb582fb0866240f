"""One decision-point sample schema for demonstrations and on-policy data, and their mixed replay.

Demonstrations are stored per control frame, on-policy data per replanning tick; both are converted to
this schema (a flat TensorDict, one row per decision point):

==================================  =============  ========================================================
key                                 shape          meaning
==================================  =============  ========================================================
observation keys                    (as the env)   ``("observation", "state")``, instruction ids and length
``("cond", "true", *)``             ``[Lm]`` ...   the annotated / true Semantic State ``S_t`` (memory,
                                                   memory_len, subtask, subtask_len)
``("cond", "predicted", *)``        ``[Lm]`` ...   the state the policy carried after its own decision
                                                   (= ``("cond", "true", *)`` for demonstrations)
``("prev", *)``                     ``[Lm]`` ...   ``S_{t-}``, the state the decision was taken from
``("target", "decision")``          ``[]``         UPDATE / KEEP (on-policy: ``labels.relabel``, or the
                                                   ``oracle`` gate's decision: :class:`StageLabels`)
``("target", "valid")``             ``[]``         False on the first decision of an episode (and, with
                                                   stage labels, before an env's first UPDATE is seen)
``("target", "generation")`` / len  ``[96]`` / []  ``Memory Add: ... Current Subtask: ...`` ids
``("vla_action", "chunk")``         ``[H, 12]``    demonstration chunk / the expert's relabelled chunk
``"action_is_pad"``                 ``[H]``        steps past the episode end
``("future", "state")`` / valid     ``[304]`` / [] world target (on-policy: not valid, no future frame)
``"onpolicy"``                      ``[]``         the source
==================================  =============  ========================================================
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase

from cogwam_rl import keys
from cogwam_rl.dataset import GENERATION_LEN, BatchSpec, DemoDataset
from cogwam_rl.envs.rewards import oracle_errors
from cogwam_rl.labels import parse_memory_text, relabel
from cogwam_rl.tokenizer import Tokenizer

SEM_NAMES = ("memory", "memory_len", "subtask", "subtask_len")
OBS_KEYS = (keys.STATE, keys.INSTRUCTION, keys.INSTRUCTION_LEN_KEY)


def _sem(td: TensorDictBase, prefix: tuple[str, ...] = ()) -> dict:
    return {n: td.get((*prefix, "semantic", n)) for n in SEM_NAMES}


def _truth(td: TensorDictBase) -> dict:
    return {
        "memory": td.get(keys.TRUE_MEMORY),
        "memory_len": td.get(keys.TRUE_MEMORY_LEN),
        "subtask": td.get(keys.TRUE_SUBTASK),
        "subtask_len": td.get(keys.TRUE_SUBTASK_LEN),
    }


def _put(out: TensorDict, group: str | tuple, values: dict) -> None:
    group = (group,) if isinstance(group, str) else group
    for n, v in values.items():
        out.set((*group, n), v.clone())


def _text(tok: Tokenizer, ids: torch.Tensor, n: torch.Tensor) -> str:
    return tok.decode(ids[: int(n)].tolist())


class StageLabels:
    """The ``oracle`` gate's decisions along the policy's own trajectories (``algo.decision_labels=stage``).

    UPDATE where the sim's true stage count differs from the one at the policy's last UPDATE (the forced
    first UPDATE of an episode included), KEEP elsewhere: the decision the ``oracle`` gate would take from
    the state the policy carries, whatever the state's content (:func:`cogwam_rl.envs.rewards.oracle_errors`,
    whose *needless* and *late* ticks are where the policy's decision departs from this label). The stage
    count at each env's last UPDATE is carried from one collector batch to the next; it is unknown before
    an env's first UPDATE is seen (after a resume), and those ticks are not valid labels.
    """

    def __init__(self) -> None:
        self.stage_at_update: torch.Tensor | None = None

    def __call__(self, data: TensorDictBase) -> tuple[torch.Tensor, torch.Tensor]:
        """``(labels, valid)``, ``[envs, T]`` int64 KEEP / UPDATE and bool, of a ``[envs, T]`` batch."""
        if data.ndim != 2:
            raise ValueError(f"stage labels need an [envs, time] collector batch, got {list(data.shape)}")
        labels, valid = [], []
        for t in range(data.shape[1]):
            errors = oracle_errors(data[:, t], self.stage_at_update)
            self.stage_at_update = errors.stage_at_update
            labels.append(errors.needed.long())
            valid.append(errors.known)
        return torch.stack(labels, 1), torch.stack(valid, 1)


def onpolicy_samples(
    data: TensorDictBase, tokenizer: Tokenizer, oracle: tuple[torch.Tensor, torch.Tensor] | None = None
) -> TensorDict:
    """Decision points of a collector batch (any batch shape) from an ``expert_relabel`` env. The decision
    targets are :func:`cogwam_rl.labels.relabel`'s (UPDATE where the carried state differs from the true
    one) or, given ``oracle`` (:class:`StageLabels`' ``(labels, valid)`` of this batch), the ``oracle``
    gate's; the generation target is always ``relabel``'s text."""
    flat = data.reshape(-1)
    n = flat.numel()
    out = TensorDict({}, batch_size=[n])
    for k in OBS_KEYS:
        out.set(k, flat.get(k).clone())
    truth, prev = _truth(flat), _sem(flat)
    _put(out, ("cond", "true"), truth)
    _put(out, ("cond", "predicted"), _sem(flat, ("next",)))
    _put(out, "prev", prev)
    decision = torch.zeros(n, dtype=torch.int64)
    gen = torch.full((n, GENERATION_LEN), tokenizer.pad_id, dtype=torch.int64)
    gen_len = torch.zeros(n, dtype=torch.int64)
    for i in range(n):
        d, text = relabel(
            parse_memory_text(_text(tokenizer, prev["memory"][i], prev["memory_len"][i])),
            _text(tokenizer, prev["subtask"][i], prev["subtask_len"][i]),
            parse_memory_text(_text(tokenizer, truth["memory"][i], truth["memory_len"][i])),
            _text(tokenizer, truth["subtask"][i], truth["subtask_len"][i]),
        )
        ids, length = tokenizer.encode_padded(text, GENERATION_LEN)
        decision[i], gen[i], gen_len[i] = d, torch.as_tensor(ids), length
    valid = flat.get(keys.N_DECISIONS) > 0
    if oracle is not None:
        decision, valid = oracle[0].reshape(-1), valid & oracle[1].reshape(-1)
    out.set(("target", "decision"), decision)
    out.set(("target", "valid"), valid)
    out.set(("target", "generation"), gen)
    out.set(("target", "generation_len"), gen_len)
    out.set(keys.ACTION, flat.get(keys.EXPERT_CHUNK).clone())
    out.set("action_is_pad", flat.get(keys.EXPERT_PAD).clone())
    out.set(("future", "state"), torch.zeros_like(flat.get(keys.STATE)))
    out.set(("future", "valid"), torch.zeros(n, dtype=torch.bool))
    out.set("onpolicy", torch.ones(n, dtype=torch.bool))
    return out


def offline_samples(
    dataset: DemoDataset, n: int, spec: BatchSpec, generator: torch.Generator | None = None
) -> TensorDict:
    """``n`` demonstration frames in the same schema (annotated ``S_t`` both as true and predicted)."""
    phys = dataset.physical_batch(n, spec, generator=generator)
    sem = dataset.semantic_at(phys.get("index"))
    out = TensorDict({}, batch_size=[n])
    for k in OBS_KEYS:
        out.set(k, phys.get(k))
    annotated = _sem(phys)
    _put(out, ("cond", "true"), annotated)
    _put(out, ("cond", "predicted"), annotated)
    _put(out, "prev", _sem(sem))
    for k in ("decision", "valid", "generation", "generation_len"):
        out.set(("target", k), sem.get(("target", k)))
    out.set(keys.ACTION, phys.get(keys.ACTION))
    out.set("action_is_pad", phys.get("action_is_pad"))
    out.set(("future", "state"), phys.get(("future", "state")))
    out.set(("future", "valid"), phys.get(("future", "valid")))
    out.set("onpolicy", torch.zeros(n, dtype=torch.bool))
    return out


def training_views(
    batch: TensorDictBase, rho: float, generator: torch.Generator | None = None
) -> tuple[TensorDict, TensorDict, torch.Tensor]:
    """``(physical batch, semantic batch, exposed rows)`` in the shapes the imitation objective reads.

    The action / world branches are conditioned on the predicted state on on-policy rows with probability
    ``rho`` (``exposed``), on the true state elsewhere; the semantic head reads ``S_{t-}`` and the true
    labels."""
    n = batch.batch_size[0]
    exposed = batch.get("onpolicy") & (torch.rand(n, generator=generator) < rho)
    phys = batch.select(*OBS_KEYS, keys.ACTION, "action_is_pad", ("future", "state"), ("future", "valid"))
    for name in SEM_NAMES:
        pred, true = batch.get(("cond", "predicted", name)), batch.get(("cond", "true", name))
        mask = exposed.reshape(n, *([1] * (pred.ndim - 1)))
        phys.set(("semantic", name), torch.where(mask, pred, true))
    sem = batch.select(*OBS_KEYS, "target")
    for name in SEM_NAMES:
        sem.set(("semantic", name), batch.get(("prev", name)))
    return phys, sem, exposed


class MixedReplay:
    """Offline and on-policy decision points in two TorchRL replay buffers, sampled at a fixed ratio:
    ``round(ratio x batch)`` rows from the on-policy buffer (none while it is empty), the rest offline.

    Args:
        offline: the demonstration samples (stored once).
        capacity: on-policy buffer size (oldest samples are overwritten, a FIFO like DAgger's aggregate
            with a horizon).
        ratio: on-policy share of each batch.
    """

    def __init__(self, offline: TensorDict, capacity: int, ratio: float) -> None:
        from torchrl.data import LazyTensorStorage, ReplayBuffer
        from torchrl.data.replay_buffers import RandomSampler

        if not 0.0 <= ratio <= 1.0:
            raise ValueError(f"the on-policy ratio must be in [0, 1], got {ratio}")
        self.ratio = float(ratio)
        self.offline = ReplayBuffer(storage=LazyTensorStorage(len(offline)), sampler=RandomSampler())
        self.offline.extend(offline)
        self.online = ReplayBuffer(storage=LazyTensorStorage(capacity), sampler=RandomSampler())

    def extend(self, samples: TensorDict) -> None:
        self.online.extend(samples)

    def sample(self, batch_size: int) -> TensorDict:
        n_on = round(self.ratio * batch_size) if len(self.online) else 0
        parts = []
        if n_on:
            parts.append(self.online.sample(n_on))
        if batch_size - n_on:
            parts.append(self.offline.sample(batch_size - n_on))
        return torch.cat(parts, 0) if len(parts) > 1 else parts[0]
