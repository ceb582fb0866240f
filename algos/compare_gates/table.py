"""The markdown of ``compare-gates``: the paper's "Deployment cost" table with success columns, paired
differences against the baseline, and SR / SSR per task."""

from __future__ import annotations


def _f(v, fmt: str = ".1f") -> str:
    return "n/a" if v is None else format(v, fmt)


def _d(diff: dict | None, fmt: str = "+.1f") -> str:
    if not diff:
        return ""
    return f"{diff['mean']:{fmt}} [{diff['lo']:{fmt}}, {diff['hi']:{fmt}}]"


def comparison_table(rows: list[dict], baseline: str, cfg) -> str:
    """``rows``: the ``compare.json`` rows (overall, groups, vs_baseline)."""
    n_ep = rows[0]["overall"].get("episodes", 0) if rows else 0
    lines = [
        f"# Gate comparison: {len(cfg.tasks)} tasks x {cfg.episodes} seeds ({n_ep} episodes per gate)",
        "",
        f"Paired differences against **{baseline}** over the same seeds, bootstrap {cfg.ci:.0%} intervals.",
        "",
        "| gate | checkpoint | SR | SR - base | SSR | SSR - base | Score | regen / ep | regen - base | "
        "decisions / ep | tokens / step | latency ms / step | delay steps (ms) |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        m, d = r["overall"], r["vs_baseline"]
        base = r["label"] == baseline
        delay = "n/a" if m.get("delay_steps") is None else f"{m['delay_steps']:.1f} ({m['delay_ms']:.0f})"
        cells = [
            r["label"],
            _ckpt(r["checkpoint"]),
            _f(m["sr"]),
            "baseline" if base else _d(d.get("success")),
            _f(m["ssr"]),
            "" if base else _d(d.get("ssr")),
            _f(m["score"]),
            _f(m.get("regen_per_episode"), ".2f"),
            "" if base else _d(d.get("regen"), "+.2f"),
            _f(m.get("steps_per_episode")),
            _f(m.get("tokens_per_step")),
            _f(m.get("latency_ms")),
            delay,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    groups = list(rows[0]["groups"]) if rows else []
    lines += [
        "",
        "SR / SSR / Score in percent of stable episodes; regen / ep: UPDATEs per episode; decisions / ep: "
        "replanning steps per episode (one KEEP/UPDATE decision each); tokens / step: tokens decoded per "
        "replanning step; latency: decide + generate + act per replanning step on this machine; delay: "
        "control steps (ms) from an observable stage boundary to the first UPDATE at or after it.",
        "",
        "## SR / SSR per task",
        "",
        "| gate | " + " | ".join(g.split("/")[0] for g in groups) + " |",
        "|---|" + "---|" * len(groups),
    ]
    for r in rows:
        cells = [f"{_f(r['groups'][g]['sr'], '.0f')} / {_f(r['groups'][g]['ssr'], '.0f')}" for g in groups]
        lines.append(f"| {r['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _ckpt(path: str) -> str:
    parts = path.rstrip("/").split("/")
    return "/".join(parts[-2:]) if parts[-1] == "checkpoint" else parts[-1]
