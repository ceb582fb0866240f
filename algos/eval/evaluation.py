"""``cogwam-rl evaluate``: closed-loop evaluation of a checkpoint (or an in-memory policy) per task and
variant over the evaluation seed range, with cached episode records, paper-style metrics and media."""

from __future__ import annotations

import json
import time
import warnings
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import torch
from tqdm import tqdm

from cogwam_rl.checkpoint import META, resolve
from cogwam_rl.device import resolve_device
from cogwam_rl.envs import list_tasks, stale_task_versions, task_variants
from cogwam_rl.envs.bench import machine_info
from cogwam_rl.envs.torchrl_env import check_task_vocabulary
from cogwam_rl.gates import parse_gate
from cogwam_rl.policy import load_policy
from cogwam_rl.seeds import SEED_RANGES, seed_for

from .cache import EpisodeCache, device_tag, policy_fingerprint
from .metrics import summarize
from .report import write_outputs
from .rollout import run_episodes
from .video import replay_frames, timeline_png, write_video


@dataclass
class EvalConfig:
    """Attributes:
    checkpoint: run folder or checkpoint folder.
    tasks: tasks to evaluate (empty = the checkpoint's trained tasks, ``policy.json`` extra["tasks"], if
        recorded, else every task).
    variants: task variants.
    gate: gate spec (``cogwam_rl.gates``: sync, async:<n>, event[:<p>], oracle, oracle_state, never).
    episodes: seeds per task and variant.
    seed: index of the first seed in the evaluation range (``seed_for("evaluation", seed + i)``).
    workers: envs rolled out side by side, served by one batched policy call per replanning step.
    parallel: run those envs in ``ParallelEnv`` worker processes (slower on 2 cores, see the README).
    max_steps: control-step limit per episode (0 = the task's limit).
    out: output folder ('' = ``runs/eval/<checkpoint name>_<gate>``).
    cache: episode cache folder ('' = no cache).
    video: write head-camera videos of the first ``video_episodes`` episodes per task and variant.
    video_episodes: episodes per task and variant with a video (and a timeline).
    video_size: rendered frame side (pixels).
    timelines: write timeline PNGs for those episodes even without ``video``.
    device: where the policy runs.
    noise_scale: scale of the flow-matching sampler's starting noise (1 = as trained; 0 = deterministic
        chunks); part of the cache key when not 1.
    expert_beta: probability that a replanning step executes the scripted expert's chunk instead of the
        policy's (0 = the policy acts, the evaluation proper). At 1 the expert acts and the policy only
        keeps its Semantic State, which measures the semantic side on the expert's states (a diagnostic:
        SR is then the expert's). Part of the cache key when not 0.
    replan_interval: control steps executed per replanning step (0 = the checkpoint's, which its decision
        labels and training assumed; the paper executes 10 of 25). Another value is part of the policy's
        spec and so of the cache key.
    flow_steps: Euler steps of the flow-matching sampler per action chunk (0 = the checkpoint's
        ``fm_inference_steps``, 20 for the presets). Another value is part of the model config and so of
        the cache key.
    threads: torch threads during the run (0 = torch's default; on a shared 2-core machine more than one
        thread oversubscribes the cores and slows the policy many times over).
    """

    checkpoint: str = ""
    tasks: list[str] = field(default_factory=list)
    variants: list[str] = field(default_factory=lambda: ["std"])
    gate: str = "event"
    episodes: int = 50
    seed: int = 0
    workers: int = 4
    parallel: bool = False
    max_steps: int = 0
    out: str = ""
    cache: str = "runs/eval_cache"
    video: bool = False
    video_episodes: int = 1
    video_size: int = 192
    timelines: bool = True
    device: str = "cpu"
    noise_scale: float = 1.0
    expert_beta: float = 0.0
    replan_interval: int = 0
    flow_steps: int = 0
    threads: int = 1


