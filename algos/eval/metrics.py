"""Evaluation metrics from episode records (the paper's Sec. 4 tables) and paired statistics.

An episode record is a flat dict written by :mod:`cogwam_rl.algos.eval.rollout` (see its docs for every
field). Metrics per group (``"<task>/<variant>"``):

=========================  ===================================================================================
metric                     definition
=========================  ===================================================================================
``sr``                     success rate, percent of *stable* episodes (unstable ones are counted in
                           ``unstable`` and left out of the SR / SSR / Score denominators)
``ssr``                    stage success rate, mean share of completed stages, percent, stable episodes
``score``                  mean 0-100 milestone score with partial credit, stable episodes
``calls_per_episode``      semantic-model calls per episode (one decision forward per replanning step, plus
                           one generation per regenerating UPDATE: the paper's "Total")
``regen_per_episode``      UPDATEs per episode (the paper's "Regen."), the forced first one included
``needless_per_episode``   UPDATEs per episode that are neither the forced first one (tick 0) nor the first
                           UPDATE at or after a true stage boundary (:func:`needless_updates`): the
                           regenerations that no transition asked for; ``needless_success_per_episode`` and
                           ``needless_failed_per_episode`` split them by the outcome of stable episodes
                           (failed rollouts reach states the demonstrations never show)
``noop_per_episode``       UPDATEs per episode that wrote the carried state back unchanged (record field
                           ``noop_updates``), split likewise into ``noop_success_per_episode`` and
                           ``noop_failed_per_episode``; None when a record predates the field
``tokens_per_step``        tokens decoded per replanning step (0 on KEEP)
``decide_ms`` ...          mean wall time per replanning step of the decide / generate / act stages (ms;
                           ``latency_ms`` is their sum); with ``workers > 1`` one batched call serves several
                           envs and its time is counted for each of them
``delay_steps``            transition delay: for every true stage boundary, control steps from the replanning
                           tick at which the boundary is first observable (the first tick at or after it,
                           where ``("stage", "changed")`` is set) to the first UPDATE at or after that tick,
                           i.e. the first regeneration that sees the new stage; a multiple of the replanning
                           interval, 0 for the ``oracle`` and ``sync`` gates by construction. Boundaries with
                           no UPDATE before the episode ends count in ``missed_transitions``, not in the mean.
``delay_ms``               ``delay_steps`` x 40 ms of control time (25 Hz)
``sem_acc``                percent of replanning steps whose semantic subtask after the decision (the state
                           the chunk is generated under) equals the true subtask of the observed tick
                           (compared in normalised form, ``labels.normalize``)
=========================  ===================================================================================

A model without a Semantic State (``semantic=False``) has ``None`` (n/a) for the semantic metrics. The
overall entry (the "Average" row) is the mean over groups of each metric (groups weigh equally, as the
paper's average over tasks).
"""

from __future__ import annotations

from bisect import bisect_left
from collections.abc import Iterable, Sequence

import numpy as np

from cogwam_rl.envs.base import CONTROL_HZ

CONTROL_MS = 1000.0 / CONTROL_HZ
"""Simulated time of one control step (ms): 40 at 25 Hz."""
SEMANTIC_METRICS = (
    "calls_per_episode",
    "regen_per_episode",
    "needless_per_episode",
    "needless_success_per_episode",
    "needless_failed_per_episode",
    "noop_per_episode",
    "noop_success_per_episode",
    "noop_failed_per_episode",
    "tokens_per_step",
    "parse_fail_per_episode",
    "delay_steps",
    "delay_ms",
    "sem_acc",
)


def group_key(record: dict) -> str:
    return f"{record['task']}/{record['variant']}"


def _answering_updates(boundaries: Sequence[int], ups: Sequence[int]) -> list[int | None]:
    """For each boundary, the tick of the first UPDATE at or after it (``None``: none before the end);
    ``ups`` sorted."""
    out: list[int | None] = []
    for b in boundaries:
        i = bisect_left(ups, b)
        out.append(None if i == len(ups) else int(ups[i]))
    return out


def transition_delays(boundaries: Sequence[int], updates: Sequence[int]) -> tuple[list[int], int]:
    """Delay of each true stage boundary (see the module table): ``(delays in control steps, missed)``.

    Args:
        boundaries: replanning ticks (control steps) at which a stage change is first observable.
        updates: ticks of the UPDATE decisions.
    """
    answers = _answering_updates(boundaries, sorted(updates))
    delays = [u - b for b, u in zip(boundaries, answers, strict=True) if u is not None]
    return delays, answers.count(None)


