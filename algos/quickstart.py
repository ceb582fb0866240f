"""``make quickstart``: the main job, end to end on a 2-core CPU machine.

1. demonstrations of ``tasks`` (scripted experts, resumable);
2. pretraining of ``model`` with the Semantic State (``<out>/cogwam``) and of the ``model.semantic=false``
   baseline (``<out>/no_state``) on the same data and step budget;
3. closed-loop evaluation on held-out evaluation seeds: CogWAM under each of ``gates`` and the baseline;
4. the comparison table (paired bootstrap intervals against the baseline), ``metrics.json``,
   ``compare.md``, plots (training curves, SR per run) and one video with its timeline.

Every stage reuses what an earlier (possibly killed) run left: demonstrations resume by shard, training
resumes from its last checkpoint, evaluated episodes come from the cache.
"""

from __future__ import annotations

import io
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

from cogwam_rl.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from cogwam_rl.device import resolve_device
from cogwam_rl.policy import load_model_config, load_policy
from cogwam_rl.seeds import seed_for

from .bc import PretrainConfig, ValidationConfig, train
from .bc.config import OptimConfig
from .bc.train import check_same_config, checkpoint_step, complete_checkpoints, dataset_folders
from .eval import compare, compare_table, evaluate_policy, write_media
from .eval.report import format_difference


@dataclass
class QuickstartConfig:
    """Attributes:
    out: output folder.
    tasks: tasks to train and evaluate on.
    model: model preset (``configs/model``).
    steps: pretraining steps of each of the two models.
    batch_size: physical batch.
    lr: peak learning rate of every parameter group (planner, queries, world/action model).
    demo_episodes: demonstrations per task.
    episodes: evaluation seeds per task (held out: the evaluation seed range).
    seed: first evaluation-seed index.
    train_seed: initialisation, batch and sampling seed of both pretraining runs (``pretrain``'s ``seed``).
    noise_scale: start-noise scale of the flow-matching sampler in evaluation (``evaluate``'s
        ``noise_scale``). The default 0 gives deterministic chunks; 1 is the trained distribution. Over seven
        training seeds (README) the margin over the baseline averaged +32 SR points at 0 against +24 at
        1, and it reached 20 points in 6 seeds against 4 (it was smaller at 0 in one seed).
    gates: gates CogWAM is evaluated with; the first ``event`` one is compared with the baseline.
    workers: envs per batched policy call in evaluation.
    video: write one video (and timeline) of the first episode under ``event``.
    max_steps: control-step limit of evaluation episodes (0 = the task's own limit).
    threads: torch threads (0 = torch's default).
    device: where both models train and run in evaluation (``cpu``, ``cuda``, ``cuda:<i>``, ``mps``).
    parallel_train: train the two models side by side, one process and one thread each.
    parallel_eval: evaluate in single-thread processes (the baseline as soon as its training ends,
        while CogWAM still trains; then CogWAM's gates split over two). They fill the episode cache
        that the report then reads back, so the records are those of an evaluation in one process
        (tested; the measured latencies differ, as they do from run to run).
    """

    out: str = "runs/quickstart"
    tasks: list[str] = field(default_factory=lambda: ["sequence_press"])
    model: str = "tiny"
    steps: int = 3000
    batch_size: int = 64
    lr: float = 1.0e-3
    demo_episodes: int = 100
    episodes: int = 20
    seed: int = 0
    train_seed: int = 0
    noise_scale: float = 0.0
    gates: list[str] = field(default_factory=lambda: ["sync", "event", "oracle"])
    workers: int = 10
    video: bool = True
    max_steps: int = 0
    threads: int = 0
    device: str = "cpu"
    parallel_train: bool = True
    parallel_eval: bool = True


