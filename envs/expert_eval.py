"""Expert and random-policy checks: success from reset, from perturbed states, and of a random policy.

Perturbations (issue "Foundation", experts must take over from any state):

- ``random``: 20-60 uniformly random control steps after reset, then a fresh expert.
- ``mid_stage``: the expert runs until a random stage has been active for a few steps, 5 random steps
  follow, then a *fresh* expert (no memory of the first one) finishes: a stage left half done.

Seeds: these checks use ``seed_offset + i`` for episode ``i`` (default offset 0). The dataset and
evaluation seed ranges of later issues are disjoint from each other; the expert check is only a
property of the suite, not a result.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np
from tqdm import tqdm

from cogwam_rl.atomic import write_json_atomic

from . import list_tasks, make, make_expert

PERTURBATIONS = ("none", "random", "mid_stage")


@dataclass
class EpisodeResult:
    seed: int
    success: bool
    steps: int
    stage_done_step: list[int]
    failure_reason: str = ""
    unstable: bool = False


def _random_action(rng: np.random.Generator, dim: int) -> np.ndarray:
    return rng.uniform(-1.0, 1.0, dim).astype(np.float32)


def run_expert_episode(
    task: str, seed: int, perturb: str = "none", variant: str = "std", noise_std: float = 0.0, env=None
) -> EpisodeResult:
    """One expert episode on ``task`` from ``seed``, optionally from a perturbed state."""
    if perturb not in PERTURBATIONS:
        raise ValueError(f"unknown perturbation {perturb!r}; valid: {', '.join(PERTURBATIONS)}")
    env = env or make(task, variant=variant)
    rng = np.random.default_rng([seed, 7])
    obs, info = env.reset(seed=seed)
    done = False
    dim = env.action_space.shape[0]

    def step(action):
        nonlocal obs, info, done
        obs, _, term, trunc, info = env.step(action)
        done = term or trunc

    if perturb == "random":
        for _ in range(int(rng.integers(20, 61))):
            if done:
                break
            step(_random_action(rng, dim))
    elif perturb == "mid_stage":
        first = make_expert(env, noise_std=noise_std, seed=seed)
        stage = int(rng.integers(info["num_stages"]))
        hold = int(rng.integers(2, 9))
        active_for = 0
        while not done and active_for < hold:
            step(first.act(obs, info))
            active_for = active_for + 1 if info["stage_index"] == stage else 0
            if info["stage_index"] > stage:
                break
        for _ in range(5):
            if done:
                break
            step(_random_action(rng, dim))
    expert = make_expert(env, noise_std=noise_std, seed=seed + 1)
    while not done:
        step(expert.act(obs, info))
    return EpisodeResult(
        seed=seed,
        success=bool(info["success"]),
        steps=int(info["t"]),
        stage_done_step=[int(x) for x in info["stage_done_step"]],
        failure_reason=info["failure_reason"],
        unstable=bool(info["unstable"]),
    )


def run_random_episode(task: str, seed: int, variant: str = "std", env=None) -> EpisodeResult:
    """A uniformly random policy for one full episode."""
    env = env or make(task, variant=variant)
    rng = np.random.default_rng([seed, 11])
    _, info = env.reset(seed=seed)
    done = False
    while not done:
        _, _, term, trunc, info = env.step(_random_action(rng, env.action_space.shape[0]))
        done = term or trunc
    return EpisodeResult(
        seed,
        bool(info["success"]),
        int(info["t"]),
        [int(x) for x in info["stage_done_step"]],
        info["failure_reason"],
        bool(info["unstable"]),
    )


@dataclass
class ExpertCheckConfig:
    """``cogwam-rl experts``: expert success tables.

    Attributes:
        tasks: tasks to check (default: all).
        variants: variants to check.
        episodes: episodes from reset per task and variant.
        perturbed: episodes per perturbation kind (``random`` and ``mid_stage``).
        random_episodes: episodes of a uniformly random policy.
        seed_offset: first seed.
        noise_std: expert action noise.
        out: JSON file for the results ('' = do not write).
    """

    tasks: list[str] = field(default_factory=list)
    variants: list[str] = field(default_factory=lambda: ["std"])
    episodes: int = 100
    perturbed: int = 50
    random_episodes: int = 20
    seed_offset: int = 0
    noise_std: float = 0.0
    out: str = "results/experts.json"


def stage_durations(results: list[EpisodeResult]) -> list[float]:
    """Median control steps per stage over successful episodes (reset to the first latch, first to
    second, ...); stage ``k``'s median is over the episodes that have a stage ``k``."""
    rows = [np.diff([0, *r.stage_done_step]) for r in results if r.success]
    width = max((len(r) for r in rows), default=0)
    return [float(np.median([r[k] for r in rows if len(r) > k])) for k in range(width)]


