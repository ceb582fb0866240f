"""Why the planner names the wrong button after the first press of ``sequence_press``: a swap probe.

For each seed it runs the episode twice with the ``oracle_state`` gate (the true Semantic State is carried,
so only the planner's next generation is probed): once with the policy acting and once with the scripted
expert acting (``beta=1``). At the second true transition (the first press is done) it decodes the
planner's next subtask greedily from the policy-driven observation, from the expert-driven one, and from
the policy-driven one with one part of the state vector taken from the expert's: both arms' proprio, the
left arm's, the right arm's, or the object slots. The part whose swap turns a wrong answer right is what
the planner reads in place of its memory. Usage:

    python results/suite_tiny_d300_rel/idle_arm_probe.py CHECKPOINT OUT.md [N_SEEDS] [FIRST_SEED]

It also counts, over the seeds, how often the second-transition answer is right with the policy and with
the expert acting (seeds from 3,000,000, the evaluation range).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl import keys
from cogwam_rl.envs.layout import PROPRIO_DIM, PROPRIO_PER_ARM, split_state
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy

TASK = "sequence_press"
PARTS = {
    "both arms": slice(0, PROPRIO_DIM),
    "left arm": slice(0, PROPRIO_PER_ARM),
    "right arm": slice(PROPRIO_PER_ARM, PROPRIO_DIM),
    "slots": slice(PROPRIO_DIM, None),
}


def second_transition(policy, seed: int, beta: float):
    """The tensordict at the episode's second true transition, or None if the episode ends first."""
    env = make_torchrl_env(TASK, expert_relabel=beta > 0, beta=beta, **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    td, seen = env.reset(), 0
    try:
        while True:
            if bool(td.get(keys.STAGE_CHANGED)) and int(td.get(keys.N_DECISIONS)) > 0:
                seen += 1
                if seen == 2:
                    return td.clone()
            with torch.no_grad():
                td = env.step(policy(td))
            if bool(td.get(("next", "done"))):
                return None
            td = step_mdp(td)
    finally:
        env.close()


def next_subtask(policy, td) -> str:
    with torch.no_grad():
        decision = policy.decide(td.unsqueeze(0))
        ids, _ = policy.model.planner.generate(decision.cache, rows=torch.tensor([True]))
    return policy.tokenizer.decode(ids[0].tolist()).split("Current Subtask: ")[-1].rstrip(".")


def main(checkpoint: str, out: str, n: int = 20, first: int = 3_000_000) -> None:
    torch.set_num_threads(1)
    policy = load_policy(checkpoint, gate="oracle_state", noise_scale=0.0)
    tok = policy.tokenizer
    rows, right = [], {"policy": [0, 0], "expert": [0, 0]}
    for seed in range(first, first + n):
        tp, te = second_transition(policy, seed, 0.0), second_transition(policy, seed, 1.0)
        if tp is None or te is None:
            continue
        true = tok.decode(tp.get(keys.TRUE_SUBTASK)[: int(tp.get(keys.TRUE_SUBTASK_LEN))].tolist())
        answers = {"policy": next_subtask(policy, tp), "expert": next_subtask(policy, te)}
        for who in ("policy", "expert"):
            right[who][0] += answers[who] == true
            right[who][1] += 1
        if answers["policy"] == true:
            continue
        for name, part in PARTS.items():
            swapped, state = tp.clone(), tp.get(keys.STATE).clone()
            state[part] = te.get(keys.STATE)[part]
            swapped.set(keys.STATE, state)
            answers[f"swap {name}"] = next_subtask(policy, swapped)
        a, b = (split_state(t.get(keys.STATE).numpy()) for t in (tp, te))
        gap = np.linalg.norm(a["ee_pos"] - b["ee_pos"], axis=-1)
        rows.append((seed, true, answers, gap))
    lines = [
        f"# The planner's next subtask after the first press (`{checkpoint}`, `oracle_state`, seeds "
        f"{first}-{first + n - 1})",
        "",
        f"Right at the second transition: policy acting {right['policy'][0]} of {right['policy'][1]}, "
        f"expert acting {right['expert'][0]} of {right['expert'][1]}.",
        "",
        "Seeds where the policy-driven answer is wrong; a swap takes that part of the state from the "
        "expert-driven run (**bold** = right):",
        "",
        "| seed | true next subtask | policy | expert | "
        + " | ".join(f"swap {p}" for p in PARTS)
        + " | end-effector gap left / right (cm) |",
        "|---" * (5 + len(PARTS)) + "|",
    ]
    for seed, true, answers, gap in rows:
        cells = [answers[k] for k in ("policy", "expert", *(f"swap {p}" for p in PARTS))]
        cells = [f"**{c}**" if c == true else c for c in cells]
        ee_gap = f"{gap[0] * 100:.1f} / {gap[1] * 100:.1f}"
        lines.append(f"| {seed} | {true} | " + " | ".join(cells) + f" | {ee_gap} |")
    Path(out).write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], *(int(x) for x in sys.argv[3:5]))
