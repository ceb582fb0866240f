"""Closed-loop rollouts of a CogWAM policy for evaluation: one record (and one replay trace) per episode.

``workers`` envs run side by side and one batched policy call serves every running episode per replanning
step; a finished slot takes the next seed at once. The envs are in-process (``parallel=False``, the
default: the policy dominates the cost, see the README's "Evaluation" timings) or ``ParallelEnv`` workers
(``parallel=True``, per-worker seeds through ``reset(list_of_kwargs=...)``, TorchRL partial steps
``"_step"`` for the running rows). Both schedule episodes identically.

Determinism: the policy's action-noise generator is reseeded before every call from the seeds and ticks of
the rows in the call, so with ``workers=1`` an episode's record depends only on (policy, gate, seed,
step limit). With ``workers > 1`` a record also depends, at float-rounding level and through the noise, on
which episodes shared its batches (reproducible for the same seed list and ``workers``).

Episode record fields (JSON-ready):

===================================  =========================================================================
field                                meaning
===================================  =========================================================================
task, variant, seed, gate            what ran (seed: the env seed, from ``seed_for("evaluation", i)``)
semantic, workers, batch_rows        the model has a Semantic State; env slots; mean rows per policy call
success, ssr, score, unstable        the simulator's truth at the end (ssr 0-1, score 0-100)
length, steps                        control steps run; replanning steps (= decisions)
calls, regen, tokens                 semantic-model calls, UPDATEs, tokens decoded (episode counters)
parse_fail, truncated                generations that did not parse; memory items dropped on overflow
decide_ms, generate_ms, act_ms       mean per replanning step (ms; generate_ms is 0 on KEEP)
ticks, decisions                     control step of every decision; 0 KEEP / 1 UPDATE
boundaries, stage_texts              ticks where the true stage had changed; the true subtask at tick 0 and
                                     after each boundary (timeline labels)
updates                              ticks of the UPDATEs
noop_updates                         ticks of the UPDATEs after the first that wrote the carried state back
                                     unchanged (same memory and subtask text): regenerations that changed
                                     nothing (records cached before this field existed lack it)
sem_correct, sem_steps, sem_ok       replanning steps whose subtask after the decision equals the true subtask
                                     of that tick (normalised); steps counted; per step 0/1
===================================  =========================================================================

Trace (for video replay): ``actions [length, 12]`` float32 (what the env executed), and per tick ``tick``,
``memory`` and ``subtask`` (the policy's semantic state after the decision, as text).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Sequence

import numpy as np
import torch
from tensordict import TensorDictBase

from cogwam_rl import keys
from cogwam_rl.envs.rewards import noop_steps
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.envs.torchrl_env import policy_env_kwargs as env_kwargs
from cogwam_rl.labels import normalize
from cogwam_rl.policy import TIMING_ACT, TIMING_DECIDE, TIMING_GENERATE
from cogwam_rl.semantic_state import reset_values

EpisodeCallback = Callable[[dict, dict], None]


class _Episode:
    """The record of one running episode, filled tick by tick."""

    def __init__(self, task: str, variant: str, seed: int, td: TensorDictBase, policy) -> None:
        self.task, self.variant, self.seed, self.td = task, variant, int(seed), td
        self.tokenizer, self.semantic = policy.tokenizer, bool(policy.cfg.semantic)
        self.gate = policy.gate.spec
        self.ticks: list[int] = []
        self.decisions: list[int] = []
        self.boundaries: list[int] = []
        self.stage_texts: list[str] = []
        self.sem_ok: list[int] = []
        self.ms = {"decide_ms": 0.0, "generate_ms": 0.0, "act_ms": 0.0}
        self.actions: list[np.ndarray] = []
        self.memory: list[str] = []
        self.subtask: list[str] = []
        self.noop: list[int] = []
        self.rows = 0

    def _text(self, td: TensorDictBase, ids_key, len_key) -> str:
        n = int(td.get(len_key))
        return self.tokenizer.decode(td.get(ids_key)[:n].tolist())

    def observe(self, td: TensorDictBase, nxt: TensorDictBase, rows: int) -> None:
        """One replanning step: ``td`` the root after the policy call, ``nxt`` the env's next tick."""
        t = int(td.get(keys.STAGE_T))
        true_subtask = self._text(td, keys.TRUE_SUBTASK, keys.TRUE_SUBTASK_LEN)
        if not self.ticks:
            self.stage_texts.append(true_subtask)
        if bool(td.get(keys.STAGE_CHANGED)):
            self.boundaries.append(t)
            self.stage_texts.append(true_subtask)
        self.ticks.append(t)
        self.decisions.append(int(td.get(keys.GATE_DECISION)))
        for name, key in (
            ("decide_ms", TIMING_DECIDE),
            ("generate_ms", TIMING_GENERATE),
            ("act_ms", TIMING_ACT),
        ):
            self.ms[name] += float(td.get(key))
        self.rows += rows
        executed = int(nxt.get(keys.STAGE_STEPS))
        chunk = td.get(keys.ACTION)
        if bool(nxt.get(keys.EXPERT_EXECUTED, False)):  # DAgger's mixing: the env ran the expert's chunk
            chunk = td.get(keys.EXPERT_CHUNK)
        self.actions.append(chunk[:executed].numpy().astype(np.float32))
        if self.semantic:  # the state the chunk was generated under (next = after the decision)
            subtask = self._text(nxt, keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN)
            memory = self._text(nxt, keys.SEM_MEMORY, keys.SEM_MEMORY_LEN)
            if bool(noop_steps(td)):  # the reward's definition (gate fine-tuning's noop_cost)
                self.noop.append(t)
            self.subtask.append(subtask)
            self.memory.append(memory)
            self.sem_ok.append(int(normalize(subtask) == normalize(true_subtask)))
        else:
            self.subtask.append("")
            self.memory.append("")

    def finish(self, nxt: TensorDictBase, workers: int) -> tuple[dict, dict]:
        n = len(self.ticks)
        count = {name: int(nxt.get(key)) for name, key in _COUNTERS.items()}
        record = {
            "task": self.task,
            "variant": self.variant,
            "seed": self.seed,
            "gate": self.gate,
            "semantic": self.semantic,
            "workers": int(workers),
            "batch_rows": self.rows / max(n, 1),
            "success": bool(nxt.get(keys.STAGE_SUCCESS)),
            "ssr": float(nxt.get(keys.STAGE_SSR)),
            "score": float(nxt.get(keys.STAGE_SCORE)),
            "unstable": bool(nxt.get(keys.STAGE_UNSTABLE)),
            "length": int(nxt.get(keys.STAGE_T)),
            "steps": n,
            **count,
            **{name: total / max(n, 1) for name, total in self.ms.items()},
            "ticks": self.ticks,
            "decisions": self.decisions,
            "boundaries": self.boundaries,
            "stage_texts": self.stage_texts,
            "updates": [t for t, d in zip(self.ticks, self.decisions, strict=True) if d == keys.UPDATE],
            "noop_updates": self.noop,
            "sem_correct": int(sum(self.sem_ok)),
            "sem_steps": len(self.sem_ok),
            "sem_ok": self.sem_ok,
        }
        trace = {
            "actions": np.concatenate(self.actions) if self.actions else np.zeros((0, 12), np.float32),
            "tick": np.asarray(self.ticks, dtype=np.int64),
            "memory": np.asarray(self.memory, dtype=str),
            "subtask": np.asarray(self.subtask, dtype=str),
        }
        return record, trace