def needless_update_ticks(boundaries: Sequence[int], updates: Sequence[int]) -> list[int]:
    """The ticks of the UPDATEs that no true transition asked for (see the module table), sorted.

    An UPDATE is needed when it is the forced first one (tick 0) or the first UPDATE at or after some true
    stage boundary (the one that the transition delay measures); two boundaries inside one replanning
    interval need one UPDATE between them.

    Args:
        boundaries: replanning ticks (control steps) at which a stage change is first observable.
        updates: ticks of the UPDATE decisions.
    """
    ups = sorted(set(updates))
    needed = ({0} & set(ups)) | set(_answering_updates(boundaries, ups))
    return [u for u in ups if u not in needed]


def needless_updates(boundaries: Sequence[int], updates: Sequence[int]) -> int:
    """How many UPDATEs no true transition asked for: ``len(needless_update_ticks(...))``."""
    return len(needless_update_ticks(boundaries, updates))


def _mean(values: Iterable[float]) -> float | None:
    values = [v for v in values if v is not None]
    return float(np.mean(values)) if values else None


def _ratio(num: float, den: float) -> float | None:
    return float(num / den) if den else None


def group_metrics(records: Sequence[dict]) -> dict:
    """Metrics of one group of episodes (see the module table)."""
    stable = [r for r in records if not r["unstable"]]
    steps = sum(r["steps"] for r in records)
    out: dict = {
        "episodes": len(records),
        "unstable": len(records) - len(stable),
        "sr": _mean(100.0 * bool(r["success"]) for r in stable),
        "ssr": _mean(100.0 * r["ssr"] for r in stable),
        "score": _mean(r["score"] for r in stable),
        "length": _mean(r["length"] for r in records),
        "steps_per_episode": _mean(r["steps"] for r in records),
    }
    for stage in ("decide_ms", "generate_ms", "act_ms"):
        out[stage] = _ratio(sum(r[stage] * r["steps"] for r in records), steps)
    parts = [out[s] for s in ("decide_ms", "generate_ms", "act_ms")]
    out["latency_ms"] = float(sum(parts)) if None not in parts else None
    if not any(r["semantic"] for r in records):
        return out | dict.fromkeys(SEMANTIC_METRICS) | {"transitions": 0, "missed_transitions": 0}
    delays, missed = [], 0
    for r in records:
        d, m = transition_delays(r["boundaries"], r["updates"])
        delays += d
        missed += m
    out.update(
        {
            "calls_per_episode": _mean(r["calls"] for r in records),
            "regen_per_episode": _mean(r["regen"] for r in records),
            **_needless(records, stable),
            **_noop(records, stable),
            "tokens_per_step": _ratio(sum(r["tokens"] for r in records), steps),
            "parse_fail_per_episode": _mean(r["parse_fail"] for r in records),
            "delay_steps": _mean(delays),
            "delay_ms": None if not delays else CONTROL_MS * float(np.mean(delays)),
            "sem_acc": _ratio(
                100.0 * sum(r["sem_correct"] for r in records), sum(r["sem_steps"] for r in records)
            ),
            "transitions": len(delays) + missed,
            "missed_transitions": missed,
        }
    )
    return out


def _needless(records: Sequence[dict], stable: Sequence[dict]) -> dict:
    def mean(rs):
        return _mean(needless_updates(r["boundaries"], r["updates"]) for r in rs)

    return {
        "needless_per_episode": mean(records),
        "needless_success_per_episode": mean(r for r in stable if r["success"]),
        "needless_failed_per_episode": mean(r for r in stable if not r["success"]),
    }


def _noop(records: Sequence[dict], stable: Sequence[dict]) -> dict:
    if any("noop_updates" not in r for r in records):  # cached before the field existed
        return {"noop_per_episode": None, "noop_success_per_episode": None, "noop_failed_per_episode": None}

    def mean(rs):
        return _mean(len(r["noop_updates"]) for r in rs)

    return {
        "noop_per_episode": mean(records),
        "noop_success_per_episode": mean(r for r in stable if r["success"]),
        "noop_failed_per_episode": mean(r for r in stable if not r["success"]),
    }


def summarize(records: Sequence[dict]) -> dict:
    """``{"groups": {"<task>/<variant>": metrics}, "overall": metrics}``; overall = mean over groups
    (episode counts summed)."""
    groups: dict[str, list[dict]] = {}
    for r in records:
        groups.setdefault(group_key(r), []).append(r)
    per = {g: group_metrics(rs) for g, rs in groups.items()}
    overall: dict = {}
    if per:
        for name in next(iter(per.values())):
            values = [m[name] for m in per.values()]
            if name in ("episodes", "unstable", "transitions", "missed_transitions"):
                overall[name] = int(sum(values))
            else:
                overall[name] = _mean(values)
    return {"groups": per, "overall": overall}


# -- paired statistics ----------------------------------------------------------------------------
def metric_value(record: dict, metric: str) -> float:
    """One episode's value of ``metric``: ``success`` and ``ssr`` in percent, other fields as stored."""
    if metric == "success":
        return 100.0 * bool(record["success"])
    if metric == "ssr":
        return 100.0 * float(record["ssr"])
    value = record.get(metric)
    if not isinstance(value, (int, float, bool)):
        raise ValueError(f"metric {metric!r} is not a number in the episode records (got {value!r})")
    return float(value)


