"""Where a failed ``fill_box`` episode spends its time: a gripper shut on nothing.

For each checkpoint it rolls the policy out on the evaluation seeds of ``fill_box`` (``noise_scale=0``)
and counts, per replanning tick, whether some arm's gripper is shut (opening < 1 cm) with no item
grasped, and whether that hand is also up in the air (above 8 cm). The same count runs for the scripted
expert with the demonstrations' DART noise (0.1) and rest offset. Usage:

    python fill_box_stall_probe.py [--task TASK] OUT.json N_SEEDS CHECKPOINT:GATE ...

``--task`` (default ``fill_box``) runs the same count on ``handover`` (its one block).

It writes OUT.json (per episode) and OUT.md (the table), and prints the table.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl.envs import make, make_expert
from cogwam_rl.envs.layout import ARMS
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

TASK = "fill_box"  # --task changes it
SHUT, AIR = 0.01, 0.08


ITEMS = {  # the geoms a gripper may hold, per task the probe knows
    "fill_box": lambda task: task.item_geoms[: task.n_items],
    "handover": lambda task: [task.block_geom],
}


def shut_on_nothing(env) -> tuple[bool, bool]:
    """(some gripper is shut with no item in it, such a hand is above ``AIR``)."""
    shut, air = False, False
    items = ITEMS[env.task.name](env.task)
    for arm in ARMS:
        held = any(env.grasped(arm, int(g)) for g in items)
        if env.arms[arm].opening(env.data) < SHUT and not held:
            shut = True
            air = air or env.arms[arm].ee_pos(env.data)[2] > AIR
    return shut, air


def rollout(policy, task: str, seed: int, observe) -> tuple[list, bool]:
    """One closed-loop episode, one env; ``observe(sim)`` at every replanning tick before acting.

    Returns the observations and whether the episode succeeded.
    """
    env = make_torchrl_env(task, **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    td, sim = env.reset(), env.base_env.gym_env.unwrapped
    seen = []
    try:
        while True:
            seen.append(observe(sim))
            with torch.no_grad():
                td = env.step(policy(td))
            if bool(td.get(("next", "done"))):
                break
            td = step_mdp(td)
    finally:
        env.close()
    return seen, bool(sim.tracker.success)


def policy_episode(policy, seed: int) -> dict:
    seen, success = rollout(policy, TASK, seed, shut_on_nothing)
    shut, air = np.mean(seen, axis=0)
    return {"seed": seed, "success": success, "shut": float(shut), "air": float(air)}


def expert_episode(seed: int, noise: float = 0.1, rest_jitter: float = 0.02) -> dict:
    env = make(TASK)
    env.reset(seed=seed)
    sim, rng = env.unwrapped, np.random.default_rng(seed)
    expert = make_expert(env, seed=seed, rest_jitter=rest_jitter)
    steps = shut = air = 0
    done = False
    while not done:
        action = np.clip(expert.act() + rng.normal(0, noise, 12), -1, 1).astype(np.float32)
        _, _, term, trunc, info = env.step(action)
        done = term or trunc
        s, a = shut_on_nothing(sim)
        steps, shut, air = steps + 1, shut + s, air + a
    env.close()
    return {"seed": seed, "success": bool(info["success"]), "shut": shut / steps, "air": air / steps}


def summarise(name: str, episodes: list[dict]) -> str:
    ok = [e for e in episodes if e["success"]]
    bad = [e for e in episodes if not e["success"]]

    def share(rows: list[dict], key: str) -> str:
        return f"{100 * np.mean([r[key] for r in rows]):.0f}" if rows else "n/a"

    stalled = sum(e["shut"] >= 0.3 for e in bad)
    return (
        f"| {name} | {len(episodes)} | {100 * len(ok) / len(episodes):.0f} | {share(ok, 'shut')} | "
        f"{share(bad, 'shut')} ({share(bad, 'air')}) | {stalled} of {len(bad)} |"
    )


def main(out: str, n: int, specs: list[str]) -> None:
    torch.set_num_threads(1)
    seeds = [seed_for("evaluation", i) for i in range(n)]
    results: dict[str, list[dict]] = {}
    for spec in specs:
        checkpoint, gate = spec.rsplit(":", 1)
        policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
        results[spec] = [policy_episode(policy, s) for s in seeds]
        print(summarise(spec, results[spec]), flush=True)
    results["expert (DART 0.1, rest_jitter 0.02)"] = [expert_episode(1000 + i) for i in range(20)]
    Path(out).write_text(json.dumps(results, indent=1) + "\n")
    lines = [
        f"# `{TASK}`: ticks with a gripper shut on nothing (seeds {seeds[0]}-{seeds[-1]}, `noise_scale=0`)",
        "",
        "Share of replanning ticks (expert: control steps) where some gripper is shut (opening < 1 cm) with",
        "no item in it; in brackets, with that hand above 8 cm. A failed episode counts as stalled when the",
        "share is at least 30%.",
        "",
        "| checkpoint:gate | episodes | SR | shut on nothing, successes (%) | failures (%) (in the air) | "
        "stalled failures |",
        "|---|---|---|---|---|---|",
        *(summarise(name, eps) for name, eps in results.items()),
    ]
    Path(out).with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--task"]:
        TASK, args = args[1], args[2:]
        if TASK not in ITEMS:
            sys.exit(f"--task must be one of {sorted(ITEMS)}, got {TASK!r}")
    main(args[0], int(args[1]), args[2:])
