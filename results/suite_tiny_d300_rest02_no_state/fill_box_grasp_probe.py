"""How the first ``fill_box`` grasp fails: aim (the hand stops off the item) or timing (it closes early).

Most failed ``fill_box`` episodes of the models with a Semantic State already fail on the first item
(19 of 50 for ``suite_tiny_d300_rest02`` under ``event``, 4 of 50 for the no-state model), so this probe
looks at the first grasp only. It rolls each checkpoint out on the ``fill_box`` evaluation seeds
(``noise_scale=0``, one env, one thread) and watches every control step. The first attempt is the first
step at which an arm holding nothing commands its gripper shut (action entry 5 below 0) with its pinch
site below ``LOW``. At that step it records the horizontal distance from the pinch site to the nearest
item on the table, the height, the yaw error of the gripper against that item's faces (folded to
[0, 45] degrees: a cube looks the same every 90), and the hand's speed over the last ``SPEED_STEPS``
steps; the attempt is caught when that arm grasps an item within the next ``CATCH_STEPS`` steps. Usage:

    python fill_box_grasp_probe.py OUT.json N_SEEDS SPEC ...
    python fill_box_grasp_probe.py --table OUT.md IN.json ...    # the table again, from saved episodes

SPEC is CHECKPOINT:GATE, or ``expert``: the scripted expert with the demonstrations' DART noise (0.1)
and rest offset (0.02), on N_SEEDS demonstration-style seeds (1000 + i).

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
from cogwam_rl.envs.experts.fill_box import item_yaw
from cogwam_rl.envs.layout import ARMS
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

LOW = 0.08  # pinch-site height (m) below which a closing gripper counts as a grasp attempt
CATCH_STEPS = 30
SPEED_STEPS = 3
EXPERT = "expert"  # the spec of the scripted expert (DART 0.1, rest_jitter 0.02, seeds 1000 + i)
NEAR = 0.015  # "on the item": pinch site within 1.5 cm of its centre, horizontally


HEADER = (
    f"First attempt: an arm holding nothing commands its gripper shut with its pinch site below "
    f"{100 * LOW:.0f} cm. Missed: that arm holds no item {CATCH_STEPS} steps later; in brackets, "
    f"missed with the pinch site more than {100 * NEAR:.1f} cm (horizontally) from the nearest item. "
    f"Solved after a miss / a catch: episodes that succeed, by how their first attempt went. "
    f"Wrong arm: not the arm of the first stage. Medians at the attempt: horizontal distance to the "
    f"nearest item (cm), pinch-site height (cm), gripper yaw error against the item's faces (deg, "
    f"0-45), hand speed over the last {SPEED_STEPS} steps (mm per step)."
)
COLUMNS = [
    "| checkpoint:gate | episodes | SR | attempts | missed (off the item) | solved after a miss | "
    "solved after a catch | wrong arm | caught: dxy | z | yaw | speed | missed: dxy | z | yaw | speed |",
    "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
]


def fold(angle: float) -> float:
    """|angle| modulo 90 degrees, folded to [0, 45] degrees."""
    a = abs((angle + np.pi / 4) % (np.pi / 2) - np.pi / 4)
    return float(np.degrees(a))


class FirstGrasp:
    """Watches the control steps of one episode for its first grasp attempt."""

    def __init__(self, sim) -> None:
        self.sim, self.step, self.attempt = sim, 0, None
        self.trail = {arm: [] for arm in ARMS}

    def result(self, seed: int) -> dict:
        """The episode's record: its seed, success and first attempt (None if it never tried)."""
        a = self.attempt
        if a is not None and a["caught"] is None:
            a["caught"] = False  # the episode ended within CATCH_STEPS of the attempt
        return {"seed": seed, "success": bool(self.sim.tracker.success), "first": a}

    def held(self, arm: str) -> bool:
        task = self.sim.task
        return any(self.sim.grasped(arm, int(task.item_geoms[i])) for i in range(task.n_items))

    def __call__(self, action: np.ndarray) -> None:
        """Called before each control step with the action about to be executed."""
        sim = self.sim
        for arm in ARMS:
            self.trail[arm].append(sim.arms[arm].ee_pos(sim.data).copy())
        if self.attempt is None:
            for k, arm in enumerate(ARMS):
                ee = self.trail[arm][-1]
                if action[6 * k + 5] < 0 and ee[2] < LOW and not self.held(arm):
                    self.attempt = self._record(arm, ee)
                    break
        elif (
            self.attempt["caught"] is None
            and self.step - self.attempt["step"] <= CATCH_STEPS
            and self.held(self.attempt["arm"])
        ):
            self.attempt["caught"] = True
        self.step += 1

    def _record(self, arm: str, ee: np.ndarray) -> dict:
        sim, task = self.sim, self.sim.task
        pos, inside = task.items_pos(), task.inside()
        free = [i for i in range(task.n_items) if not inside[i]]
        dist = [float(np.linalg.norm(pos[i, :2] - ee[:2])) for i in free]
        j = free[int(np.argmin(dist))]
        yaw = float(sim.arms[arm].desired(sim.data)[1])
        back = self.trail[arm][-1 - min(SPEED_STEPS, len(self.trail[arm]) - 1)]
        return {
            "step": self.step,
            "arm": arm,
            "planned_arm": task.arm_plan[0],
            "dxy": min(dist),
            "z": float(ee[2]),
            "yaw_err": fold(yaw - item_yaw(sim.data.xmat[task.item_bodies[j]])),
            "speed": float(np.linalg.norm(ee - back)) / SPEED_STEPS,
            "caught": None,
        }


