"""Evaluation outputs: the paper-style markdown tables, ``metrics.json``, ``episodes.csv``, ``metrics.md``."""

from __future__ import annotations

import csv
import io
from pathlib import Path

from cogwam_rl.atomic import write_json_atomic, write_text_atomic

from .metrics import group_key, metric_value, paired_difference

COLUMNS = (
    "| {first} | SR | SSR | Score | regen / ep | tokens / step | latency ms | delay steps (ms) | sem. acc. |"
)


def _metric_label(metric: str) -> str:
    """The table label of a compared metric (``success`` -> SR; an episode field keeps its name)."""
    return {"success": "SR", "ssr": "SSR", "score": "Score"}.get(metric, metric)


def format_difference(d: dict) -> str:
    """A paired difference (:func:`~cogwam_rl.algos.eval.metrics.paired_difference`) as
    ``+12.0 [-2.0, +26.0]``."""
    return f"{d['mean']:+.1f} [{d['lo']:+.1f}, {d['hi']:+.1f}]"


def _f(value, fmt: str = ".1f") -> str:
    return "n/a" if value is None else format(value, fmt)


def _delay(m: dict) -> str:
    if m.get("delay_steps") is None:
        return "n/a"
    return f"{m['delay_steps']:.1f} ({m['delay_ms']:.0f})"


def _cells(m: dict) -> str:
    return (
        f"{_f(m['sr'])} | {_f(m['ssr'])} | {_f(m['score'])} | {_f(m['regen_per_episode'], '.2f')} "
        f"| {_f(m['tokens_per_step'])} | {_f(m['latency_ms'])} | {_delay(m)} | {_f(m['sem_acc'])}"
    )


def _label(group: str, groups: list[str]) -> str:
    variants = {g.split("/", 1)[1] for g in groups}
    return group.split("/", 1)[0] if len(variants) == 1 else group


