"""Does the policy leave the rest pose at the start of a ``fill_box`` (task v3) episode, and does it go back
to rest before the first item is in?

In task v3 the start of an episode (both hands at rest, every item on the table) looks like its end (both
hands resting, N items hidden in the box, spares on the table), and the demonstrations show both: the
first stage leaves the rest pose, the last one holds it. This probe rolls checkpoints out on the first
N_SEEDS ``fill_box`` evaluation seeds (``noise_scale=0``, one env, one thread) and records, per episode
and at the end of every replanning step (a chunk of 10 control steps), whether both hands are within
``HOME_TOL`` of their rest poses: the first replanning step at which one is not (None: never), whether
both come back to rest while no item is in the box yet (the last stage's behaviour at the first stage's
time), and whether the episode put an item into the box.

Read with care: per-step traces later showed that "back at rest" also counts hands that pass within
``HOME_TOL`` of rest while they move between items; ``fill_box_arm_probe.py`` looks at the arms instead.
Usage:

    python fill_box_start_probe.py OUT.md N_SEEDS CHECKPOINT:GATE ...
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl.envs.layout import ARMS, HOME
from cogwam_rl.envs.tasks.fill_box import HOME_TOL
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for


def episode(policy, seed: int) -> dict:
    env = make_torchrl_env("fill_box", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    td = env.reset()
    sim = env.base_env.gym_env.unwrapped
    left, back, t = None, False, 0
    try:
        while True:
            with torch.no_grad():
                td = env.step(policy(td))
            t += 1
            far = max(float(np.linalg.norm(sim.arms[a].ee_pos(sim.data) - HOME[a])) for a in ARMS)
            if left is None and far > HOME_TOL:
                left = t
            back |= left is not None and far < HOME_TOL and sim.tracker.index == 0
            if bool(td.get(("next", "done"))):
                break
            td = step_mdp(td)
        item_in = sim.tracker.index > 0
        return {"seed": seed, "left": left, "back": back, "item_in": item_in, "success": sim.tracker.success}
    finally:
        env.close()


def main(out: str, n: int, specs: list[str]) -> None:
    torch.set_num_threads(1)
    seeds = [seed_for("evaluation", i) for i in range(n)]
    lines = [
        f"# `fill_box` v3: leaving the rest pose at the start (seeds {seeds[0]}-{seeds[-1]}, "
        "`noise_scale=0`)",
        "",
        f"Left rest: episodes in which a hand gets farther than {100 * HOME_TOL:.0f} cm from its rest "
        "pose, and the median replanning step (10 control steps each) at which it first does. Back at rest: "
        "both hands within it again while no item is in. Item in: the first stage completed.",
        "",
        "| checkpoint:gate | episodes | SR | left rest | median step of leaving | back at rest, no item in | "
        "item in | back at rest, never an item in |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for spec in specs:
        checkpoint, gate = spec.rsplit(":", 1)
        policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
        eps = [episode(policy, s) for s in seeds]
        steps = [e["left"] for e in eps if e["left"] is not None]
        back = sum(e["back"] for e in eps)
        never = sum(e["back"] and not e["item_in"] for e in eps)
        lines.append(
            f"| {spec} | {len(eps)} | {100 * np.mean([e['success'] for e in eps]):.0f} | {len(steps)} | "
            f"{np.median(steps) if steps else 'n/a'} | {back} | {sum(e['item_in'] for e in eps)} | {never} |"
        )
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
