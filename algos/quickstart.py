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
from dataclasses import dataclass, field, replace
from pathlib import Path

from cogwam_rl.atomic import write_bytes_atomic, write_json_atomic, write_text_atomic
from cogwam_rl.policy import load_model_config, load_policy
from cogwam_rl.seeds import seed_for

from .bc import PretrainConfig, ValidationConfig, train
from .bc.config import OptimConfig
from .bc.train import check_same_config, checkpoint_step, complete_checkpoints, dataset_folders
from .eval import compare, compare_table, evaluate_policy, write_media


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
        ``noise_scale``). The default 0 gives deterministic chunks; 1 is the trained distribution. Over five
        training seeds (README) the margin over the baseline was never smaller at 0 than at 1 (mean +31
        against +20 SR points), and it reached 20 points in 4 seeds against 2.
    gates: gates CogWAM is evaluated with; the first ``event`` one is compared with the baseline.
    workers: envs per batched policy call in evaluation.
    video: write one video (and timeline) of the first episode under ``event``.
    max_steps: control-step limit of evaluation episodes (0 = the task's own limit).
    threads: torch threads (0 = torch's default).
    parallel_train: train the two models side by side, one process and one thread each.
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
    parallel_train: bool = True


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
        checkpoint_every=max(100, cfg.steps // 5),
        # three held-out validations (7 s each for tiny) instead of one per 500 steps; they draw from
        # their own generator, so the trained weights are the same either way
        val=replace(ValidationConfig(), every=max(100, cfg.steps // 3)),
        seed=cfg.train_seed,
    )
    return replace(base, resume=bool(complete_checkpoints(out)))


def _train_one(pcfg: PretrainConfig, position: int, progress: bool) -> None:
    import torch

    torch.set_num_threads(1)
    if progress:  # one bar line per run
        from functools import partialmethod

        from tqdm.auto import tqdm

        tqdm.__init__ = partialmethod(tqdm.__init__, position=position)
    train(pcfg, progress=progress)


def _train_side_by_side(configs: list[PretrainConfig], progress: bool) -> None:
    """Trains the runs in one process each, one torch thread each: on a 2-core machine two
    single-thread runs side by side finish sooner than the same runs one after the other."""
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    print(f"quickstart: pretraining {', '.join(c.name for c in configs)} side by side, one core each")
    procs = [ctx.Process(target=_train_one, args=(c, i, progress)) for i, c in enumerate(configs)]
    for p in procs:
        p.start()
    for p in procs:
        p.join()
    failed = [c.name for c, p in zip(configs, procs, strict=True) if p.exitcode != 0]
    if failed:
        raise RuntimeError(f"pretraining failed for {failed}; see the output above (rerun to resume)")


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
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    # 1. demonstrations (shared by both runs)
    runs = {"cogwam": {}, "no_state": {"semantic": False}}
    configs = {name: _pretrain_config(cfg, name, **kw) for name, kw in runs.items()}
    data = [str(p) for p in dataset_folders(configs["cogwam"], progress)]
    # 2. pretraining, same data and budget
    todo = []
    for name, pcfg in configs.items():
        pcfg.data = data
        if _trained(pcfg):
            print(f"quickstart: {name} already trained ({pcfg.out})")
        else:
            todo.append(pcfg)
    if cfg.parallel_train and len(todo) > 1:
        _train_side_by_side(todo, progress)
    else:
        for pcfg in todo:
            print(f"quickstart: pretraining {pcfg.name} ({cfg.model}, {cfg.steps} steps)")
            train(pcfg, progress=progress)
    # 3. closed-loop evaluation on held-out seeds
    seeds = [seed_for("evaluation", cfg.seed + i) for i in range(cfg.episodes)]
    cache = out / "eval_cache"
    results: dict[str, dict] = {}
    event = next((g for g in cfg.gates if g.startswith("event")), cfg.gates[0])
    common = dict(workers=cfg.workers, max_steps=cfg.max_steps, cache=cache, progress=progress)
    for gate in cfg.gates:
        policy = load_policy(Path(configs["cogwam"].out), gate=gate, noise_scale=cfg.noise_scale)
        results[f"cogwam {gate}"] = evaluate_policy(
            policy,
            cfg.tasks,
            ["std"],
            seeds,
            trace_episodes=1 if gate == event else 0,
            checkpoint=str(Path(configs["cogwam"].out) / "checkpoint"),
            **common,
        )
    baseline = "no_state"
    policy = load_policy(Path(configs["no_state"].out), gate="sync", noise_scale=cfg.noise_scale)  # no gate
    results[baseline] = evaluate_policy(
        policy,
        cfg.tasks,
        ["std"],
        seeds,
        checkpoint=str(Path(configs["no_state"].out) / "checkpoint"),
        **common,
    )
    # 4. report
    table = compare_table(results, baseline)
    diff = compare(results[f"cogwam {event}"], results[baseline])
    media = write_media(
        results[f"cogwam {event}"], out, video=cfg.video, timelines=True, max_steps=cfg.max_steps
    )
    plots = _plots(results, configs, out)
    summary = {
        "config": cfg.__dict__,
        "data": data,
        "runs": {name: pcfg.out for name, pcfg in configs.items()},
        "metrics": {name: r["metrics"] for name, r in results.items()},
        "event_minus_baseline_sr": diff["overall"],
        "media": [str(p) for p in media] + [str(p) for p in plots],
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
        f"CogWAM `{event}` minus the no-state baseline, SR: {d['mean']:+.1f} points "
        f"[{d['lo']:+.1f}, {d['hi']:+.1f}] (paired bootstrap 95%, n={d['n']}).",
        "",
    ]
    write_text_atomic(out / "compare.md", "\n".join(text))
    print("\n".join(text))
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
