"""A task-weighted suite recipe over its training seeds, per task: CogWAM `event` against the no-state model
trained with the same weights (seeds 0-99), and against the unweighted run of the same training seed (seeds
0-49), each training seed alone and pooled.

    python results/suite_tiny_v3_fill3/pooled.py OUT.md [--recipe NAME] [TRAINING_SEED ...]

The recipe is `fill3` (`task_weights={fill_box:3}`, the default), `mix12000` (the frame-sized weights of
`mix12000.sh`) or `mix12000_rerun` (the same, with the rerun of training seed 0 on another machine,
`mix12000_steps.sh`, as a fourth run: `mix12000_step12000_event`); the training seeds 0 1 2 if none are
given. Reads
results/suite_tiny_v3_fill3/eval_noise0_seed{0,50}/ (fill3: `event` for seed 0, `seed<t>_event`, `no_state`;
mix12000: `mix12000_event`, `mix12000_seed<t>_event`, `mix12000_no_state`) and
results/suite_tiny_v3_sep_seed<t>/eval_noise0/event (`commands.sh`, `SEED=<t> bash seed.sh`, `mix12000.sh`,
`SEED=<t> bash mix12000_seed.sh`). One no-state model serves every training seed of a recipe, so the pooled
no-state pairs repeat its episodes. Intervals: the paired
bootstrap (`paired_difference`) over the episode pairs, the training seed in the episode key; they cover
the evaluation seeds, not another training seed.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import NamedTuple

from cogwam_rl.algos.eval.metrics import paired_difference
from cogwam_rl.algos.eval.report import format_difference

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "fill_box_tiny_v3_seed2"))
from pooled_training_seeds import _sr, episodes  # noqa: E402

S = Path("results/suite_tiny_v3_fill3")
TASKS = ("drawer", "fill_box", "handover", "sequence_press", "stack")


class Recipe(NamedTuple):
    seed0_event: str  # its `event` folder for training seed 0
    prefix: str  # the other seeds' folders are `<prefix>seed<t>_event`
    no_state: str  # the no-state model's folder (same weights)
    label: str
    script: str  # makes another training seed: `SEED=<t> bash <script>`
    reruns: tuple[tuple[str, int, str], ...] = ()  # repeated runs: (label, training seed, `event` folder)


RECIPES = {
    "fill3": Recipe("event", "", "no_state", "`fill_box` x3", "seed.sh"),
    "mix12000": Recipe("mix12000_event", "mix12000_", "mix12000_no_state", "`mix12000`", "mix12000_seed.sh"),
}
# the same recipe, with mix12000_steps.sh's rerun of training seed 0 as a fourth run
RERUN = ("0 (rerun)", 0, "mix12000_step12000_event")
RECIPES["mix12000_rerun"] = RECIPES["mix12000"]._replace(reruns=(RERUN,))


def _weighted(recipe: Recipe, t: int, first: int) -> Path:
    folder = recipe.seed0_event if t == 0 else f"{recipe.prefix}seed{t}_event"
    return S / f"eval_noise0_seed{first}" / folder


def _episodes(path: Path, t: int | str, recipe: Recipe = RECIPES["fill3"]) -> list[dict]:
    if not path.is_dir():
        raise SystemExit(f"missing evaluation {path} (run its script, or SEED={t} bash {S}/{recipe.script})")
    return episodes(str(path), t)


def _cell(a: list[dict], b: list[dict]) -> str:
    d = paired_difference(a, b)
    return f"{_sr(a):.1f} ({format_difference(d)})"


def _table(title: str, pairs: dict[str, tuple[list[dict], list[dict]]], baseline: str) -> str:
    lines = [
        f"**{title}**: SR of the weighted run, its paired difference to {baseline} [95% CI]",
        "",
        "| training seed | " + " | ".join(TASKS) + " | mean |",
        "|---|" + "---|" * (len(TASKS) + 1),
    ]
    for name, (a, b) in pairs.items():
        cells = [_cell([r for r in a if r["task"] == k], [r for r in b if r["task"] == k]) for k in TASKS]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {_cell(a, b)} |")
    return "\n".join(lines) + "\n"


def main(out: Path, seeds: list[int], name: str = "fill3") -> None:
    recipe = RECIPES[name]
    vs_none, vs_unweighted = {}, {}
    runs = [(str(t), t, lambda f, t=t: _weighted(recipe, t, f)) for t in seeds]
    runs += [(label, t, lambda f, d=d: S / f"eval_noise0_seed{f}" / d) for label, t, d in recipe.reruns]
    no_state = [S / f"eval_noise0_seed{f}" / recipe.no_state for f in (0, 50)]
    for label, t, folder in runs:
        key = label.replace(" ", "")  # the pairing key: one per run
        vs_none[label] = (
            [r for f in (0, 50) for r in _episodes(folder(f), key, recipe)],
            [r for path in no_state for r in _episodes(path, key, recipe)],
        )
        unweighted = Path(f"results/suite_tiny_v3_sep_seed{t}/eval_noise0/event")
        vs_unweighted[label] = (_episodes(folder(0), key, recipe), _episodes(unweighted, key))
    if len(runs) > 1:
        for pairs in (vs_none, vs_unweighted):
            pairs["pooled " + ", ".join(label for label, _, _ in runs)] = tuple(
                [r for label, _, _ in runs for r in pairs[label][i]] for i in (0, 1)
            )
    none = f"{recipe.label} `event` - no-state {recipe.label}, seeds 0-99"
    unweighted = f"{recipe.label} `event` - unweighted `event`, seeds 0-49"
    text = "\n".join(
        [_table(none, vs_none, "the no-state model"), _table(unweighted, vs_unweighted, "the unweighted run")]
    )
    out.write_text(text)
    print(text)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    args, name = sys.argv[2:], "fill3"
    if args[:1] == ["--recipe"]:
        if len(args) < 2 or args[1] not in RECIPES:
            raise SystemExit(f"--recipe takes one of {sorted(RECIPES)}, got {args[1:2]}\n{__doc__}")
        name, args = args[1], args[2:]
    try:
        training_seeds = [int(a) for a in args] or [0, 1, 2]
    except ValueError:
        raise SystemExit(f"training seeds must be integers, got {args}\n{__doc__}") from None
    main(Path(sys.argv[1]), training_seeds, name)
