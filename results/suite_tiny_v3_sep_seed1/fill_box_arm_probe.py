"""What the arms do in ``fill_box`` (task v3) before the N-th item is in: which arm is out of its rest
pose, how often a hand closes on an item, and how many items reach the box.

The start probe (``fill_box_start_probe.py``) counted an episode as "back at rest" when both hands came
within ``HOME_TOL`` of their rest poses with no item in; traces of those episodes show hands passing near
rest while they move between items, not a policy that stops. This probe looks at the arms instead. At the
end of every replanning step (a chunk of 10 control steps) before the N-th item is in it records, per
arm, whether the hand is out of rest (farther than ``HOME_TOL``), whether it holds an item, and which
arm the current stage names (the expert moves that arm only; the other waits at rest). Per episode:
items in the box, grasps (replanning steps at which a hand holds an item and did not at the previous
one), and the share of replanning steps with only the named arm out, only the other one, both, or
neither. Rolls out the first N_SEEDS ``fill_box`` evaluation seeds (``noise_scale=0``, one env, one
thread). Usage:

    python fill_box_arm_probe.py OUT.md N_SEEDS CHECKPOINT:GATE|expert ...

``expert``: the scripted expert on the same seeds (no noise), sampled every 10 control steps, for reference.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl.envs import make
from cogwam_rl.envs.experts import make_expert
from cogwam_rl.envs.layout import ARMS, HOME
from cogwam_rl.envs.tasks.fill_box import HOME_TOL
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

REPLAN = 10  # control steps per replanning step (the policies' chunk execution)
PATTERNS = ("named only", "other only", "both", "neither")


class Recorder:
    """The per-replanning-step counts of one episode."""

    def __init__(self, sim) -> None:
        self.sim, self.task = sim, sim.task
        self.counts = dict.fromkeys(PATTERNS, 0)
        self.grasps, self.held_before = 0, {a: False for a in ARMS}

    def record(self) -> None:
        sim, task = self.sim, self.task
        k = sim.tracker.index
        if k >= task.n_target or sim.tracker.success:
            return
        named = task.arm_plan[k]
        out = {a: float(np.linalg.norm(sim.arms[a].ee_pos(sim.data) - HOME[a])) > HOME_TOL for a in ARMS}
        other = "right" if named == "left" else "left"
        pattern = {
            (True, False): "named only",
            (False, True): "other only",
            (True, True): "both",
            (False, False): "neither",
        }[(out[named], out[other])]
        self.counts[pattern] += 1
        for a in ARMS:
            held = any(sim.grasped(a, int(task.item_geoms[i])) for i in range(task.n_items))
            self.grasps += held and not self.held_before[a]
            self.held_before[a] = held

    def result(self) -> dict:
        task = self.task
        return {
            "success": self.sim.tracker.success,
            "n_target": task.n_target,
            "in_box": min(task.n_in_box(), task.n_target),
            "grasps": self.grasps,
            **self.counts,
        }


def expert_episode(seed: int) -> dict:
    env = make("fill_box")
    obs, info = env.reset(seed=seed)
    expert = make_expert(env, seed=seed)
    rec, done = Recorder(env.unwrapped), False
    try:
        while not done:
            obs, _, term, trunc, info = env.step(expert.act(obs, info))
            done = term or trunc
            if info["t"] % REPLAN == 0 or done:
                rec.record()
        return rec.result()
    finally:
        env.close()


def episode(policy, seed: int) -> dict:
    env = make_torchrl_env("fill_box", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    td = env.reset()
    rec = Recorder(env.base_env.gym_env.unwrapped)
    try:
        while True:
            with torch.no_grad():
                td = env.step(policy(td))
            rec.record()
            if bool(td.get(("next", "done"))):
                break
            td = step_mdp(td)
        return rec.result()
    finally:
        env.close()


def main(out: str, n: int, specs: list[str]) -> None:
    torch.set_num_threads(1)
    seeds = [seed_for("evaluation", i) for i in range(n)]
    lines = [
        f"# `fill_box` v3: the arms before the N-th item is in (seeds {seeds[0]}-{seeds[-1]}, "
        "`noise_scale=0`)",
        "",
        "Items in: items in the box at the end over the items asked for (all episodes). Grasps per item: "
        "replanning steps at which a hand newly holds an item, over the items that reached the box. Arm "
        "pattern: share of replanning steps before the N-th item with a hand out of rest "
        f"(> {100 * HOME_TOL:.0f} cm), by the arm the current stage names (the expert moves that one only).",
        "",
        "| checkpoint:gate | episodes | SR | items in | grasps per item | " + " | ".join(PATTERNS) + " |",
        "|---|---|---|---|---|" + "---|" * len(PATTERNS),
    ]
    for spec in specs:
        if spec == "expert":
            eps = [expert_episode(s) for s in seeds]
        else:
            checkpoint, gate = spec.rsplit(":", 1)
            policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
            eps = [episode(policy, s) for s in seeds]
        steps = sum(sum(e[p] for p in PATTERNS) for e in eps)
        items = sum(e["in_box"] for e in eps)
        shares = " | ".join(f"{100 * sum(e[p] for e in eps) / max(steps, 1):.0f}%" for p in PATTERNS)
        lines.append(
            f"| {spec} | {len(eps)} | {100 * np.mean([e['success'] for e in eps]):.0f} | "
            f"{items} / {sum(e['n_target'] for e in eps)} | "
            f"{sum(e['grasps'] for e in eps) / max(items, 1):.2f} | "
            f"{shares} |"
        )
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