def check_tasks(tasks: list[str], variants: list[str]) -> None:
    """Raises ``ValueError`` naming an unknown task or a variant a task does not have."""
    if not tasks or not variants:
        raise ValueError(f"need at least one task and one variant, got tasks={tasks} variants={variants}")
    known = list_tasks()
    for task in tasks:
        if task not in known:
            raise ValueError(f"unknown task {task!r}; valid tasks: {', '.join(known)}")
        for variant in variants:
            if variant not in task_variants(task):
                raise ValueError(
                    f"task {task!r} has no variant {variant!r}; valid: {', '.join(task_variants(task))}"
                )


def evaluate_policy(
    policy,
    tasks: list[str],
    variants: list[str],
    seeds: list[int],
    *,
    workers: int = 1,
    parallel: bool = False,
    max_steps: int = 0,
    expert_beta: float = 0.0,
    cache: str | Path | None = None,
    cache_key: str | None = None,
    trace_episodes: int = 0,
    progress: bool = False,
    checkpoint: str = "",
) -> dict:
    """Evaluates ``policy`` with its current gate on every (task, variant, seed).

    Args:
        policy: a :class:`~cogwam_rl.policy.CogWAMPolicy` (in memory or loaded); put in eval mode for the
            run, its action-noise generator restored afterwards.
        seeds: env seeds (e.g. ``[seed_for("evaluation", i) for i in range(50)]``).
        workers, parallel, max_steps, expert_beta: see :func:`~cogwam_rl.algos.eval.rollout.run_episodes`.
        cache: episode cache folder (None = no caching).
        cache_key: the model part of the cache key (default: :func:`policy_fingerprint`).
        trace_episodes: return the replay traces of the first this many seeds per task and variant
            (under ``"traces"``, for :func:`write_media`).
        checkpoint: where the policy came from (for the reports).

    Returns:
        ``{"checkpoint", "gate", "semantic", "tasks", "variants", "seeds", "metrics", "timing", "cache",
        "episodes", "traces"}``; ``metrics`` from :func:`~cogwam_rl.algos.eval.metrics.summarize`,
        ``episodes`` the records in (task, variant, seed) order.
    """
    check_tasks(list(tasks), list(variants))
    if not seeds:
        raise ValueError("need at least one seed (episodes >= 1)")
    gate = policy.gate.spec
    store = None
    if cache:
        model_key = cache_key or policy_fingerprint(policy)
        limits = dict(max_steps=max_steps, workers=workers, expert_beta=expert_beta)
        limits["device"] = device_tag(policy.device)
        limits["threads"] = torch.get_num_threads()
        store = EpisodeCache(cache, model=model_key, gate=policy.gate.cache_key, **limits)
    records: dict[tuple, dict] = {}
    traces: dict[str, dict] = {}
    ran = 0
    was_training, noise_state = policy.training, policy.generator.get_state()
    policy.eval()
    bar = tqdm(
        total=len(tasks) * len(variants) * len(seeds),
        desc=f"evaluate {gate}",
        unit="ep",
        disable=not progress,
    )
    start = time.perf_counter()
    try:
        for task in tasks:
            for variant in variants:
                want = set(seeds[:trace_episodes])
                todo = []
                for s in seeds:
                    record = store.get(task, variant, s) if store else None
                    trace = store.get_trace(task, variant, s) if record and s in want else None
                    if record is None or (s in want and trace is None):
                        todo.append(s)
                        continue
                    records[(task, variant, s)] = record
                    if s in want:
                        traces[f"{task}/{variant}/{s}"] = trace
                    bar.update(1)

                def done(record: dict, trace: dict, task=task, variant=variant, want=want) -> None:
                    records[(task, variant, record["seed"])] = record
                    if store:
                        store.put(record, trace)
                    if record["seed"] in want:
                        traces[f"{task}/{variant}/{record['seed']}"] = trace
                    bar.update(1)

                run_episodes(
                    policy,
                    task,
                    variant,
                    todo,
                    workers=workers,
                    parallel=parallel,
                    max_steps=max_steps,
                    expert_beta=expert_beta,
                    on_episode=done,
                )
                ran += len(todo)
    finally:
        bar.close()
        policy.train(was_training)
        policy.generator.set_state(noise_state)
    wall = time.perf_counter() - start
    episodes = [records[(t, v, s)] for t in tasks for v in variants for s in seeds]
    return {
        "checkpoint": checkpoint,
        "gate": gate,
        "semantic": bool(policy.cfg.semantic),
        "tasks": list(tasks),
        "variants": list(variants),
        "seeds": [int(s) for s in seeds],
        "metrics": summarize(episodes),
        "timing": {
            "wall_s": wall,
            "episodes_run": ran,
            "episodes_cached": len(episodes) - ran,
            "episodes_per_s": ran / wall if ran else None,
            "workers": workers,
            "parallel": parallel,
        },
        "cache": str(store.folder) if store else None,
        "episodes": episodes,
        "traces": traces,
    }


