"""``cogwam-rl compare-gates``: evaluates a set of gates over the same checkpoints and evaluation seeds,
re-using the episode cache of ``cogwam-rl evaluate``, and writes one table (the paper's "Deployment cost"
table plus success columns) with paired bootstrap intervals against a baseline (``event`` by default),
bar plots, the SR-vs-regenerations frontier and per-episode timelines of every gate.

Rows: every plain gate spec of ``gates`` on every checkpoint of ``checkpoints``, plus rows written
``[label=]spec@checkpoint`` (that checkpoint only). ``saved`` as a spec is the checkpoint's own saved gate
(``finetune algo=sb3`` saves ``sb3:gate``; ``ppo_gate`` saves ``event`` with its fine-tuned head). A
``semantic=false`` checkpoint has no gate; its row is labelled by the label given.

Outputs in ``out``: ``compare.json`` (every row's overall and per-task metrics and its paired differences),
``compare.md``, ``plots/bars.png``, ``plots/frontier.png``, ``timelines/<task>_<seed>.png``.
"""

from __future__ import annotations

import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from multiprocessing import get_context
from pathlib import Path

from cogwam_rl.atomic import write_json_atomic, write_text_atomic
from cogwam_rl.seeds import seed_for

from ..finetune_config import SUITE


@dataclass
class CompareGatesConfig:
    """Attributes:
    checkpoints: checkpoints (run or checkpoint folders) every plain gate spec runs on.
    gates: gate rows: ``spec`` (on every checkpoint) or ``[label=]spec@checkpoint`` (see the module docs).
    baseline: the row label the others are compared with (default: ``event`` on the first checkpoint).
    tasks / variants / episodes / seed: the episodes (seeds ``seed_for("evaluation", seed + i)``).
    workers: envs per batched policy call (part of the cache key: keep it to re-use evaluations).
    processes: rows evaluated side by side in worker processes, one torch thread each (2 on 2 cores).
    max_steps: control-step limit (0 = the task's).
    cache: the episode cache shared with ``cogwam-rl evaluate``.
    timelines: per-episode timeline figures for the first ``timeline_episodes`` seeds of each task.
    n_boot / ci: the paired bootstrap.
    out: output folder.
    """

    checkpoints: list[str] = field(default_factory=lambda: ["results/suite_tiny_v3_sep_seed0"])
    gates: list[str] = field(default_factory=lambda: ["sync", "async:3", "event", "oracle", "oracle_state"])
    baseline: str = ""
    tasks: list[str] = field(default_factory=lambda: list(SUITE))
    variants: list[str] = field(default_factory=lambda: ["std"])
    episodes: int = 50
    seed: int = 0
    workers: int = 5
    processes: int = 2
    max_steps: int = 0
    cache: str = "runs/eval_cache"
    timelines: bool = True
    timeline_episodes: int = 1
    n_boot: int = 10000
    ci: float = 0.95
    out: str = "runs/compare_gates"


@dataclass
class GateRow:
    label: str
    spec: str  # "saved" = the checkpoint's own gate
    checkpoint: str


def _name(checkpoint: str) -> str:
    p = Path(checkpoint.rstrip("/"))
    return p.parent.name if p.name == "checkpoint" else p.name


def parse_rows(checkpoints: list[str], gates: list[str]) -> list[GateRow]:
    """The rows of a comparison (see the module docs); labels must be distinct."""
    rows: list[GateRow] = []
    for item in gates:
        label, _, rest = item.partition("=") if "=" in item.split("@")[0] else ("", "", item)
        spec, _, ckpt = rest.partition("@")
        if not spec:
            raise ValueError(f"gate row {item!r} has no gate spec")
        if ckpt:
            rows.append(GateRow(label or f"{spec}@{_name(ckpt)}", spec, ckpt))
            continue
        if not checkpoints:
            raise ValueError(f"gate row {item!r} names no checkpoint and checkpoints= is empty")
        for c in checkpoints:
            name = label or spec
            rows.append(GateRow(name if len(checkpoints) == 1 else f"{name}@{_name(c)}", spec, c))
    labels = [r.label for r in rows]
    dup = sorted({x for x in labels if labels.count(x) > 1})
    if dup:
        raise ValueError(f"gate rows must have distinct labels; repeated: {dup} (name them label=spec@...)")
    return rows