def episode(policy, seed: int) -> dict:
    env = make_torchrl_env("fill_box", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    td = env.reset()
    gym_env = env.base_env.gym_env
    watch = FirstGrasp(gym_env.unwrapped)
    step = gym_env.step

    def watched(action):
        watch(np.asarray(action))
        return step(action)

    gym_env.step = watched
    try:
        while True:
            with torch.no_grad():
                td = env.step(policy(td))
            if bool(td.get(("next", "done"))):
                break
            td = step_mdp(td)
    finally:
        env.close()
    return watch.result(seed)


def expert_episode(seed: int, noise: float = 0.1, rest_jitter: float = 0.02) -> dict:
    """The scripted expert as in the demonstrations (DART noise on the executed action, rest offset)."""
    env = make("fill_box")
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    expert = make_expert(env, seed=seed, rest_jitter=rest_jitter)
    watch = FirstGrasp(env.unwrapped)
    done = False
    while not done:
        action = np.clip(expert.act() + rng.normal(0, noise, 12), -1, 1).astype(np.float32)
        watch(action)
        _, _, term, trunc, _ = env.step(action)
        done = term or trunc
    env.close()
    return watch.result(seed)


def summarise(name: str, episodes: list[dict]) -> str:
    tried = [e["first"] for e in episodes if e["first"] is not None]
    caught = [a for a in tried if a["caught"]]
    missed = [a for a in tried if not a["caught"]]

    def med(rows: list[dict], key: str, scale: float = 1.0, fmt: str = ".1f") -> str:
        return format(scale * float(np.median([r[key] for r in rows])), fmt) if rows else "n/a"

    def part(rows: list[dict]) -> str:
        return (
            f"{med(rows, 'dxy', 100)} | {med(rows, 'z', 100)} | {med(rows, 'yaw_err', 1, '.0f')} | "
            f"{med(rows, 'speed', 1000)}"
        )

    off = sum(a["dxy"] > NEAR for a in missed)
    wrong_arm = sum(a["arm"] != a["planned_arm"] for a in tried)
    solved = {
        flag: sum(e["success"] for e in episodes if e["first"] and e["first"]["caught"] == flag)
        for flag in (True, False)
    }
    return (
        f"| {name} | {len(episodes)} | {100 * np.mean([e['success'] for e in episodes]):.0f} | "
        f"{len(tried)} | {len(missed)} ({off}) | {solved[False]} of {len(missed)} | "
        f"{solved[True]} of {len(caught)} | {wrong_arm} | {part(caught)} | {part(missed)} |"
    )


def main(out: str, n: int, specs: list[str]) -> None:
    torch.set_num_threads(1)
    seeds = [seed_for("evaluation", i) for i in range(n)]
    results: dict[str, list[dict]] = {}
    for spec in specs:
        if spec == EXPERT:
            results[spec] = [expert_episode(1000 + i) for i in range(n)]
        else:
            checkpoint, gate = spec.rsplit(":", 1)
            policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
            results[spec] = [episode(policy, s) for s in seeds]
        print(summarise(spec, results[spec]), flush=True)
    Path(out).write_text(json.dumps(results, indent=1) + "\n")
    table(out, results, n)


def table(out: str, results: dict[str, list[dict]], n: int) -> None:
    """Writes OUT.md from the episodes and prints it."""
    seeds = [seed_for("evaluation", i) for i in range(n)]
    lines = [
        f"# `fill_box`: the first grasp attempt (seeds {seeds[0]}-{seeds[-1]}, `noise_scale=0`; expert: "
        f"seeds 1000-{999 + n})",
        "",
        HEADER,
        "",
        *COLUMNS,
        *(summarise(name, eps) for name, eps in results.items()),
    ]
    Path(out).with_suffix(".md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    if sys.argv[1:2] == ["--table"]:  # OUT.md again from OUT.json files (merged in order)
        merged: dict[str, list[dict]] = {}
        for path in sys.argv[3:]:
            merged.update(json.loads(Path(path).read_text()))
        table(sys.argv[2], merged, len(next(iter(merged.values()))))
        sys.exit(0)
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
