"""Where the generated Semantic State goes wrong in the single-task `fill_box` runs: UPDATEs without a
stage boundary, per training seed (4000-step pairs, `event` gate, evaluation seeds 0-49).

    python results/fill_box_tiny_v3_seed3/false_updates.py OUT.md

An UPDATE without a boundary is a needless one of the evaluation (`needless_update_ticks`: neither the
forced first one nor the first UPDATE at or after a true stage boundary); the others, less the forced
first, are at a boundary. A failed episode "goes wrong" at its first replanning step whose predicted
subtask differs from the true one.
Reads the episode records of results/fill_box_tiny_v3{,_seed1,_seed2,_seed3}, and of seed 3's gate after
`cogwam-rl finetune algo=ppo_gate` (results/fill_box_tiny_v3_seed3/ppo_gate).
"""

from __future__ import annotations

import sys
from pathlib import Path

from cogwam_rl.algos.eval.compare_runs import load_evaluation
from cogwam_rl.algos.eval.metrics import needless_update_ticks

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
from pooled_training_seeds import RUNS, _sr  # noqa: E402

EVALS = {  # row label -> evaluation folder (`event` of the 4000-step pairs, seeds 0-49)
    **{str(t): RUNS[t]["0-49"][1] for t in (0, 1, 2, 3)},
    "3, gate PPO (`ppo_gate/`)": "results/fill_box_tiny_v3_seed3/eval_noise0_seed0/ppo_gate",
}


def row(path: str) -> dict:
    episodes = load_evaluation(path)["episodes"]
    at, off, wrong, wrong_at_off = 0, 0, 0, 0
    correct = {True: [0, 0], False: [0, 0]}  # success -> [correct steps, steps]
    for e in episodes:
        needless = needless_update_ticks(e["boundaries"], e["updates"])
        off += len(needless)
        at += len({u for u in e["updates"] if u > 0}) - len(needless)
        correct[bool(e["success"])][0] += e["sem_correct"]
        correct[bool(e["success"])][1] += e["sem_steps"]
        if e["success"]:
            continue
        first = next((i for i, ok in enumerate(e["sem_ok"]) if not ok), None)
        if first is None:
            continue
        wrong += 1
        step = e["ticks"][first]
        wrong_at_off += step in needless
    n_fail = sum(not e["success"] for e in episodes)
    return {
        "sr": _sr(episodes),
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
