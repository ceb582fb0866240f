"""Where the first grasp goes wrong: replays the cached traces of evaluations and measures the first pick.

For every episode of ``stack``, ``fill_box`` and ``handover`` it re-runs the seed with the recorded
actions (the same replay as ``cogwam-rl evaluate video=true``) and follows the arm that the first stage
names: the closest approach of its pinch site to a centre of the object(s) it is to pick (``stack``: the
middle block; ``fill_box``: any item; ``handover``: the block) within the first 150 control steps, and
whether it grasps one (both fingers in contact). Usage:

    python results/suite_tiny_d300/reach.py OUT.md EVAL_DIR [EVAL_DIR ...]

Each ``EVAL_DIR`` is an evaluation's output folder; its ``metrics.json`` names the episode cache that
holds the traces (``runs/eval_cache/<key>``), so run the evaluation first.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from cogwam_rl.envs import make

TASKS = ("stack", "fill_box", "handover")
STEPS = 150
NEAR = 0.015  # m: about how far off centre a 4 cm cube can still be grasped


def first_pick(task: str, record: dict, trace: dict) -> tuple[float, bool]:
    """``(closest approach in m, grasped)`` of the arm named by the first stage, over ``STEPS`` steps."""
    env = make(task, variant=record["variant"])
    try:
        _, info = env.reset(seed=int(record["seed"]))
        sim, t = env.unwrapped, env.unwrapped.task
        arm = info["stage_texts"][0].split(" arm")[0]
        if task == "stack":
            geoms, bodies = [t.geom("mid")], [t.body("mid")]
        elif task == "fill_box":
            geoms, bodies = list(t.item_geoms), list(t.item_bodies)
        else:
            geoms, bodies = [t.block_geom], [t.block_body]
        site = sim.arms[arm].site_id
        best, grasped = np.inf, False
        for action in trace["actions"][:STEPS]:
            ended = any(env.step(action)[2:4])
            p = sim.data.site_xpos[site]
            best = min(best, min(float(np.linalg.norm(p - sim.data.xpos[b])) for b in bodies))
            grasped = grasped or any(sim.grasped(arm, g) for g in geoms)
            if ended:
                break
        return best, grasped
    finally:
        env.close()


def measure(eval_dir: Path, task: str) -> dict:
    data = json.loads((eval_dir / "metrics.json").read_text())
    cache = Path(data["cache"])
    rows = []
    for rec in (r for r in data["episodes"] if r["task"] == task):
        npz = cache / task / rec["variant"] / f"{rec['seed']}.npz"
        with np.load(npz, allow_pickle=False) as tr:
            rows.append((*first_pick(task, rec, {"actions": tr["actions"]}), bool(rec["success"])))
    d = np.array([r[0] for r in rows]) * 100
    g = np.array([r[1] for r in rows])
    med = lambda x: f"{np.median(x):.1f}" if len(x) else "n/a"  # noqa: E731
    return {
        "episodes": len(rows),
        "grasped": 100 * g.mean(),
        "closest": med(d),
        "closest_grasped": med(d[g]),
        "closest_missed": med(d[~g]),
        "near": 100 * np.mean(d < NEAR * 100),
        "sr": 100 * np.mean([r[2] for r in rows]),
    }


def main(out: str, *evals: str) -> None:
    lines = [
        "| evaluation | task | episodes | first pick grasped % | closest approach cm (grasped / missed) "
        f"| within {NEAR * 100:.1f} cm % | SR |",
        "|---|---|---|---|---|---|---|",
    ]
    for e in evals:
        for task in TASKS:
            m = measure(Path(e), task)
            lines.append(
                f"| {e} | {task} | {m['episodes']} | {m['grasped']:.0f} | {m['closest']} "
                f"({m['closest_grasped']} / {m['closest_missed']}) | {m['near']:.0f} | {m['sr']:.0f} |"
            )
            print(lines[-1], flush=True)
    Path(out).write_text("\n".join(lines) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(*sys.argv[1:])
