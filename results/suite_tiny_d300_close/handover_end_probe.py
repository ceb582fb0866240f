"""How a failed ``handover`` episode ends: where the block is and which gripper has it.

Rolls a checkpoint out under ``event`` on the 50 ``handover`` evaluation seeds (``noise_scale=0``, one env
at a time, one thread) and, for each failed episode, averages over its last 10 replanning ticks: the right
gripper open (opening > 3 cm), the right hand's distance to the block, each arm holding it, the block's
height; and whether the right arm ever held it. Usage:

    python handover_end_probe.py CHECKPOINT OUT.json

It prints the means over the failed episodes and writes the per-episode rows to OUT.json.
"""

import json
import sys
from pathlib import Path

import numpy as np
import torch
from fill_box_stall_probe import rollout  # same folder: on sys.path when run as a script

from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for


def observe(sim) -> dict:
    block, grasped = sim.task.block_pos(), sim.task.block_geom
    return {
        "right_open": sim.arms["right"].opening(sim.data) > 0.03,
        "right_near": float(np.linalg.norm(sim.arms["right"].ee_pos(sim.data) - block)),
        "left_holds": bool(sim.grasped("left", grasped)),
        "right_holds": bool(sim.grasped("right", grasped)),
        "bz": float(block[2]),
    }


def failure(seed: int, rows: list[dict]) -> dict:
    last = rows[-10:]
    return {
        "seed": seed,
        "right_open": float(np.mean([r["right_open"] for r in last])),
        "right_near": float(np.median([r["right_near"] for r in last])),
        "left_holds": float(np.mean([r["left_holds"] for r in last])),
        "right_holds": float(np.mean([r["right_holds"] for r in last])),
        "both": float(np.mean([r["left_holds"] and r["right_holds"] for r in rows])),
        "ever_right": any(r["right_holds"] for r in rows),
        "bz": float(np.median([r["bz"] for r in last])),
    }


def main(checkpoint: str, out_path: str) -> None:
    torch.set_num_threads(1)
    policy = load_policy(checkpoint, gate="event", noise_scale=0.0)
    out = []
    for i in range(50):
        rows, success = rollout(policy, "handover", seed_for("evaluation", i), observe)
        if not success:
            out.append(failure(i, rows))
    print(checkpoint, len(out), "failures")
    for k in ["right_open", "right_near", "left_holds", "right_holds", "both", "ever_right", "bz"]:
        print(k, round(float(np.mean([o[k] for o in out])), 3) if out else None)
    Path(out_path).write_text(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
