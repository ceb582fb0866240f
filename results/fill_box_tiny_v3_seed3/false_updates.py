"""Where the generated Semantic State goes wrong in the single-task `fill_box` runs: UPDATEs without a
stage boundary, per training seed (4000-step pairs, `event` gate, evaluation seeds 0-49).

    python results/fill_box_tiny_v3_seed3/false_updates.py OUT.md

An UPDATE at control step u (after the first, at 0) is at a boundary when u lies in [b, b + 10] for a true
stage boundary b (10: the replanning interval); any other UPDATE is one without a boundary. A failed
episode "goes wrong" at its first replanning step whose predicted subtask differs from the true one.
Reads the episode records of results/fill_box_tiny_v3{,_seed1,_seed2,_seed3}, and of seed 3's gate after
`cogwam-rl finetune algo=ppo_gate` (results/fill_box_tiny_v3_seed3/ppo_gate).
"""

from __future__ import annotations

import sys
from pathlib import Path

from cogwam_rl.algos.eval.compare_runs import load_evaluation

INTERVAL = 10  # control steps per replanning step (the checkpoints' replan_interval)
EVALS = {  # row label -> evaluation folder
    "0": "results/fill_box_tiny_v3/eval_noise0/event",
    **{str(t): f"results/fill_box_tiny_v3_seed{t}/eval_noise0_seed0/event" for t in (1, 2, 3)},
    "3, gate PPO (`ppo_gate/`)": "results/fill_box_tiny_v3_seed3/eval_noise0_seed0/ppo_gate",
}


def _at_boundary(step: int, boundaries: list[int]) -> bool:
    return any(b <= step <= b + INTERVAL for b in boundaries)


def row(path: str) -> dict:
    episodes = load_evaluation(path)["episodes"]
    at, off, wrong, wrong_at_off = 0, 0, 0, 0
    correct = {True: [0, 0], False: [0, 0]}  # success -> [correct steps, steps]
    for e in episodes:
        updates = [u for u in e["updates"] if u > 0]
        at += sum(_at_boundary(u, e["boundaries"]) for u in updates)
        off += sum(not _at_boundary(u, e["boundaries"]) for u in updates)
        correct[bool(e["success"])][0] += e["sem_correct"]
        correct[bool(e["success"])][1] += e["sem_steps"]
        if e["success"]:
            continue
        first = next((i for i, ok in enumerate(e["sem_ok"]) if not ok), None)
        if first is None:
            continue
        wrong += 1
        step = e["ticks"][first]
        wrong_at_off += step in e["updates"] and not _at_boundary(step, e["boundaries"])
    n_fail = sum(not e["success"] for e in episodes)
    return {
        "sr": 100.0 * sum(bool(e["success"]) for e in episodes) / len(episodes),
        "at": at,
        "off": off,
        "acc_success": 100.0 * correct[True][0] / max(correct[True][1], 1),
        "acc_failed": 100.0 * correct[False][0] / max(correct[False][1], 1),
        "failed": n_fail,
        "wrong": wrong,
        "wrong_at_off": wrong_at_off,
    }


def main(out: Path) -> None:
    lines = [
        "| training seed | `event` SR | UPDATEs at a boundary | UPDATEs without one | semantic accuracy, "
        "successes / failures | failed episodes whose state goes wrong | of which at an UPDATE without "
        "a boundary |",
        "|---|---|---|---|---|---|---|",
    ]
    for t, path in EVALS.items():
        r = row(path)
        lines.append(
            f"| {t} | {r['sr']:.0f} | {r['at']} | {r['off']} "
            f"| {r['acc_success']:.1f} / {r['acc_failed']:.1f} "
            f"| {r['wrong']} of {r['failed']} | {r['wrong_at_off']} |"
        )
    out.write_text("\n".join(lines) + "\n")
    print(out.read_text())


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(Path(sys.argv[1]))
