"""Demonstration datasets: loading (``TensorDict.load_memmap``, never unpickling), decision labels,
the physical and semantic batch samplers, and the UPDATE-share guard.

Decision labels are derived at load time from frames ``t`` and ``t - offset`` (official contract, paper
App. C): UPDATE where ``t < offset`` or the subtask or completed-events text differs from ``offset``
frames earlier. Frames with ``t < offset`` are not *valid* for the decision loss and the scoring, but
they stay in the generation pool (in ``sequence_press`` they are where the order is seen).

Semantic batches come from a boundary-aware sampler over decision points on the replanning phase
(``t % replan_interval == 0``): an UPDATE pool, a hard-KEEP pool (KEEP one replanning interval before or
after an UPDATE) and a random-KEEP pool, drawn 2 / 2 / 2 by default, like the official loader.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict

from . import keys
from .labels import MEMORY_NONE, SUBTASK_START, generation_target, memory_increment, parse_memory_text
from .tokenizer import Tokenizer

LAYOUT_VERSION = "cogwam-demos-1"
GENERATION_LEN = 96
POOLS = ("update", "hard_keep", "random_keep")


def canonical_shards(meta: dict) -> dict:
    """``meta`` with its shards in name order (``<task>-<variant>-<NNNN>``), in place.

    Parallel demo workers record their shards in the order they finish, so two runs of the same
    ``cogwam-rl demos`` list the same shards in different orders; the frame order (and with it which frames
    a seeded sampler draws) must not depend on that.
    """
    meta["shards"] = sorted(meta["shards"], key=lambda s: s["name"])
    return meta


def load_shards(path: Path, meta: dict) -> TensorDict:
    """Every shard of a dataset, concatenated in shard order (memory-mapped files read into memory)."""
    tds = [TensorDict.load_memmap(path / "shards" / s["name"]) for s in meta["shards"] if s["frames"] > 0]
    if not tds:
        raise ValueError(f"dataset {path} holds no frames")
    return torch.cat([td.to_tensordict() for td in tds])


def frame_decision_labels(td: TensorDict, offset: int = 10) -> tuple[torch.Tensor, torch.Tensor]:
    """``(labels, valid)`` per frame of a concatenation of whole episodes (``[N]`` int64 / bool).

    Token ids are compared, which equals comparing N1-normalised texts because the tokenizer
    normalises (casefolds, collapses whitespace) before encoding and the texts share one construction.
    """
    frame = td.get("frame")
    n = frame.shape[0]
    valid = frame >= offset
    prev = torch.arange(n) - offset
    prev = prev.clamp_min(0)
    changed = torch.zeros(n, dtype=torch.bool)
    for key in (("text", "subtask"), ("text", "complete")):
        ids = td.get(key)
        changed |= (ids != ids[prev]).any(-1)
    labels = torch.where(valid, changed, torch.ones_like(changed)).long()
    return labels, valid


def decision_points(td: TensorDict, replan_interval: int = 10) -> torch.Tensor:
    """Indices of the frames on the replanning phase (``frame % replan_interval == 0``)."""
    return torch.nonzero(td.get("frame") % replan_interval == 0).squeeze(-1)


def compute_stats(path: Path, meta: dict, replan_interval: int = 10, offset: int = 10) -> tuple[dict, dict]:
    """Normalisation statistics (train split) and a per-task summary (frames, episodes, UPDATE share)."""
    td = load_shards(path, meta)
    split = _frame_split(meta, len(td))
    train = td[torch.from_numpy(split == "train")] if (split == "train").any() else td
    state, action = train.get(keys.STATE).double(), train.get("action").double()
    stats = {
        "state_mean": state.mean(0).tolist(),
        "state_std": state.std(0).clamp_min(1e-6).tolist(),
        "action_mean": action.mean(0).tolist(),
        "action_std": action.std(0).clamp_min(1e-6).tolist(),
        "action_min": action.min(0).values.tolist(),
        "action_max": action.max(0).values.tolist(),
    }
    labels, valid = frame_decision_labels(td, offset)
    dps = decision_points(td, replan_interval)
    tasks = _frame_tasks(meta, len(td))
    summary = {}
    for task in sorted(set(tasks.tolist())):
        mine = dps[torch.from_numpy(tasks[dps.numpy()] == task)]
        scored = mine[valid[mine]]
        shards = [s for s in meta["shards"] if s["task"] == task]
        summary[task] = {
            "episodes": sum(len(s["episodes"]) for s in shards),
            "attempted": sum(s["attempted"] for s in shards),
            "frames": sum(s["frames"] for s in shards),
            "decision_points": int(len(scored)),
            "update_share": float(labels[scored].float().mean()) if len(scored) else 0.0,
        }
    return stats, summary


def _frame_split(meta: dict, n: int) -> np.ndarray:
    out = np.empty(n, dtype=object)
    base = 0
    for shard in meta["shards"]:
        for ep in shard["episodes"]:
            out[base + ep["start"] : base + ep["start"] + ep["length"]] = ep["split"]
        base += shard["frames"]
    return out


def _frame_tasks(meta: dict, n: int) -> np.ndarray:
    out = np.empty(n, dtype=object)
    base = 0
    for shard in meta["shards"]:
        out[base : base + shard["frames"]] = shard["task"]
        base += shard["frames"]
    return out


@dataclass
class BatchSpec:
    """Sizes of the two streams (paper Sec. 3.5: a physical batch over frames and a semantic batch)."""

    horizon: int = 25
    future_stride: int = 16
    semantic_counts: tuple[int, int, int] = (2, 2, 2)


class DemoDataset:
    """A split of a ``cogwam-rl demos`` dataset with its samplers.

    Args:
        path: dataset folder.
        split: ``"train"``, ``"val"`` or ``"all"``.
        offset: decision-label offset (frames).
        replan_interval: spacing of decision points.
        update_share_band: allowed ``[low, high]`` UPDATE share over valid decision points.
        allow_update_share: load even when the share is outside the band (explicit override).
        tasks: keep only these tasks' episodes (None = every task of the dataset).
    """

    def __init__(
        self,
        path: str | Path,
        split: str = "train",
        *,
        offset: int = 10,
        replan_interval: int = 10,
        update_share_band: tuple[float, float] = (0.05, 0.95),
        allow_update_share: bool = False,
        tasks: list[str] | tuple[str, ...] | None = None,
    ) -> None:
        self.path = Path(path)
        meta_path = self.path / "metadata.json"
        if not meta_path.is_file():
            raise FileNotFoundError(f"no dataset at {self.path} (missing metadata.json)")
        self.meta = canonical_shards(json.loads(meta_path.read_text()))
        if self.meta.get("layout_version") != LAYOUT_VERSION:
            raise ValueError(
                f"{self.path}: layout {self.meta.get('layout_version')!r}, expected {LAYOUT_VERSION!r}"
            )
        if not self.meta.get("complete"):
            raise ValueError(
                f"{self.path} is incomplete: rerun `cogwam-rl demos` with the same settings to resume"
            )
        if split not in ("train", "val", "all"):
            raise ValueError(f"unknown split {split!r}; valid: train, val, all")
        self.tokenizer = Tokenizer.load(self.path / "tokenizer.json")
        if self.tokenizer.hash != self.meta["vocab_hash"]:
            raise ValueError(f"{self.path}/tokenizer.json does not match the dataset's vocabulary hash")
        self.offset, self.replan_interval = offset, replan_interval
        td = load_shards(self.path, self.meta)
        frame_split = _frame_split(self.meta, len(td))
        keep = np.ones(len(td), bool) if split == "all" else frame_split == split
        frame_tasks = _frame_tasks(self.meta, len(td))
        if tasks:
            present = sorted(set(frame_tasks.tolist()))
            missing = sorted(set(tasks) - set(present))
            if missing:
                raise ValueError(f"{self.path} holds no episodes of {missing}; it has {present}")
            keep &= np.isin(frame_tasks, list(tasks))
        if not keep.any():
            raise ValueError(f"{self.path} has no frames in split {split!r}")
        self.tasks = sorted(set(frame_tasks[keep].tolist()))
        self.frame_tasks = frame_tasks[keep]
        self._frame_weight: torch.Tensor | None = None  # set_task_weights; None = uniform over frames
        self._semantic_weighted = True  # set_task_weights(semantic=False): the semantic batch uniform
        labels, valid = frame_decision_labels(td, offset)  # on whole episodes, before selecting
        self.td = td[torch.from_numpy(keep)]
        self.labels, self.valid = labels[torch.from_numpy(keep)], valid[torch.from_numpy(keep)]
        frame = self.td.get("frame")
        # episode bounds per frame (episodes are contiguous)
        starts = torch.nonzero(frame == 0).squeeze(-1)
        ends = torch.cat([starts[1:], torch.tensor([len(frame)])])
        ep_of = torch.bucketize(torch.arange(len(frame)), starts, right=True) - 1
        self.ep_start, self.ep_end = starts[ep_of], ends[ep_of]
        self._build_pools()
        self._check_update_share(update_share_band, allow_update_share)

    @classmethod
    def concat(cls, datasets: list[DemoDataset]) -> DemoDataset:
        """One dataset over several (e.g. ``data=[DIR, ...]``): frames concatenated, pools rebuilt.

        The parts must share the vocabulary, the label offset and the replanning interval.
        """
        if not datasets:
            raise ValueError("concat needs at least one dataset")
        if len(datasets) == 1:
            return datasets[0]
        first = datasets[0]
        for d in datasets[1:]:
            if d.tokenizer.hash != first.tokenizer.hash:
                raise ValueError(
                    f"{d.path} and {first.path} use different vocabularies; generate them with one tokenizer"
                )
            if (d.offset, d.replan_interval) != (first.offset, first.replan_interval):
                raise ValueError(f"{d.path} and {first.path} differ in offset or replan_interval")
        out = cls.__new__(cls)
        out.path = Path("+".join(str(d.path) for d in datasets))
        out.meta = {"parts": [d.meta for d in datasets], "stats": first.meta.get("stats")}
        out.tokenizer, out.offset, out.replan_interval = first.tokenizer, first.offset, first.replan_interval
        out.tasks = sorted({t for d in datasets for t in d.tasks})
        out.frame_tasks = np.concatenate([d.frame_tasks for d in datasets])
        out._frame_weight = None
        out.td = torch.cat([d.td for d in datasets])
        out.labels = torch.cat([d.labels for d in datasets])
        out.valid = torch.cat([d.valid for d in datasets])
        shifts, base = [], 0
        for d in datasets:
            shifts.append(base)
            base += len(d)
        out.ep_start = torch.cat([d.ep_start + s for d, s in zip(datasets, shifts, strict=True)])
        out.ep_end = torch.cat([d.ep_end + s for d, s in zip(datasets, shifts, strict=True)])
        out._build_pools()
        return out

    def state_stats(self) -> tuple[torch.Tensor, torch.Tensor]:
        """``(mean, std)`` ``[state_dim]`` of the state over this split's frames (the encoder's input
        normalisation; it travels with the checkpoint as encoder buffers)."""
        state = self.td.get(keys.STATE).double()
        return state.mean(0).float(), state.std(0).clamp_min(1e-6).float()

    # -- sizes and guard ---------------------------------------------------------------------------
    def __len__(self) -> int:
        return len(self.td)

    @property
    def stats(self) -> dict:
        return self.meta["stats"]

    @property
    def update_share(self) -> float:
        scored = self.decision_points[self.valid[self.decision_points]]
        return float(self.labels[scored].float().mean()) if len(scored) else 0.0

    def _check_update_share(self, band: tuple[float, float], allow: bool) -> None:
        share, (lo, hi) = self.update_share, band
        if not lo <= share <= hi and not allow:
            raise ValueError(
                f"{self.path}: UPDATE share of valid decision points is {share:.3f}, outside the "
                f"configured band [{lo}, {hi}]; a decision head trained on it would collapse. "
                "Fix the data or pass allow_update_share=True to override"
            )

    # -- task weights --------------------------------------------------------------------------------
    def set_task_weights(self, weights: dict[str, float] | None, semantic: bool = True) -> dict[str, float]:
        """Draws each frame of task ``t`` with relative weight ``weights[t]`` (1 for a task not named) in
        the physical batch and, with ``semantic`` (default), in every pool of the semantic batch too
        (``semantic=False``: the semantic batch keeps its uniform draws). ``None`` or ``{}`` restores
        uniform draws over frames (and the exact random stream of a dataset without weights).

        Returns:
            each task's expected share of the physical batch, ``{task: share}``.

        Raises:
            ValueError: a task the dataset does not hold, a negative or non-finite weight, every frame at
            weight 0, or a semantic pool left with no frame of positive weight.
        """
        self._semantic_weighted = bool(semantic)
        weights = dict(weights or {})
        unknown = sorted(set(weights) - set(self.tasks))
        if unknown:
            raise ValueError(f"task_weights names {unknown}, not in the data; its tasks: {self.tasks}")
        bad = {t: w for t, w in weights.items() if not (np.isfinite(w) and w >= 0)}
        if bad:
            raise ValueError(f"task_weights must be finite and >= 0, got {bad}")
        if not weights or all(w == 1 for w in weights.values()):
            self._frame_weight = None
        else:
            per_frame = np.array([float(weights.get(t, 1.0)) for t in self.frame_tasks])
            if per_frame.sum() <= 0:
                raise ValueError(f"task_weights {weights} leave no frame to draw")
            for name, pool in self.pools.items() if semantic else ():
                if len(pool) and per_frame[pool.numpy()].sum() <= 0:
                    raise ValueError(f"task_weights {weights} leave the {name} pool with no frame to draw")
            self._frame_weight = torch.from_numpy(per_frame)
        return self.task_shares()

    def task_shares(self) -> dict[str, float]:
        """Each task's expected share of the physical batch under the current task weights."""
        w = np.ones(len(self.td)) if self._frame_weight is None else self._frame_weight.numpy()
        mass = {t: float(w[self.frame_tasks == t].sum()) for t in self.tasks}
        total = sum(mass.values())
        return {t: m / total for t, m in mass.items()}

    def _draw(
        self, candidates: torch.Tensor | None, count: int, generator, semantic: bool = False
    ) -> torch.Tensor:
        """``count`` frame indices drawn with replacement from ``candidates`` (None = every frame),
        uniformly or by the task weights (for the semantic batch, ``semantic``, only if they apply to it)."""
        if self._frame_weight is None or (semantic and not self._semantic_weighted):
            n = len(self.td) if candidates is None else len(candidates)
            pick = torch.randint(n, (count,), generator=generator)
        elif count == 0:
            return torch.empty(0, dtype=torch.int64)
        else:
            w = self._frame_weight if candidates is None else self._frame_weight[candidates]
            pick = torch.multinomial(w, count, replacement=True, generator=generator)
        return pick if candidates is None else candidates[pick]

    # -- pools -------------------------------------------------------------------------------------
    def _build_pools(self) -> None:
        dps = decision_points(self.td, self.replan_interval)
        self.decision_points = dps
        lab, val = self.labels[dps], self.valid[dps]
        is_update = lab == 1
        # neighbours one replanning interval before / after, inside the same episode
        before = dps - self.replan_interval
        after = dps + self.replan_interval
        near = torch.zeros(len(dps), dtype=torch.bool)
        for nb in (before, after):
            inside = (nb >= self.ep_start[dps]) & (nb < self.ep_end[dps])
            nb_c = nb.clamp(0, len(self.td) - 1)
            near |= (
                inside & (self.labels[nb_c] == 1) & (self.td.get("frame")[nb_c] % self.replan_interval == 0)
            )
        keep_ok = (~is_update) & val
        self.pools = {
            "update": dps[is_update],  # includes t < offset: generation only (valid False)
            "hard_keep": dps[keep_ok & near],
            "random_keep": dps[keep_ok & ~near],
        }

    # -- batches -----------------------------------------------------------------------------------
    def _observation(self, idx: torch.Tensor) -> TensorDict:
        cols = [keys.STATE, keys.INSTRUCTION, keys.INSTRUCTION_LEN_KEY, keys.STAGE_MASK, keys.STAGE_DONE]
        cols += [k for k in self.td.keys(True, True) if isinstance(k, tuple) and k[:2] == keys.IMAGE]
        return self.td[idx].select(*[c for c in cols if c in self.td.keys(True, True)])

    def physical_batch(
        self, batch_size: int, spec: BatchSpec | None = None, generator: torch.Generator | None = None
    ) -> TensorDict:
        """Frames sampled uniformly (or by :meth:`set_task_weights`), with action-chunk targets masked at
        episode ends and the future observation ``future_stride`` frames ahead (the world branch's target).

        Returns keys: the observation keys, ``keys.ACTION`` ``[B, H, 12]``, ``"action_is_pad"`` ``[B, H]``,
        ``("future", "state")`` ``[B, 304]``, ``("future", "valid")`` ``[B]``, the annotated semantic
        state at the frame (``keys.SEM_*``) and the frame ``"index"`` ``[B]`` (for
        :meth:`previous_state`).
        """
        idx = self._draw(None, batch_size, generator)
        return self._physical(idx, spec or BatchSpec())

    def physical_at(self, idx: torch.Tensor, spec: BatchSpec | None = None) -> TensorDict:
        """The keys of :meth:`physical_batch` at the given frames ``idx`` ``[B]`` (e.g. every held-out
        frame of a task, in order, for an offline measurement)."""
        idx = torch.as_tensor(idx, dtype=torch.int64)
        if idx.ndim != 1 or (len(idx) and (int(idx.min()) < 0 or int(idx.max()) >= len(self.td))):
            raise ValueError(
                f"idx must be 1-D frame indices in [0, {len(self.td)}), got shape {tuple(idx.shape)}"
            )
        return self._physical(idx, spec or BatchSpec())

    def _physical(self, idx: torch.Tensor, spec: BatchSpec) -> TensorDict:
        # the training hot path: indices drawn in range by physical_batch, checked by physical_at
        out = self._observation(idx)
        steps = idx[:, None] + torch.arange(spec.horizon)[None]
        end = self.ep_end[idx][:, None]
        pad = steps >= end
        actions = self.td.get("action")[torch.minimum(steps, end - 1)]
        actions[pad] = 0.0
        out.set(keys.ACTION, actions)
        out.set("action_is_pad", pad)
        fut = idx + spec.future_stride
        fut_ok = fut < self.ep_end[idx]
        out.set(("future", "state"), self.td.get(keys.STATE)[torch.minimum(fut, self.ep_end[idx] - 1)])
        out.set(("future", "valid"), fut_ok)
        self._set_annotated(out, idx)
        out.set("index", idx)
        return out

    def previous_state(self, idx: torch.Tensor) -> TensorDict:
        """The annotated previous semantic state ``S_{t-}`` of frames ``idx`` (the annotation ``offset``
        frames earlier; the reset state for ``t < offset``) under the ``keys.SEM_*`` keys."""
        out = TensorDict({}, batch_size=[len(idx)])
        prev_c = (idx - self.offset).clamp_min(0)
        fresh = self.td.get("frame")[idx] < self.offset
        reset = self._reset_ids()
        for key, src in ((keys.SEM_MEMORY, ("text", "complete")), (keys.SEM_SUBTASK, ("text", "subtask"))):
            ids = self.td.get(src)[prev_c].clone()
            lens = self.td.get((src[0], src[1] + "_len"))[prev_c].clone()
            ids[fresh], lens[fresh] = reset[key]
            out.set(key, ids)
            out.set((key[0], key[1] + "_len"), lens)
        return out

    def _set_annotated(self, out: TensorDict, idx: torch.Tensor) -> None:
        out.set(keys.SEM_MEMORY, self.td.get(("text", "complete"))[idx])
        out.set(keys.SEM_MEMORY_LEN, self.td.get(("text", "complete_len"))[idx])
        out.set(keys.SEM_SUBTASK, self.td.get(("text", "subtask"))[idx])
        out.set(keys.SEM_SUBTASK_LEN, self.td.get(("text", "subtask_len"))[idx])

    def semantic_batch(
        self, spec: BatchSpec | None = None, generator: torch.Generator | None = None
    ) -> TensorDict:
        """Decision points drawn from the three pools (``spec.semantic_counts``), with the previous
        semantic state ``S_{t-}`` (annotation at ``t - offset``; the reset state for ``t < offset``), the
        decision label and validity, and the generation target ``Memory Add: ... Current Subtask: ...``.
        """
        spec = spec or BatchSpec()
        chosen, pool_ids = [], []
        for p, (name, count) in enumerate(zip(POOLS, spec.semantic_counts, strict=True)):
            pool = self.pools[name]
            if count and len(pool) == 0:
                raise ValueError(f"{self.path}: the {name} pool is empty")
            pick = self._draw(pool, count, generator, semantic=True)
            chosen.append(pick)
            pool_ids.append(torch.full((count,), p))
        out = self.semantic_at(torch.cat(chosen))
        out.set(("target", "pool"), torch.cat(pool_ids))
        return out

    def semantic_at(self, idx: torch.Tensor) -> TensorDict:
        """The semantic-batch keys of :meth:`semantic_batch` (without ``("target", "pool")``) at frames
        ``idx`` (validation walks every decision point with it)."""
        out = self._observation(idx)
        out.update(self.previous_state(idx))
        prev_c = (idx - self.offset).clamp_min(0)
        fresh = self.td.get("frame")[idx] < self.offset
        out.set(("target", "decision"), self.labels[idx])
        out.set(("target", "valid"), self.valid[idx])
        gen = [
            self._generation_target(int(i), int(p), bool(f))
            for i, p, f in zip(idx, prev_c, fresh, strict=True)
        ]
        out.set(("target", "generation"), torch.stack([g[0] for g in gen]))
        out.set(("target", "generation_len"), torch.stack([g[1] for g in gen]))
        return out

    def _reset_ids(self) -> dict:
        m, m_len = self.tokenizer.encode_padded(MEMORY_NONE, keys.MEMORY_LEN)
        s, s_len = self.tokenizer.encode_padded(SUBTASK_START, keys.SUBTASK_LEN)
        return {
            keys.SEM_MEMORY: (torch.as_tensor(m), torch.tensor(m_len)),
            keys.SEM_SUBTASK: (torch.as_tensor(s), torch.tensor(s_len)),
        }

    def _text(self, key: tuple[str, str], i: int) -> str:
        n = int(self.td.get((key[0], key[1] + "_len"))[i])
        return self.tokenizer.decode(self.td.get(key)[i, :n].tolist())

    def _generation_target(self, i: int, prev: int, fresh: bool) -> tuple[torch.Tensor, torch.Tensor]:
        """``(ids [GENERATION_LEN], length)`` of frame ``i``'s target, memoised: a pure function of the
        frames' texts, rebuilt from strings otherwise at every semantic and scheduled-sampling batch
        (about 1 KB per frame asked for: 140 MB if all 140k frames of the 300-demo suite are)."""
        cache = self.__dict__.setdefault("_targets", {})
        key = (i, prev, fresh)
        if key not in cache:
            cache[key] = self._build_generation_target(i, prev, fresh)
        return cache[key]

    def _build_generation_target(self, i: int, prev: int, fresh: bool) -> tuple[torch.Tensor, torch.Tensor]:
        cur_items = parse_memory_text(self._text(("text", "complete"), i))
        prev_items = [] if fresh else parse_memory_text(self._text(("text", "complete"), prev))
        text = generation_target(memory_increment(prev_items, cur_items), self._text(("text", "subtask"), i))
        ids, n = self.tokenizer.encode_padded(text, GENERATION_LEN)
        return torch.as_tensor(ids), torch.tensor(n)


def generation_mask(
    decision: torch.Tensor, gen_on_keep: float, generator: torch.Generator | None = None
) -> torch.Tensor:
    """Which semantic samples train the generation head: every UPDATE, and each KEEP with probability
    ``gen_on_keep`` (its target is ``Memory Add: none.`` with the unchanged subtask).

    Args:
        decision: ``[N]`` decision labels (1 = UPDATE) of a semantic batch.
        gen_on_keep: probability in ``[0, 1]``.
    """
    if not 0.0 <= gen_on_keep <= 1.0:
        raise ValueError(f"gen_on_keep must be in [0, 1], got {gen_on_keep}")
    keep_draw = torch.rand(decision.shape, generator=generator) < gen_on_keep
    return (decision == 1) | keep_draw