def check_experts(cfg: ExpertCheckConfig, progress: bool = True) -> dict:
    """Runs the expert and random-policy checks; returns (and optionally writes) a summary dict."""
    tasks = cfg.tasks or list_tasks()
    summary: dict = {"config": asdict(cfg), "tasks": {}}
    for task in tasks:
        for variant in cfg.variants:
            env = make(task, variant=variant)
            key = f"{task}/{variant}"
            entry: dict = {}
            jobs = [("none", cfg.episodes), ("random", cfg.perturbed), ("mid_stage", cfg.perturbed)]
            for perturb, n in jobs:
                seeds = range(cfg.seed_offset, cfg.seed_offset + n)
                it = tqdm(seeds, desc=f"{key} expert/{perturb}", disable=not progress, leave=False)
                res = [run_expert_episode(task, s, perturb, variant, cfg.noise_std, env=env) for s in it]
                entry[perturb] = _rates(res)
                if perturb == "none":
                    entry["stage_steps"] = stage_durations(res)
                    entry["stage_texts_example"] = [s.text for s in env.tracker.stages]
            seeds = range(cfg.seed_offset, cfg.seed_offset + cfg.random_episodes)
            it = tqdm(seeds, desc=f"{key} random", disable=not progress, leave=False)
            entry["random_policy"] = _rates([run_random_episode(task, s, variant, env=env) for s in it])
            n_pert = entry["random"]["episodes"] + entry["mid_stage"]["episodes"]
            entry["perturbed"] = {
                "episodes": n_pert,
                "success_rate": (entry["random"]["successes"] + entry["mid_stage"]["successes"])
                / max(n_pert, 1),
            }
            summary["tasks"][key] = entry
            env.close()
    if cfg.out:
        write_json_atomic(cfg.out, summary)
    return summary


def _rates(results: list[EpisodeResult]) -> dict:
    n = len(results)
    succ = sum(r.success for r in results)
    return {
        "episodes": n,
        "successes": succ,
        "success_rate": succ / max(n, 1),
        "mean_steps": float(np.mean([r.steps for r in results])) if results else 0.0,
        "failures": {
            str(r.seed): r.failure_reason or ("unstable" if r.unstable else "timeout")
            for r in results
            if not r.success
        },
    }


def format_table(summary: dict) -> str:
    """Markdown table of a :func:`check_experts` summary."""
    lines = [
        "| task | expert SR (from reset) | perturbed: random start | perturbed: mid-stage | perturbed: all "
        "| random policy SR | mean expert steps |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, e in summary["tasks"].items():

        def cell(d):
            return (
                f"{100 * d['success_rate']:.0f}% ({d['successes']}/{d['episodes']})"
                if "successes" in d
                else (f"{100 * d['success_rate']:.0f}% (n={d['episodes']})")
            )

        lines.append(
            f"| {key} | {cell(e['none'])} | {cell(e['random'])} | {cell(e['mid_stage'])} "
            f"| {cell(e['perturbed'])} "
            f"| {cell(e['random_policy'])} | {e['none']['mean_steps']:.0f} |"
        )
    return "\n".join(lines)