def write_media(
    result: dict,
    out: str | Path,
    *,
    video: bool = True,
    timelines: bool = True,
    size: int = 192,
    max_steps: int = 0,
) -> list[Path]:
    """Timeline PNGs (``<out>/timelines/``) and videos (``<out>/videos/``) of the episodes whose traces the
    result holds. Warns when a replay does not reproduce its record."""
    out = Path(out)
    by_key = {f"{r['task']}/{r['variant']}/{r['seed']}": r for r in result["episodes"]}
    written = []
    for key, trace in result.get("traces", {}).items():
        record = by_key[key]
        name = key.replace("/", "_")
        if timelines:
            written.append(timeline_png(record, out / "timelines" / f"{name}.png"))
        if video:
            frames, faithful = replay_frames(record, trace, size=size, max_steps=max_steps)
            if not faithful:
                warnings.warn(f"the replay of {key} did not reproduce its record", stacklevel=2)
            written.append(write_video(frames, out / "videos" / name))
    return written


def default_out(checkpoint: Path, gate: str) -> Path:
    name = checkpoint.parent.name if checkpoint.name == "checkpoint" else checkpoint.name
    safe = gate.replace(":", "-").replace("/", "_")
    return Path("runs/eval") / f"{name}_{safe}"


def _check_config(cfg: EvalConfig) -> Path:
    if not cfg.checkpoint:
        raise ValueError("checkpoint= is required (a run folder or a checkpoint folder)")
    resolve_device(cfg.device)
    try:
        folder = resolve(cfg.checkpoint)
    except FileNotFoundError as err:
        raise ValueError(f"checkpoint={cfg.checkpoint}: {err}") from None
    if cfg.episodes < 1:
        raise ValueError(f"episodes must be >= 1, got {cfg.episodes}")
    if cfg.workers < 1:
        raise ValueError(f"workers must be >= 1, got {cfg.workers}")
    if not cfg.noise_scale >= 0.0:
        raise ValueError(f"noise_scale must be >= 0, got {cfg.noise_scale}")
    if not 0.0 <= cfg.expert_beta <= 1.0:
        raise ValueError(f"expert_beta must be in [0, 1], got {cfg.expert_beta}")
    if cfg.flow_steps < 0:
        raise ValueError(f"flow_steps must be >= 0 (0 = the checkpoint's), got {cfg.flow_steps}")
    if cfg.replan_interval < 0:
        raise ValueError(f"replan_interval must be >= 0 (0 = the checkpoint's), got {cfg.replan_interval}")
    if cfg.max_steps < 0 or cfg.video_episodes < 0 or cfg.threads < 0:
        raise ValueError(
            f"max_steps, video_episodes and threads must be >= 0, got {cfg.max_steps}, {cfg.video_episodes}, "
            f"{cfg.threads}"
        )
    lo, hi = SEED_RANGES["evaluation"]
    if cfg.seed < 0 or cfg.seed + cfg.episodes > hi - lo:
        raise ValueError(
            f"seed={cfg.seed} with episodes={cfg.episodes} leaves the evaluation range of {hi - lo}"
        )
    parse_gate(cfg.gate)  # a bad spec fails here, naming the valid ones
    return folder


