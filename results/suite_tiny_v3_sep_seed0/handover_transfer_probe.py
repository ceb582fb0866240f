"""What the arms do in the ``handover`` transfer ("right arm: take the ... block from the left arm"), in
closed loop: how the episodes that reach it end there.

At every control step of the transfer stage it records the distance from the right hand to the grasp
point at the block's +x end (where the expert takes it), whether the left hand still holds the block
and whether the block is still lifted. Each episode that reaches the transfer ends in one of: ``taken``
(the stage completes), ``dropped`` (the block leaves the left hand and falls below the lift height before
the right hand has it), ``never near`` (the right hand never comes within ``NEAR`` of the grasp point),
or ``near, no grasp`` (it does, and the stage still does not complete); a drop counts as a release
when the left fingers opened by more than ``OPENED`` from the start of the stage. Also the median number of
control steps the stage takes when taken, and the median closest approach when not. Rolls out the first
N_SEEDS ``handover`` evaluation seeds (``noise_scale=0``, one env, one thread). Usage:

    python handover_transfer_probe.py OUT.md N_SEEDS CHECKPOINT:GATE ...
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

TRANSFER = 1  # stage index of "right arm: take the ... block from the left arm"
NEAR = 0.03  # m
OPENED = 0.01  # m: the left fingers' opening grew by more than this from the transfer's start to the drop
OUTCOMES = ("taken", "dropped", "never near", "near, no grasp")


class Recorder:
    """The transfer-stage record of one episode (``record`` after every control step)."""

    def __init__(self, sim) -> None:
        self.sim, self.task = sim, sim.task
        self.steps, self.closest, self.dropped, self.reached = 0, np.inf, False, False
        self.opening_start = self.opening_drop = 0.0

    def record(self) -> None:
        sim, task = self.sim, self.task
        if sim.tracker.index != TRANSFER:
            return
        opening = sim.arms["left"].opening(sim.data)
        if not self.reached:
            self.opening_start = opening
        self.reached = True
        self.steps += 1
        grasp = task.block_pos() + task.grasp_offset(1.0)
        self.closest = min(self.closest, float(np.linalg.norm(sim.arms["right"].ee_pos(sim.data) - grasp)))
        if not self.dropped and not sim.grasped("left", task.block_geom) and not task.lifted():
            self.dropped, self.opening_drop = True, opening

    def result(self) -> dict | None:
        if not self.reached:
            return None
        if self.sim.tracker.index > TRANSFER:
            outcome = "taken"
        elif self.dropped:
            outcome = "dropped"
        else:
            outcome = "never near" if self.closest > NEAR else "near, no grasp"
        opened = self.dropped and self.opening_drop - self.opening_start > OPENED
        return {"outcome": outcome, "steps": self.steps, "closest": self.closest, "opened": opened}


def episode(policy, seed: int) -> dict | None:
    env = make_torchrl_env("handover", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    gym_env = env.base_env.gym_env
    rec = None
    control_step = gym_env.step

    def step_and_record(action):  # the TorchRL env runs a chunk of control steps per env.step
        result = control_step(action)
        if rec is not None:
            rec.record()
        return result

    gym_env.step = step_and_record
    td = env.reset()
    rec = Recorder(gym_env.unwrapped)
    try:
        while True:
            with torch.no_grad():
                td = env.step(policy(td))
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
        f"# `handover`: how the transfer ends (seeds {seeds[0]}-{seeds[-1]}, `noise_scale=0`)",
        "",
        "Episodes that reach the transfer, by how it ends; near: the right hand within "
        f"{100 * NEAR:.0f} cm of the grasp point at the block's +x end. Steps: median control steps of "
        "the stage when taken; closest: median closest approach (cm) when not taken. Dropped, left hand "
        f"opened: the left fingers' opening grew by more than {100 * OPENED:.0f} cm from the start of the "
        "transfer to the drop (a release, not a slip).",
        "",
        "| checkpoint:gate | reach the transfer | "
        + " | ".join(OUTCOMES)
        + " | dropped, left hand opened | steps (taken) | closest (not) |",
        "|---|---|" + "---|" * len(OUTCOMES) + "---|---|---|",
    ]
    for spec in specs:
        checkpoint, gate = spec.rsplit(":", 1)
        policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
        eps = [e for e in (episode(policy, s) for s in seeds) if e is not None]
        counts = " | ".join(str(sum(e["outcome"] == o for e in eps)) for o in OUTCOMES)
        taken = [e["steps"] for e in eps if e["outcome"] == "taken"]
        missed = [100 * e["closest"] for e in eps if e["outcome"] != "taken"]
        med = lambda xs, fmt: format(float(np.median(xs)), fmt) if xs else "n/a"  # noqa: E731
        opened = sum(e["opened"] for e in eps)
        cells = f"{counts} | {opened} | {med(taken, '.0f')} | {med(missed, '.1f')}"
        lines.append(f"| {spec} | {len(eps)} | {cells} |")
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
