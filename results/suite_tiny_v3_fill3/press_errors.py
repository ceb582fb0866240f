"""Where the Semantic State goes wrong on ``sequence_press``, in closed loop, and which arm moved first.

For each of the first N_SEEDS ``sequence_press`` evaluation seeds (``noise_scale=0``, one env, one thread) it
rolls out each CHECKPOINT:GATE and records, at every replanning step, the state's subtask against the sim's
true one. The first wrong subtask after the observing stage is classed as ``arm`` (the right colour, the
other arm), ``colour`` (another button), ``early`` / ``late`` (the next or the previous true stage) or
``other``.
It also records which arm the action stream moved during the observing stage (the arm whose hand is
farther from its start at the first replanning step after it, step 10), and whether that is the arm of the
first press. Counterfactual: at that step the same observation with both arms put back at their start pose
(the arm blocks of the state replaced by those at reset) goes through the policy's semantic path with an
UPDATE forced, and the subtask it writes is checked against the first press (the policy's random generator
is restored after it, so the episode runs on as without it). Usage:

    python press_errors.py OUT.md N_SEEDS CHECKPOINT:GATE ...
"""

from __future__ import annotations

import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np
import torch
from torchrl.envs.utils import step_mdp

from cogwam_rl import keys
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import seed_for

PRESS = re.compile(r"(left|right) arm: press the (\w+) button")
KINDS = ("none", "arm", "colour", "early", "late", "other")


def _text(td, key, length_key, tokenizer) -> str:
    return tokenizer.decode(td.get(key)[: int(td.get(length_key))].tolist())


def classify(pred: str, true: str, previous: str | None, following: str | None) -> str:
    if pred == true:
        return "none"
    if pred == following:
        return "early"
    if pred == previous:
        return "late"
    p, t = PRESS.fullmatch(pred), PRESS.fullmatch(true)
    if p and t:
        return "arm" if p.group(2) == t.group(2) else "colour"
    return "other"


def start_pose_subtask(policy, td, start_state: torch.Tensor) -> str:
    """The subtask the policy writes on ``td``'s observation with the arms at ``start_state``'s pose."""
    layout = policy.policy_spec.state
    n_arm = layout.n_arms * layout.proprio_per_arm
    cf = td.clone().unsqueeze(0)
    state = cf.get(keys.STATE).clone()
    state[..., :n_arm] = start_state[:n_arm]
    cf.set(keys.STATE, state)
    rng = policy.generator.get_state()
    with torch.no_grad():
        policy.act(cf, policy.decide(cf), torch.ones(1, dtype=torch.bool))
    policy.generator.set_state(rng)
    return _text(cf.get("next")[0], keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN, policy.tokenizer)


def episode(policy, seed: int) -> dict:
    env = make_torchrl_env("sequence_press", **policy_env_kwargs(policy))
    env.append_transform(policy.make_tensordict_primer())
    env.set_seed(seed)
    sim = env.base_env.gym_env.unwrapped
    tok = policy.tokenizer
    td = env.reset()
    start_state = td.get(keys.STATE).clone()
    start = {a: sim.arms[a].ee_pos(sim.data).copy() for a in ("left", "right")}
    stages = list(sim.tracker.texts)
    error, moved, success, counterfactual = "none", None, False, None
    try:
        while True:
            index = sim.tracker.index  # the stage of the observation the policy is about to read
            if moved is None and index >= 1:  # the observing stage is over: which arm went first
                moved = max(start, key=lambda a: np.linalg.norm(sim.arms[a].ee_pos(sim.data) - start[a]))
                counterfactual = start_pose_subtask(policy, td, start_state)
            with torch.no_grad():
                td = policy(td)  # an UPDATE writes the new state under "next"; a KEEP leaves the root's
            written = ("next", *keys.SEM_SUBTASK) in td.keys(True)
            src = td.get("next") if written else td
            pred = _text(src, keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN, tok)
            true = _text(td, keys.TRUE_SUBTASK, keys.TRUE_SUBTASK_LEN, tok)
            if error == "none" and index >= 1 and PRESS.fullmatch(true):
                prev = stages[index - 1]
                following = stages[index + 1] if index + 1 < len(stages) else None
                error = classify(pred, true, prev, following)
            td = env.step(td)
            if bool(td.get(("next", "done"))):
                success = sim.tracker.success
                break
            td = step_mdp(td)
    finally:
        env.close()
    first = PRESS.fullmatch(stages[1]).group(1)
    return {
        "error": error,
        "moved_first_arm": moved == first,
        "success": success,
        "start_pose_right": counterfactual == stages[1],
    }


def main(out: str, n: int, specs: list[str]) -> None:
    torch.set_num_threads(1)
    seeds = [seed_for("evaluation", i) for i in range(n)]
    lines = [
        "# `sequence_press`: the first wrong subtask, and which arm moved first "
        f"(seeds {seeds[0]}-{seeds[-1]}, `noise_scale=0`)",
        "",
        "Episodes by the first replanning step after the observing stage whose subtask is not the sim's: "
        "none, the other arm for the right colour, another colour, the next (early) or the previous (late) "
        "stage. Moved first: the arm farther from its start when the observing stage ends is the first "
        "press's arm; then, of the episodes where it is not, those whose first error is `arm`, and those "
        "where the same observation with the arms at their start pose gets the first press right.",
        "",
        "| checkpoint:gate | episodes | success | "
        + " | ".join(KINDS)
        + " | moved first = first press's arm | of the others: `arm` errors | of the others: right at the"
        " start pose |",
        "|---|---|---|" + "---|" * len(KINDS) + "---|---|---|",
    ]
    for spec in specs:
        checkpoint, gate = spec.rsplit(":", 1)
        policy = load_policy(checkpoint, gate=gate, noise_scale=0.0)
        eps = [episode(policy, s) for s in seeds]
        kinds = Counter(e["error"] for e in eps)
        cells = " | ".join(str(kinds.get(k, 0)) for k in KINDS)
        good = sum(e["moved_first_arm"] for e in eps)
        copied = sum(e["error"] == "arm" and not e["moved_first_arm"] for e in eps)
        success = sum(e["success"] for e in eps)
        rescued = sum(e["start_pose_right"] and not e["moved_first_arm"] for e in eps)
        other = f"{copied} of {len(eps) - good} | {rescued} of {len(eps) - good}"
        lines.append(f"| {spec} | {len(eps)} | {success} | {cells} | {good} | {other} |")
        print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    if len(sys.argv) < 4:
        raise SystemExit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3:])