def evaluate(cfg: EvalConfig, progress: bool = True) -> dict:
    """Runs ``cogwam-rl evaluate``: loads the checkpoint with ``cfg.gate``, evaluates it (re-using cached
    episodes), writes ``metrics.json``, ``episodes.csv``, ``metrics.md`` and the media into the output
    folder, and returns the result of :func:`evaluate_policy` with ``config``, ``machine``, ``out`` and
    ``media`` added.

    Raises:
        ValueError: a missing checkpoint, unknown task or variant, bad gate spec, ``episodes < 1`` ...
    """
    folder = _check_config(cfg)
    meta = json.loads((folder / META).read_text())
    tasks = list(cfg.tasks) or list(meta.get("extra", {}).get("tasks") or []) or list_tasks()
    check_tasks(tasks, list(cfg.variants))
    recorded = meta.get("extra", {}).get("task_versions")  # absent in checkpoints made before fill_box v3
    for task, (old, new) in (stale_task_versions(recorded, tasks) if recorded else {}).items():
        warnings.warn(
            f"{folder} was trained on {task} v{old}; this code's {task} is v{new} (see its task docstring)",
            stacklevel=2,
        )
    policy = load_policy(folder, gate=cfg.gate, device=cfg.device, noise_scale=cfg.noise_scale)
    for task in tasks:  # before any rollout: a vocabulary that predates a task change fails mid-episode
        for variant in cfg.variants:
            check_task_vocabulary(policy.tokenizer, task, variant)
    if cfg.replan_interval:
        spec = policy.policy_spec
        if cfg.replan_interval > spec.horizon:
            raise ValueError(f"replan_interval={cfg.replan_interval} exceeds the chunk length {spec.horizon}")
        policy.policy_spec = replace(spec, replan_interval=cfg.replan_interval)
    if cfg.flow_steps:
        policy.cfg = replace(policy.cfg, fm_inference_steps=cfg.flow_steps)
    seeds = [seed_for("evaluation", cfg.seed + i) for i in range(cfg.episodes)]
    tag = policy.gate.spec + (f"_noise{cfg.noise_scale:g}" if cfg.noise_scale != 1.0 else "")
    tag += f"_expert{cfg.expert_beta:g}" if cfg.expert_beta else ""
    tag += f"_every{cfg.replan_interval}" if cfg.replan_interval else ""
    tag += f"_flow{cfg.flow_steps}" if cfg.flow_steps else ""
    out = Path(cfg.out) if cfg.out else default_out(folder, tag)
    threads = torch.get_num_threads()
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    try:
        result = evaluate_policy(
            policy,
            tasks,
            list(cfg.variants),
            seeds,
            workers=cfg.workers,
            parallel=cfg.parallel,
            max_steps=cfg.max_steps,
            expert_beta=cfg.expert_beta,
            cache=cfg.cache or None,
            trace_episodes=cfg.video_episodes if (cfg.video or cfg.timelines) else 0,
            progress=progress,
            checkpoint=str(folder),
        )
        machine = machine_info() | {"torch": torch.__version__, "torch_threads": torch.get_num_threads()}
    finally:
        torch.set_num_threads(threads)
    result.update({"config": asdict(cfg), "machine": machine, "out": str(out)})
    media = write_media(
        result, out, video=cfg.video, timelines=cfg.timelines, size=cfg.video_size, max_steps=cfg.max_steps
    )
    result["media"] = [str(p) for p in media]
    write_outputs(result, out)
    return result
