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
from torchrl.envs.utils import step_mdp

from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

torch.set_num_threads(1)
ck = sys.argv[1]
policy = load_policy(ck, gate="event", noise_scale=0.0)
out = []
for i in range(50):
    env = make_torchrl_env("handover", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed_for("evaluation", i))
    td = env.reset()
    sim = env.base_env.gym_env.unwrapped
    t = sim.task
    g = t.block_geom
    rows = []
    while True:
        b = t.block_pos()
        rows.append(
            dict(
                lo=sim.arms["left"].opening(sim.data),
                ro=sim.arms["right"].opening(sim.data),
                lg=bool(sim.grasped("left", g)),
                rg=bool(sim.grasped("right", g)),
                rd=float(np.linalg.norm(sim.arms["right"].ee_pos(sim.data) - b)),
                bz=float(b[2]),
            )
        )
        with torch.no_grad():
            td = env.step(policy(td))
        if bool(td.get(("next", "done"))):
            break
        td = step_mdp(td)
    env.close()
    if not sim.tracker.success:
        last = rows[-10:]
        out.append(
            dict(
                seed=i,
                stage=int(sim.tracker.stage) if hasattr(sim.tracker, "stage") else -1,
                right_open=float(np.mean([r["ro"] > 0.03 for r in last])),
                right_near=float(np.median([r["rd"] for r in last])),
                left_holds=float(np.mean([r["lg"] for r in last])),
                right_holds=float(np.mean([r["rg"] for r in last])),
                both=float(np.mean([r["lg"] and r["rg"] for r in rows])),
                ever_right=any(r["rg"] for r in rows),
                bz=float(np.median([r["bz"] for r in last])),
            )
        )
print(ck, len(out), "failures")
for k in ["right_open", "right_near", "left_holds", "right_holds", "both", "ever_right", "bz"]:
    print(k, round(float(np.mean([o[k] for o in out])), 3) if out else None)
Path(sys.argv[2]).write_text(json.dumps(out))