def _episodes(results) -> list[dict]:
    return list(results["episodes"] if isinstance(results, dict) else results)


def episode_key(record: dict) -> tuple[str, str, int]:
    """``(task, variant, seed)``: what pairs an episode across evaluations."""
    return record["task"], record["variant"], int(record["seed"])


def _by_episode(records: Sequence[dict], side: str) -> dict[tuple, dict]:
    out: dict[tuple, dict] = {}
    for r in records:
        key = episode_key(r)
        if key in out:
            raise ValueError(f"paired_difference: episode {key} appears twice in {side}")
        out[key] = r
    return out


def paired_difference(
    a, b, *, metric: str = "success", n_boot: int = 10000, seed: int = 0, ci: float = 0.95
) -> dict:
    """Mean paired difference ``a - b`` of ``metric`` with a bootstrap percentile interval.

    Episodes are matched by ``(task, variant, seed)``; both sides must hold the same episodes. Pairs where
    either side is unstable are dropped. The interval is the ``ci`` percentile interval of the mean over
    ``n_boot`` resamples (with replacement) of the paired differences, drawn with
    ``numpy.random.default_rng(seed).integers(0, n, (n_boot, n))`` (in row blocks for large ``n``).

    Args:
        a, b: episode records, or results dicts holding them under ``"episodes"``.
        metric: a record field (``success`` and ``ssr`` in percent points).

    Returns:
        ``{"mean", "lo", "hi", "n", "dropped", "metric", "ci"}`` (NaN mean and bounds when ``n == 0``).

    Raises:
        ValueError: when the two sides do not hold the same episodes (naming some of the unmatched ones).
    """
    if not 0.0 < ci < 1.0:
        raise ValueError(f"ci must be in (0, 1), got {ci}")
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    ea, eb = _by_episode(_episodes(a), "a"), _by_episode(_episodes(b), "b")
    if ea.keys() != eb.keys():
        only_a, only_b = sorted(ea.keys() - eb.keys()), sorted(eb.keys() - ea.keys())
        raise ValueError(
            "paired_difference needs the same episodes (task, variant, seed) on both sides: "
            f"{len(only_a)} only in a {only_a[:3]}, {len(only_b)} only in b {only_b[:3]}"
        )
    keys = [k for k in sorted(ea) if not (ea[k]["unstable"] or eb[k]["unstable"])]
    out = {"metric": metric, "ci": ci, "n": len(keys), "dropped": len(ea) - len(keys)}
    if not keys:
        return out | {"mean": float("nan"), "lo": float("nan"), "hi": float("nan")}
    d = np.array([metric_value(ea[k], metric) - metric_value(eb[k], metric) for k in keys])
    lo, hi = bootstrap_interval(d, n_boot=n_boot, seed=seed, ci=ci)
    return out | {"mean": float(d.mean()), "lo": lo, "hi": hi}


def bootstrap_interval(
    values: np.ndarray, *, n_boot: int = 10000, seed: int = 0, ci: float = 0.95
) -> tuple[float, float]:
    """The ``ci`` percentile interval of the mean of ``values`` (1-D, non-empty) over ``n_boot`` resamples
    with replacement, drawn with ``numpy.random.default_rng(seed).integers(0, n, (n_boot, n))`` in row
    blocks for large ``n`` (the interval of :func:`paired_difference`; also one arm's SR)."""
    values = np.asarray(values, dtype=float)
    if values.ndim != 1 or len(values) == 0:
        raise ValueError(f"bootstrap_interval needs a non-empty 1-D array, got shape {values.shape}")
    n = len(values)
    rng = np.random.default_rng(seed)
    block = max(1, 4_000_000 // n)
    means = np.concatenate(
        [values[rng.integers(0, n, (min(block, n_boot - i), n))].mean(1) for i in range(0, n_boot, block)]
    )
    lo, hi = np.quantile(means, [(1.0 - ci) / 2.0, 1.0 - (1.0 - ci) / 2.0])
    return float(lo), float(hi)


def compare(
    results_a, results_b, metric: str = "success", *, n_boot: int = 10000, seed: int = 0, ci: float = 0.95
) -> dict:
    """Paired differences ``a - b`` overall and per group: ``{"metric", "overall", "groups"}``."""
    ea, eb = _episodes(results_a), _episodes(results_b)
    kw = dict(metric=metric, n_boot=n_boot, seed=seed, ci=ci)
    groups = sorted({group_key(r) for r in ea} | {group_key(r) for r in eb})
    return {
        "metric": metric,
        "overall": paired_difference(ea, eb, **kw),
        "groups": {
            g: paired_difference(
                [r for r in ea if group_key(r) == g], [r for r in eb if group_key(r) == g], **kw
            )
            for g in groups
        },
    }
