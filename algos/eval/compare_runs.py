"""``cogwam-rl compare``: one table of several evaluations (gates, checkpoints) over the same episodes,
with paired bootstrap intervals of the SR (or another metric) difference to a baseline."""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from cogwam_rl.atomic import write_json_atomic, write_text_atomic

from .metrics import compare, episode_key, summarize
from .report import compare_table, per_task_table


@dataclass
class CompareConfig:
    """Attributes:
    evals: evaluation output folders (each with ``metrics.json``) or ``metrics.json`` files.
    names: a label per evaluation (default: the folder names).
    baseline: the label the others are compared with (default: the first).
    metric: ``success`` (SR), ``ssr``, ``score``, or a numeric field of the episode records (e.g. ``regen``).
    solved_by_all: compare on the (task, variant, seed) episodes that every evaluation solved (stable and
        successful) only; each table row is then summarised over that subset. It separates what a gate
        costs where the acting works from what failed rollouts add (README: regenerations).
    per_task: append a second table, per task and variant: each run's metric there and, off the
        baseline, its paired difference with the interval.
    n_boot / seed / ci: the bootstrap.
    out: markdown file to write ('' = print only); a ``.json`` with the differences is written beside it.
    """

    evals: list[str] = field(default_factory=list)
    names: list[str] = field(default_factory=list)
    baseline: str = ""
    metric: str = "success"
    solved_by_all: bool = False
    per_task: bool = True
    n_boot: int = 10000
    seed: int = 0
    ci: float = 0.95
    out: str = ""


def load_evaluation(path: str | Path) -> dict:
    """The result dict of ``cogwam-rl evaluate`` from its folder or ``metrics.json``."""
    path = Path(path)
    file = path / "metrics.json" if path.is_dir() else path
    if not file.is_file():
        raise ValueError(f"no evaluation at {path} (expected metrics.json)")
    result = json.loads(file.read_text())
    if "episodes" not in result:
        raise ValueError(f"{file} holds no episode records; is it an evaluation's metrics.json?")
    return result


def compare_evaluations(cfg: CompareConfig) -> tuple[str, dict]:
    """``(markdown table, {name: paired difference to the baseline, overall and per task})``."""
    if len(cfg.evals) < 2:
        raise ValueError(f"compare needs at least two evaluations, got {len(cfg.evals)}")
    names = list(cfg.names) or [Path(p).name for p in cfg.evals]
    if len(names) != len(cfg.evals) or len(set(names)) != len(names):
        raise ValueError(f"names must be one distinct label per evaluation, got {names} for {cfg.evals}")
    results = {n: load_evaluation(p) for n, p in zip(names, cfg.evals, strict=True)}
    baseline = cfg.baseline or names[0]
    if baseline not in results:
        raise ValueError(f"baseline {baseline!r} is not among the names: {', '.join(names)}")
    note = ""
    if cfg.solved_by_all:
        results, kept, total = solved_by_all(results)
        note = f"\n\nOnly the {kept} of {total} episodes that every run solved (`solved_by_all=true`)."
    kw = dict(metric=cfg.metric, n_boot=cfg.n_boot, seed=cfg.seed, ci=cfg.ci)
    diffs = {n: compare(r, results[baseline], **kw) for n, r in results.items() if n != baseline}
    table = compare_table(results, baseline, **kw, diffs=diffs) + note
    if cfg.per_task:
        table += "\n\n" + per_task_table(results, baseline, diffs, ci=cfg.ci)
    if cfg.out:
        write_text_atomic(cfg.out, table + "\n")
        write_json_atomic(Path(cfg.out).with_suffix(".json"), {"baseline": baseline, "differences": diffs})
    return table, diffs


def solved_by_all(results: dict[str, dict]) -> tuple[dict[str, dict], int, int]:
    """``(results restricted to the episodes every evaluation solved, kept, total)``: each result's
    ``episodes`` filtered to those (task, variant, seed) keys and its ``metrics`` summarised over them.

    Raises:
        ValueError: when the evaluations do not hold the same episodes, or no episode is solved by all.
    """
    keys = [{episode_key(r) for r in res["episodes"]} for res in results.values()]
    if any(k != keys[0] for k in keys):
        raise ValueError("solved_by_all needs evaluations of the same (task, variant, seed) episodes")
    solved = set(keys[0])
    for res in results.values():
        solved &= {episode_key(r) for r in res["episodes"] if r["success"] and not r["unstable"]}
    if not solved:
        raise ValueError(f"no episode is solved by every run of {', '.join(results)}")
    out = {}
    for name, res in results.items():
        episodes = [r for r in res["episodes"] if episode_key(r) in solved]
        out[name] = {**res, "episodes": episodes, "metrics": summarize(episodes)}
    return out, len(solved), len(keys[0])