_COUNTERS = {
    "calls": keys.N_CALLS,
    "regen": keys.N_REGEN,
    "tokens": keys.N_TOKENS,
    "parse_fail": keys.N_PARSE_FAIL,
    "truncated": keys.N_TRUNCATED,
}


class _SerialSlots:
    """``n`` unbatched envs in this process."""

    def __init__(self, task: str, n: int, kwargs: dict) -> None:
        self.envs = [make_torchrl_env(task, **kwargs) for _ in range(n)]

    def reset(self, rows: list[int], seeds: list[int]) -> list[TensorDictBase]:
        return [self.envs[i].reset(seed=int(s)) for i, s in zip(rows, seeds, strict=True)]

    def step(self, rows: list[int], batch: TensorDictBase) -> list[TensorDictBase]:
        return [self.envs[i].step(batch[j]).get("next") for j, i in enumerate(rows)]

    def close(self) -> None:
        for env in self.envs:
            env.close()


class _ParallelSlots:
    """One ``ParallelEnv`` of ``n`` workers: partial resets with per-worker seeds, partial steps."""

    def __init__(self, task: str, n: int, kwargs: dict) -> None:
        self.env = make_torchrl_env(task, num_envs=n, parallel=True, **kwargs)
        self.n = n
        self.current: TensorDictBase | None = None
        self.reset_values = {k: v.expand(n, *v.shape) for k, v in reset_values(kwargs["tokenizer"]).items()}

    def reset(self, rows: list[int], seeds: list[int]) -> list[TensorDictBase]:
        mask = torch.zeros(self.n, 1, dtype=torch.bool)
        mask[rows] = True
        by_row = dict(zip(rows, seeds, strict=True))
        kwargs = [{"seed": int(by_row[i])} if i in by_row else {} for i in range(self.n)]
        if self.current is None:
            if len(rows) != self.n:
                raise RuntimeError("the first reset of a ParallelEnv slot pool must fill every slot")
            self.current = self.env.reset(list_of_kwargs=kwargs)
            return [self.current[i] for i in rows]
        # A partial reset through the outer env would lose the env's observations in TorchRL 0.14's
        # TensorDictPrimer (its callable-default branch returns only the primed keys), so the base env
        # resets the rows and the semantic reset values are written here.
        td = self.current.clone()
        td.set("_reset", mask)
        fresh = self.env.base_env.reset(td.select("_reset"), list_of_kwargs=kwargs)
        for key, value in self.reset_values.items():
            fresh.set(key, torch.where(_rows_mask(mask, value), value, td.get(key)))
        self.current = fresh
        return [self.current[i] for i in rows]

    def step(self, rows: list[int], batch: TensorDictBase) -> list[TensorDictBase]:
        full = batch[:1].expand(self.n).clone()  # rows that do not step carry a copy of row 0
        full[torch.as_tensor(rows)] = batch
        mask = torch.zeros(self.n, dtype=torch.bool)
        mask[rows] = True
        full.set("_step", mask)
        nxt = self.env.step(full).get("next")
        self.current = nxt.exclude(keys.REWARD)
        return [nxt[i] for i in rows]

    def close(self) -> None:
        self.env.close()


