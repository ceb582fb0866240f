"""``cogwam-rl bench policy``: per-gate cost of a replanning step (decide / generate / act, tokens).

Every gate runs the same policy weights over the same env seeds. Targets, as ratios in one run:
the semantic-model cost of a KEEP step (decision forward) is at most 1/4 of an UPDATE step's (decision
+ generation + re-encoding); KEEP decodes zero tokens; a rare-UPDATE rollout (``async:10`` for an
untrained model, the ``event`` gate of a checkpoint) has a mean end-to-end step latency at most 0.75x
the synchronous one.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np
import torch

from cogwam_rl import keys
from cogwam_rl.atomic import write_json_atomic
from cogwam_rl.envs.bench import machine_info
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.policy import load_policy, make_policy

KEEP_OVER_UPDATE_TARGET = 0.25
RARE_OVER_SYNC_TARGET = 0.75


@dataclass
class BenchPolicyConfig:
    """Attributes:
    task: task the rollouts run on.
    model: model preset for a fresh policy (ignored with ``checkpoint``).
    gates: gates to measure (``event`` is added when a checkpoint is given).
    checkpoint: a checkpoint or run folder ('' = a fresh, untrained policy).
    steps: replanning steps per gate.
    seed: env and policy seed.
    out: JSON file ('' = do not write).
    """

    task: str = "sequence_press"
    model: str = "small"
    gates: list[str] = field(default_factory=lambda: ["sync", "async:3", "async:10"])
    checkpoint: str = ""
    steps: int = 30
    seed: int = 0
    out: str = "results/bench_policy.json"


def _policy(cfg: BenchPolicyConfig, env, gate: str):
    if cfg.checkpoint:
        return load_policy(cfg.checkpoint, gate=gate, seed=cfg.seed)
    return make_policy(env, cfg.model, gate=gate, seed=cfg.seed)


def bench_gate(cfg: BenchPolicyConfig, gate: str) -> dict:
    torch.manual_seed(cfg.seed)
    env = make_torchrl_env(cfg.task, max_episode_steps=10 * cfg.steps + 10)
    policy = _policy(cfg, env, gate)
    env.set_seed(cfg.seed)
    td = env.reset()
    rows, wall = [], []
    for _ in range(cfg.steps):
        start = time.perf_counter()
        td = policy(td)
        wall.append((time.perf_counter() - start) * 1e3)
        rows.append(
            {
                "update": int(td[keys.GATE_DECISION]),
                "decide": float(td["timing", "decide_ms"]),
                "generate": float(td["timing", "generate_ms"]),
                "act": float(td["timing", "act_ms"]),
            }
        )
        td = env.step(td)
        tokens = int(td["next", *keys.N_TOKENS])
        td = td["next"].clone() if not td["next", "done"].item() else env.reset()
    env.close()
    upd = [r for r in rows if r["update"]]
    keep = [r for r in rows if not r["update"]]
    mean = lambda xs: float(np.mean(xs)) if xs else float("nan")  # noqa: E731
    return {
        "steps": cfg.steps,
        "updates": len(upd),
        "decide_ms": mean([r["decide"] for r in rows]),
        "generate_ms_per_update": mean([r["generate"] for r in upd]),
        "act_ms": mean([r["act"] for r in rows]),
        "keep_semantic_ms": mean([r["decide"] for r in keep]),
        "update_semantic_ms": mean([r["decide"] + r["generate"] for r in upd]),
        "step_ms": mean(wall),
        "tokens_per_update": tokens / max(len(upd), 1),
        "tokens_total": tokens,
        "parameters": policy.model.num_parameters(),
    }


def bench_policy(cfg: BenchPolicyConfig) -> dict:
    gates = list(cfg.gates) + (["event"] if cfg.checkpoint and "event" not in cfg.gates else [])
    result = {"config": asdict(cfg), "machine": machine_info(), "gates": {}}
    for gate in gates:
        result["gates"][gate] = bench_gate(cfg, gate)
    g = result["gates"]
    sync = g.get("sync")
    keep_ms = [r["keep_semantic_ms"] for r in g.values() if r["updates"] < r["steps"]]
    upd_ms = [r["update_semantic_ms"] for r in g.values() if r["updates"] > 0]
    checks = {}
    if keep_ms and upd_ms:
        checks["keep_over_update"] = float(np.nanmean(keep_ms) / np.nanmean(upd_ms))
        checks["keep_over_update_ok"] = checks["keep_over_update"] <= KEEP_OVER_UPDATE_TARGET
    rare = "event" if "event" in g else ("async:10" if "async:10" in g else None)
    if sync and rare:
        checks["rare_gate"] = rare
        checks["rare_over_sync"] = g[rare]["step_ms"] / sync["step_ms"]
        checks["rare_over_sync_ok"] = checks["rare_over_sync"] <= RARE_OVER_SYNC_TARGET
    result["checks"] = checks
    if cfg.out:
        write_json_atomic(cfg.out, result)
    return result


def format_table(result: dict) -> str:
    m, c = result["machine"], result["config"]
    what = c["checkpoint"] or f"fresh {c['model']} model"
    lines = [
        f"Machine: {m['processor']}, {m['cpus']} CPUs; task {c['task']}, {what}",
        "",
        "| gate | UPDATE steps | decide ms | generate ms / UPDATE | act ms | step ms | tokens / UPDATE |",
        "|---|---|---|---|---|---|---|",
    ]
    for gate, r in result["gates"].items():
        lines.append(
            f"| {gate} | {r['updates']}/{r['steps']} | {r['decide_ms']:.1f} "
            f"| {r['generate_ms_per_update']:.1f} | {r['act_ms']:.1f} | {r['step_ms']:.1f} "
            f"| {r['tokens_per_update']:.1f} |"
        )
    checks = result["checks"]
    if "keep_over_update" in checks:
        ok = "ok" if checks["keep_over_update_ok"] else "MISS"
        lines.append(
            f"\nKEEP / UPDATE semantic cost: {checks['keep_over_update']:.3f} "
            f"(target <= {KEEP_OVER_UPDATE_TARGET}) {ok}"
        )
    if "rare_over_sync" in checks:
        ok = "ok" if checks["rare_over_sync_ok"] else "MISS"
        lines.append(
            f"{checks['rare_gate']} / sync step latency: {checks['rare_over_sync']:.3f} "
            f"(target <= {RARE_OVER_SYNC_TARGET}) {ok}"
        )
    return "\n".join(lines)