def _pretrain_config(cfg: QuickstartConfig, name: str, **model_overrides) -> PretrainConfig:
    out = Path(cfg.out) / name
    base = PretrainConfig(
        name=name,
        tasks=list(cfg.tasks),
        demo_episodes=cfg.demo_episodes,
        model=load_model_config(cfg.model, **model_overrides),
        steps=cfg.steps,
        batch_size=cfg.batch_size,
        optim=replace(OptimConfig(), lr_planner=cfg.lr, lr_queries=cfg.lr, lr_world_action=cfg.lr),
        out=str(out),
        threads=cfg.threads,
        device=cfg.device,
        checkpoint_every=max(100, cfg.steps // 5),
        # three held-out validations (7 s each for tiny) instead of one per 500 steps; they draw from
        # their own generator: a fresh clone trained the weights of results/quickstart bit for bit
        val=replace(ValidationConfig(), every=max(100, cfg.steps // 3)),
        seed=cfg.train_seed,
    )
    return replace(base, resume=bool(complete_checkpoints(out)))


def _train_one(pcfg: PretrainConfig, position: int, progress: bool) -> None:
    import torch

    torch.set_num_threads(1)
    _bar_position(position, progress)
    train(pcfg, progress=progress)


def _bar_position(position: int, progress: bool) -> None:
    if progress:  # one bar line per process
        from functools import partialmethod

        from tqdm.auto import tqdm

        tqdm.__init__ = partialmethod(tqdm.__init__, position=position)


@dataclass(frozen=True)
class _EvalJob:
    """One closed-loop evaluation of the quickstart: a run's checkpoint under one gate."""

    run: str  # the run folder
    gate: str
    trace: int  # episodes per task whose replay trace is kept (for the video)


def _evaluate(job: _EvalJob, cfg: QuickstartConfig, progress: bool) -> dict:
    """``evaluate_policy`` of ``job`` with the quickstart's seeds and cache: the one call that the report
    and the processes filling the cache share, so that both key the same cache entries."""
    seeds = [seed_for("evaluation", cfg.seed + i) for i in range(cfg.episodes)]
    policy = load_policy(Path(job.run), gate=job.gate, device=cfg.device, noise_scale=cfg.noise_scale)
    return evaluate_policy(
        policy,
        cfg.tasks,
        ["std"],
        seeds,
        workers=cfg.workers,
        max_steps=cfg.max_steps,
        cache=Path(cfg.out) / "eval_cache",
        progress=progress,
        trace_episodes=job.trace,
        checkpoint=str(Path(job.run) / "checkpoint"),
    )


def _evaluate_jobs(jobs: list[_EvalJob], cfg: QuickstartConfig, position: int, progress: bool) -> None:
    import torch

    torch.set_num_threads(1)
    _bar_position(position, progress)
    for job in jobs:
        _evaluate(job, cfg, progress)


def _start_evaluations(jobs: list[_EvalJob], cfg: QuickstartConfig, position: int, progress: bool):
    """A started process running ``jobs`` one after the other, one torch thread."""
    import multiprocessing as mp

    proc = mp.get_context("spawn").Process(target=_evaluate_jobs, args=(jobs, cfg, position, progress))
    proc.start()
    return proc


def _join_evaluations(procs: list) -> None:
    """Waits for cache-filling processes; one that failed only costs time (the report evaluates what
    is missing from the cache itself)."""
    for p in procs:
        p.join()
        if p.exitcode != 0:
            print(f"quickstart: an evaluation process exited with {p.exitcode}; the report runs the rest")


def _split(jobs: list[_EvalJob], parts: int) -> list[list[_EvalJob]]:
    """Longest first onto the least loaded part. Jobs are not split by seed: the episodes of a batched
    evaluation depend on which seeds share its batches, and the cache keys them on that."""
    loads, groups = [0.0] * parts, [[] for _ in range(parts)]
    for job in sorted(jobs, key=lambda j: -_cost(j)):
        i = loads.index(min(loads))
        groups[i].append(job)
        loads[i] += _cost(job)
    return [g for g in groups if g]


def _cost(job: _EvalJob) -> float:
    # measured on the quickstart (20 seeds): sync 11.3 s, oracle 11.1 s, event with its trace 13.3 s
    return 1.2 if job.trace else 1.0


def _train_side_by_side(
    configs: list[PretrainConfig], progress: bool, then: dict[str, Callable[[int], object]] | None = None
) -> list:
    """Trains the runs in one process each, one torch thread each: on a 2-core machine two
    single-thread runs side by side finish sooner than the same runs one after the other.

    ``then[name](position)`` starts a process (e.g. :func:`_start_evaluations`) as soon as run ``name``
    has trained, on the core it leaves free; those processes are returned, still running."""
    import multiprocessing as mp
    from multiprocessing.connection import wait

    ctx = mp.get_context("spawn")
    print(f"quickstart: pretraining {', '.join(c.name for c in configs)} side by side, one core each")
    procs = {c.name: ctx.Process(target=_train_one, args=(c, i, progress)) for i, c in enumerate(configs)}
    for p in procs.values():
        p.start()
    running, evals = dict(procs), []
    while running:
        wait([p.sentinel for p in running.values()])
        for name, p in list(running.items()):
            if p.exitcode is None:
                continue
            del running[name]
            if p.exitcode == 0 and then and name in then:
                print(f"quickstart: {name} trained; evaluating it while the others train")
                evals.append(then[name](len(configs) + len(evals)))
    failed = [name for name, p in procs.items() if p.exitcode != 0]
    if failed:
        _join_evaluations(evals)
        raise RuntimeError(f"pretraining failed for {failed}; see the output above (rerun to resume)")
    return evals


def _trained(pcfg: PretrainConfig) -> bool:
    """Whether ``pcfg``'s run is complete; a run folder made with another recipe (e.g. another
    ``train_seed``) is an error, not a model to re-use."""
    done = complete_checkpoints(Path(pcfg.out))
    if not done:
        return False
    try:
        check_same_config(done[-1], pcfg)
    except ValueError as err:
        msg = f"{pcfg.out} holds a {pcfg.name} run of another recipe; choose another out= ({err})"
        raise ValueError(msg) from None
    return checkpoint_step(done[-1]) >= pcfg.steps


def run(cfg: QuickstartConfig, progress: bool = True) -> dict:
    """Runs the main job; returns the content of ``<out>/metrics.json``."""
    if not cfg.gates:
        raise ValueError("gates must name at least one gate")
    if not cfg.noise_scale >= 0.0:
        raise ValueError(f"noise_scale must be >= 0, got {cfg.noise_scale}")
    resolve_device(cfg.device)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    # 1. demonstrations (shared by both runs)
    runs = {"cogwam": {}, "no_state": {"semantic": False}}
    configs = {name: _pretrain_config(cfg, name, **kw) for name, kw in runs.items()}
    data = [str(p) for p in dataset_folders(configs["cogwam"], progress)]
    seconds = {"demos": time.perf_counter() - t0}
    # 2. pretraining, same data and budget
    todo = []
    for name, pcfg in configs.items():
        pcfg.data = data
        if _trained(pcfg):
            print(f"quickstart: {name} already trained ({pcfg.out})")
        else:
            todo.append(pcfg)
    event = next((g for g in cfg.gates if g.startswith("event")), cfg.gates[0])
    cogwam_run = configs["cogwam"].out
    jobs = {f"cogwam {g}": _EvalJob(cogwam_run, g, 1 if g == event else 0) for g in cfg.gates}
    baseline = "no_state"
    jobs[baseline] = _EvalJob(configs["no_state"].out, "sync", 0)  # no gate: it has no Semantic State
    evals = []
    t1 = time.perf_counter()
    if cfg.parallel_train and len(todo) > 1:
        then = {baseline: lambda pos: _start_evaluations([jobs[baseline]], cfg, pos, progress)}
        evals = _train_side_by_side(todo, progress, then if cfg.parallel_eval else None)
    else:
        for pcfg in todo:
            print(f"quickstart: pretraining {pcfg.name} ({cfg.model}, {cfg.steps} steps)")
            train(pcfg, progress=progress)
    seconds["pretrain"] = time.perf_counter() - t1
    # 3. closed-loop evaluation on held-out seeds (filled in parallel, then read back in order)
    t2 = time.perf_counter()
    if cfg.parallel_eval:
        started = {baseline} if evals else set()  # the only job _train_side_by_side starts early
        rest = {name: job for name, job in jobs.items() if name not in started}
        groups = _split(list(rest.values()), 2)
        print(f"quickstart: evaluating {', '.join(rest)} in {len(groups)} processes, one core each")
        evals += [_start_evaluations(g, cfg, i, progress) for i, g in enumerate(groups)]
        _join_evaluations(evals)
    results = {name: _evaluate(job, cfg, progress) for name, job in jobs.items()}
    seconds["evaluate"] = time.perf_counter() - t2
    # 4. report
    diffs = {n: compare(r, results[baseline]) for n, r in results.items() if n != baseline}
    table = compare_table(results, baseline, diffs=diffs)
    diff = diffs[f"cogwam {event}"]
    media = write_media(
        results[f"cogwam {event}"], out, video=cfg.video, timelines=True, max_steps=cfg.max_steps
    )
    plots = _plots(results, configs, out)
    seconds["report"] = time.perf_counter() - t2 - seconds["evaluate"]
    seconds["total"] = time.perf_counter() - t0
    summary = {
        "config": cfg.__dict__,
        "data": data,
        "runs": {name: pcfg.out for name, pcfg in configs.items()},
        "metrics": {name: r["metrics"] for name, r in results.items()},
        "timing": {name: r["timing"] for name, r in results.items()},  # of the report's read-back
        "event_minus_baseline_sr": diff["overall"],
        "media": [str(p) for p in media] + [str(p) for p in plots],
        "seconds": seconds,  # wall time per stage of this call (stages re-used from a folder are fast)
    }
    write_json_atomic(out / "metrics.json", summary)
    d = diff["overall"]
    text = [
        f"# Quickstart: {', '.join(cfg.tasks)}, `{cfg.model}`, {cfg.steps} steps, "
        f"{cfg.episodes} held-out seeds"
        + (f", training seed {cfg.train_seed}" if cfg.train_seed else "")
        + (f", sampler noise x{cfg.noise_scale:g}" if cfg.noise_scale != 1.0 else ""),
        "",
        table,
        "",
        f"CogWAM `{event}` minus the no-state baseline, SR: {format_difference(d)} points "
        f"(paired bootstrap 95%, n={d['n']}).",
        "",
    ]
    write_text_atomic(out / "compare.md", "\n".join(text))
    print("\n".join(text))
    print("quickstart: wall time " + ", ".join(f"{k} {v:.1f} s" for k, v in seconds.items()))
    print(f"quickstart: wrote {out}/metrics.json, {out}/compare.md, plots in {out}/plots, media in {out}")
    return summary


def _plots(results: dict[str, dict], configs: dict[str, PretrainConfig], out: Path) -> list[Path]:
    """SR / SSR per run (bar chart) and a copy of each run's training figure."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(results)
    sr = [results[n]["metrics"]["overall"]["sr"] or 0.0 for n in names]
    ssr = [results[n]["metrics"]["overall"]["ssr"] or 0.0 for n in names]
    fig, ax = plt.subplots(figsize=(7, 3.5))
    xs = range(len(names))
    ax.bar([x - 0.2 for x in xs], sr, width=0.4, label="SR")
    ax.bar([x + 0.2 for x in xs], ssr, width=0.4, label="SSR")
    ax.set_xticks(list(xs), names, rotation=15)
    ax.set(ylabel="percent", ylim=(0, 100), title="closed-loop success on held-out seeds")
    ax.legend()
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    plt.close(fig)
    written = [write_bytes_atomic(out / "plots" / "success.png", buf.getvalue())]
    for name, pcfg in configs.items():
        src = Path(pcfg.out) / "plots" / "training.png"
        if src.is_file():
            dst = out / "plots" / f"training_{name}.png"
            shutil.copyfile(src, dst)
            written.append(dst)
    return written