def _rows_mask(mask: torch.Tensor, like: torch.Tensor) -> torch.Tensor:
    return mask.reshape(mask.shape[0], *([1] * (like.ndim - 1)))


def _noise_seed(running: dict[int, _Episode], rows: list[int]) -> int:
    entropy = [v for i in rows for v in (running[i].seed, len(running[i].ticks))]
    return int(np.random.SeedSequence(entropy).generate_state(1)[0])


def run_episodes(
    policy,
    task: str,
    variant: str,
    seeds: Sequence[int],
    *,
    workers: int = 1,
    parallel: bool = False,
    max_steps: int = 0,
    expert_beta: float = 0.0,
    on_episode: EpisodeCallback | None = None,
) -> list[tuple[dict, dict]]:
    """Rolls out one episode per seed of ``task``/``variant``: ``[(record, trace), ...]`` in finishing order.

    Args:
        policy: a :class:`~cogwam_rl.policy.CogWAMPolicy` (its gate decides KEEP/UPDATE).
        seeds: env seeds.
        workers: envs run side by side (batch width of the policy call).
        parallel: ``ParallelEnv`` workers instead of in-process envs (only when ``workers > 1``).
        max_steps: control-step limit of an episode (0 = the task's).
        expert_beta: probability that a replanning step executes the scripted expert's chunk instead of
            the policy's (DAgger's ``beta``; the env's ``expert_relabel``). At 1 the expert does all the
            acting, while the policy still decides and generates its Semantic State at every tick: its
            semantic accuracy is then measured on the expert's states, without its own acting errors.
        on_episode: called with ``(record, trace)`` as each episode ends.
    """
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    if not 0.0 <= expert_beta <= 1.0:
        raise ValueError(f"expert_beta must be in [0, 1], got {expert_beta}")
    if not seeds:
        return []
    n = min(workers, len(seeds))
    kwargs = env_kwargs(policy, variant, max_steps)
    if expert_beta > 0:
        kwargs.update(expert_relabel=True, beta=float(expert_beta))
    slots = _ParallelSlots(task, n, kwargs) if parallel and n > 1 else _SerialSlots(task, n, kwargs)
    pending, running, results = deque(seeds), {}, []
    state_keys: list | None = None
    try:
        while pending or running:
            free = [i for i in range(n) if i not in running][: len(pending)]
            if free:
                new = [pending.popleft() for _ in free]
                for i, seed, td in zip(free, new, slots.reset(free, new), strict=True):
                    state_keys = state_keys or list(td.keys(True, True))
                    running[i] = _Episode(task, variant, seed, td.select(*state_keys), policy)
            rows = sorted(running)
            batch = torch.stack([running[i].td for i in rows])
            policy.generator.manual_seed(_noise_seed(running, rows))
            batch = policy(batch)
            for j, (i, nxt) in enumerate(zip(rows, slots.step(rows, batch), strict=True)):
                episode = running[i]
                episode.observe(batch[j], nxt, len(rows))
                if bool(nxt.get(keys.DONE).any()):
                    results.append(episode.finish(nxt, workers))
                    del running[i]
                    if on_episode is not None:
                        on_episode(*results[-1])
                else:
                    episode.td = nxt.select(*state_keys)
    finally:
        slots.close()
    return results