def format_table(result: dict) -> str:
    """The markdown table of one evaluation (rows: tasks and their average, as in the paper's tables).

    SR / SSR / Score in percent over stable episodes; regen per episode; tokens decoded per replanning
    step; latency = decide + generate + act per replanning step (ms); delay = transition delay in control
    steps (and ms of control time); sem. acc. in percent of replanning steps. n/a where a metric does not
    apply (no Semantic State, no stable episode, no transition).
    """
    groups = result["metrics"]["groups"]
    names = list(groups)
    what = result.get("checkpoint") or "in-memory policy"
    eps = result["metrics"]["overall"].get("episodes", 0)
    cfg = result.get("config", {})
    noise, beta = cfg.get("noise_scale", 1.0), cfg.get("expert_beta", 0.0)
    every, flow = cfg.get("replan_interval", 0), cfg.get("flow_steps", 0)
    conditions = f", sampler noise x{noise:g}" if noise != 1.0 else ""  # anything but the defaults
    conditions += f", the scripted expert acting on {100 * beta:g}% of the steps" if beta else ""
    conditions += f", replanning every {every} control steps" if every else ""
    conditions += f", {flow} flow-matching steps per chunk" if flow else ""
    lines = [
        f"{what}, gate {result['gate']}{conditions}, {eps} episodes",
        "",
        COLUMNS.format(first="task"),
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for g in names:
        lines.append(f"| {_label(g, names)} | {_cells(groups[g])} |")
    if len(names) > 1:
        lines.append(f"| Average | {_cells(result['metrics']['overall'])} |")
    overall = result["metrics"]["overall"]
    notes = [f"unstable episodes (not in SR/SSR/Score): {overall.get('unstable', 0)}"]
    if overall.get("transitions"):
        notes.append(
            f"stage transitions without an UPDATE: {overall['missed_transitions']}/{overall['transitions']}"
        )
    if overall.get("needless_per_episode") is not None:
        notes.append(
            f"needless UPDATEs / ep (no transition asked for them): {overall['needless_per_episode']:.2f} "
            f"(successful episodes {_f(overall.get('needless_success_per_episode'), '.2f')}, "
            f"failed {_f(overall.get('needless_failed_per_episode'), '.2f')})"
        )
    if overall.get("noop_per_episode") is not None:
        notes.append(
            f"UPDATEs that wrote the state back unchanged / ep: {overall['noop_per_episode']:.2f} "
            f"(successful episodes {_f(overall.get('noop_success_per_episode'), '.2f')}, "
            f"failed {_f(overall.get('noop_failed_per_episode'), '.2f')})"
        )
    lines += ["", "; ".join(notes)]
    return "\n".join(lines)


def compare_table(
    named_results: dict[str, dict],
    baseline: str,
    *,
    metric: str = "success",
    n_boot: int = 10000,
    seed: int = 0,
    ci: float = 0.95,
    diffs: dict[str, dict] | None = None,
) -> str:
    """One markdown table of several evaluations (gates, checkpoints) over the same episodes, with the
    paired difference of ``metric`` (default SR, percent points) to ``baseline`` and its bootstrap
    interval (:func:`~cogwam_rl.algos.eval.metrics.paired_difference`).

    ``diffs`` (``{name: metrics.compare(result, baseline_result)}``, as for :func:`per_task_table`) gives
    differences already bootstrapped with these settings; without it they are computed here.

    Raises:
        ValueError: unknown baseline, or evaluations that do not hold the same episodes.
    """
    if baseline not in named_results:
        raise ValueError(f"baseline {baseline!r} is not among the results: {', '.join(named_results)}")
    short = _metric_label(metric)
    head = COLUMNS.format(first="run").replace("| SR |", f"| SR | {short} - {baseline} [{ci:.0%} CI] |")
    lines = [head, "|---|---|---|---|---|---|---|---|---|---|"]
    base = named_results[baseline]
    for name, result in named_results.items():
        m = result["metrics"]["overall"]
        if name == baseline:
            diff = "baseline"
        else:
            if diffs is not None:
                d = diffs[name]["overall"]
            else:
                d = paired_difference(result, base, metric=metric, n_boot=n_boot, seed=seed, ci=ci)
            diff = f"{format_difference(d)} (n={d['n']})"
        cells = _cells(m).split(" | ")
        lines.append(f"| {name} | {cells[0]} | {diff} | {' | '.join(cells[1:])} |")
    return "\n".join(lines)


def per_task_table(
    named_results: dict[str, dict], baseline: str, diffs: dict[str, dict], *, ci: float
) -> str:
    """The per-task companion of :func:`compare_table`: one row per evaluation, one column per
    ``task/variant`` group, each cell the group's mean ``metric`` over its stable episodes and, off the
    baseline, the paired difference to it with its interval.

    Args:
        named_results: ``{name: evaluation result}`` (each holding ``episodes``).
        baseline: the name the differences are to.
        diffs: ``{name: metrics.compare(result, baseline_result)}`` for every name but the baseline (its
            ``"groups"`` give the cells' differences and its ``"metric"`` the metric).
        ci: the interval's level, for the caption.
    """
    if baseline not in named_results:
        raise ValueError(f"baseline {baseline!r} is not among the results: {', '.join(named_results)}")
    missing = [n for n in named_results if n != baseline and n not in diffs]
    if missing:
        raise ValueError(f"per_task_table: no differences for {', '.join(missing)}")
    metric = next(iter(diffs.values()))["metric"] if diffs else "success"
    groups = sorted({group_key(r) for r in named_results[baseline]["episodes"]})
    short = _metric_label(metric)
    lines = [
        f"Per task: {short}, and off the baseline its paired difference to {baseline} [{ci:.0%} CI].",
        "",
        "| run | " + " | ".join(groups) + " |",
        "|---|" + "---|" * len(groups),
    ]
    for name, result in named_results.items():
        cells = []
        for g in groups:
            values = [
                metric_value(r, metric) for r in result["episodes"] if group_key(r) == g and not r["unstable"]
            ]
            cell = f"{sum(values) / len(values):.1f}" if values else "n/a"
            if name != baseline:
                d = diffs[name]["groups"][g]
                if d["n"]:
                    cell += f" ({format_difference(d)})"
            cells.append(cell)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def episodes_csv(records: list[dict]) -> str:
    """One row per episode; list fields joined by spaces (stage texts by ``" | "``)."""
    if not records:
        return ""
    fields = list(records[0])
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for r in records:
        row = {}
        for k in fields:
            v = r.get(k)
            if isinstance(v, list):
                v = (" | " if k == "stage_texts" else " ").join(str(x) for x in v)
            row[k] = v
        writer.writerow(row)
    return buf.getvalue()


def write_outputs(result: dict, out: str | Path) -> dict[str, Path]:
    """Writes ``metrics.json`` (everything but the replay traces), ``episodes.csv`` and ``metrics.md``."""
    out = Path(out)
    data = {k: v for k, v in result.items() if k != "traces"}
    records = sorted(result["episodes"], key=lambda r: (r["task"], r["variant"], r["seed"]))
    md = [
        f"# Evaluation: {result.get('checkpoint') or 'in-memory policy'}",
        "",
        format_table(result),
        "",
        "SR / SSR / Score: percent of stable episodes; regen / ep: UPDATEs per episode; tokens / step: "
        "tokens decoded per replanning step; latency: decide + generate + act per replanning step (ms); "
        "delay: control steps from the tick at which a true stage boundary is first observable to the first "
        "UPDATE at or after it (ms of control time, 40 ms per step); sem. acc.: percent of replanning steps "
        "whose subtask after the decision equals the true subtask.",
        "",
    ]
    return {
        "metrics.json": write_json_atomic(out / "metrics.json", data),
        "episodes.csv": write_text_atomic(out / "episodes.csv", episodes_csv(records)),
        "metrics.md": write_text_atomic(out / "metrics.md", "\n".join(md)),
    }