def _check(cfg: CompareGatesConfig, rows: list[GateRow]) -> str:
    from ..eval.evaluation import check_tasks

    check_tasks(list(cfg.tasks), list(cfg.variants))
    if cfg.episodes < 1 or cfg.workers < 1 or cfg.processes < 1:
        raise ValueError("episodes, workers and processes must be >= 1")
    for r in rows:
        if not Path(r.checkpoint).exists():
            raise FileNotFoundError(f"gate row {r.label!r}: checkpoint {r.checkpoint} does not exist")
    if cfg.baseline:
        if cfg.baseline not in {r.label for r in rows}:
            raise ValueError(f"baseline {cfg.baseline!r} is not a row label: {[r.label for r in rows]}")
        return cfg.baseline
    first = cfg.checkpoints[0] if cfg.checkpoints else None
    for r in rows:
        if r.spec == "event" and (first is None or r.checkpoint == first):
            return r.label
    return rows[0].label


def evaluate_row(row: GateRow, cfg: CompareGatesConfig, threads: int = 1) -> dict:
    """One row's evaluation result (episode records, metrics; no replay traces)."""
    import torch

    from cogwam_rl.policy import load_policy

    from ..eval.evaluation import evaluate_policy

    if threads:
        torch.set_num_threads(threads)
    policy = load_policy(row.checkpoint, gate=None if row.spec == "saved" else row.spec)
    seeds = [seed_for("evaluation", cfg.seed + i) for i in range(cfg.episodes)]
    result = evaluate_policy(
        policy,
        list(cfg.tasks),
        list(cfg.variants),
        seeds,
        workers=cfg.workers,
        max_steps=cfg.max_steps,
        cache=cfg.cache or None,
        checkpoint=row.checkpoint,
        progress=False,
    )
    result.pop("traces", None)
    result["label"], result["spec"] = row.label, row.spec
    result["gate"] = policy.gate.spec if policy.cfg.semantic else "none (semantic=false)"
    return result


def compare_gates(cfg: CompareGatesConfig, progress: bool = True) -> dict:
    """Runs the comparison (module docs); returns ``{"baseline", "rows": [...], "files": [...]}``."""
    from tqdm.auto import tqdm

    from ..eval.metrics import paired_difference
    from .plots import plot_bars, plot_frontier, plot_timelines
    from .table import comparison_table

    rows = parse_rows(list(cfg.checkpoints), list(cfg.gates))
    baseline = _check(cfg, rows)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    results: dict[str, dict] = {}
    bar = tqdm(total=len(rows), desc="compare-gates", unit="gate", disable=not progress)
    if cfg.processes > 1 and len(rows) > 1:
        ctx = get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(cfg.processes, len(rows)), mp_context=ctx) as pool:
            futures = {pool.submit(evaluate_row, r, cfg, 1): r for r in rows}
            for fut in futures:
                r = futures[fut]
                results[r.label] = fut.result()
                bar.update(1)
                bar.set_postfix_str(r.label)
    else:
        for r in rows:
            results[r.label] = evaluate_row(r, cfg, threads=0)
            bar.update(1)
    bar.close()
    results = {r.label: results[r.label] for r in rows}
    base = results[baseline]
    kw = dict(n_boot=cfg.n_boot, ci=cfg.ci)
    summary = []
    for r in rows:
        res = results[r.label]
        diffs = {}
        if r.label != baseline:
            for metric in ("success", "ssr", "regen"):
                if metric == "regen" and not (res["semantic"] and base["semantic"]):
                    continue
                diffs[metric] = paired_difference(res, base, metric=metric, **kw)
        summary.append(
            {
                **asdict(r),
                "gate": res["gate"],
                "semantic": res["semantic"],
                "overall": res["metrics"]["overall"],
                "groups": res["metrics"]["groups"],
                "vs_baseline": diffs,
                "timing": res["timing"],
            }
        )
    md = comparison_table(summary, baseline, cfg)
    files = [
        write_json_atomic(
            out / "compare.json",
            {
                "config": asdict(cfg),
                "baseline": baseline,
                "rows": summary,
                "seconds": time.perf_counter() - t0,
            },
        ),
        write_text_atomic(out / "compare.md", md),
        plot_bars(summary, out / "plots" / "bars.png"),
        plot_frontier(summary, out / "plots" / "frontier.png"),
    ]
    if cfg.timelines:
        files += plot_timelines(results, out / "timelines", cfg.timeline_episodes)
    print(f"[compare-gates] {len(rows)} gates x {len(cfg.tasks)} tasks x {cfg.episodes} seeds -> {out}")
    return {
        "baseline": baseline,
        "rows": summary,
        "files": [str(f) for f in files if f],
        "out": str(out),
        "results": results,
    }
