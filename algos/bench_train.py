"""``cogwam-rl bench train``: throughput of the pretraining step, and what the fused attention saves.

The real step (:func:`cogwam_rl.algos.bc.train.train_step`: batches, scheduled sampling, the joint loss, a
clipped AdamW update) on generated demonstrations, for each attention implementation
(:mod:`cogwam_rl.attention`) and scheduled-sampling share ``rho``. The implementations take turns block
by block in one process, each on its own model and optimiser (same seed), so that the drift of a shared
machine cancels out of the ratio; every figure is the median over blocks.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import asdict, dataclass, field

import torch

from cogwam_rl.atomic import write_json_atomic
from cogwam_rl.attention import IMPLS, use_attention
from cogwam_rl.config import compose
from cogwam_rl.dataset import BatchSpec
from cogwam_rl.device import resolve_device
from cogwam_rl.envs.bench import machine_info

from .bc.config import PretrainConfig
from .bc.train import build_model, load_data, make_optimizer, train_step


@dataclass
class BenchTrainConfig:
    """Attributes:
    model: model preset.
    tasks: tasks of the data (empty = all five).
    data: dataset folders (empty = ``demo_episodes`` per task generated once, as ``pretrain`` does).
    demo_episodes: demonstrations per task when generating.
    batch_size: physical batch (the results runs: 64).
    rhos: scheduled-sampling shares measured (0 = the first 60% of a run; 0.5 = its last step).
    impls: attention implementations compared (the first is the reference of the speed-up).
    blocks / steps_per_block: timed blocks per implementation and rho, and steps in each.
    warmup: untimed steps per implementation before the first block.
    threads: torch threads (the results runs: 1, one run per core).
    device: where the models train (``cpu``, ``cuda``, ``cuda:<i>``, ``mps``); every step ends in a host
        read of its losses, so the wall-clock timing covers the device's work.
    seed: model, optimiser and batch seed.
    out: JSON file ('' = do not write).
    """

    model: str = "tiny"
    tasks: list[str] = field(default_factory=list)
    data: list[str] = field(default_factory=list)
    demo_episodes: int = 10
    batch_size: int = 64
    rhos: list[float] = field(default_factory=lambda: [0.0, 0.5])
    impls: list[str] = field(default_factory=lambda: ["explicit", "sdpa"])
    blocks: int = 8
    steps_per_block: int = 5
    warmup: int = 3
    threads: int = 1
    device: str = "cpu"
    seed: int = 0
    out: str = "results/bench_train.json"


def _check(cfg: BenchTrainConfig) -> None:
    bad = [i for i in cfg.impls if i not in IMPLS]
    if bad or not cfg.impls:
        raise ValueError(f"impls must be a non-empty list from {', '.join(IMPLS)}; got {cfg.impls}")
    if min(cfg.blocks, cfg.steps_per_block) < 1 or cfg.warmup < 0:
        raise ValueError("blocks and steps_per_block must be >= 1 and warmup >= 0")
    if any(not 0.0 <= r <= 1.0 for r in cfg.rhos) or not cfg.rhos:
        raise ValueError(f"rhos must be a non-empty list of shares in [0, 1]; got {cfg.rhos}")
    resolve_device(cfg.device)


def bench_train(cfg: BenchTrainConfig, progress: bool = True) -> dict:
    """Measures steps per second per (rho, implementation); returns (and writes) the result."""
    _check(cfg)
    if cfg.threads:
        torch.set_num_threads(cfg.threads)
    overrides = [f"model={cfg.model}", f"batch_size={cfg.batch_size}", f"demo_episodes={cfg.demo_episodes}"]
    overrides += [f"tasks=[{','.join(cfg.tasks)}]", f"data=[{','.join(cfg.data)}]", "steps=1000000"]
    pcfg = compose("pretrain", overrides, PretrainConfig)
    train_ds, _, folders = load_data(pcfg, progress)
    device = resolve_device(cfg.device)
    machine = machine_info()
    if device.type == "cuda":
        machine["gpu"] = torch.cuda.get_device_name(device)
    result = {"config": asdict(cfg), "machine": machine, "data": [str(f) for f in folders]}
    result["frames"], result["rho"] = len(train_ds), {}
    for rho in cfg.rhos:
        pcfg.rho = [[0.0, rho], [1.0, rho]]  # constant share for the whole measurement
        runs = {}
        for impl in cfg.impls:
            torch.manual_seed(cfg.seed)
            model = build_model(pcfg, train_ds).to(device)
            model.train()
            spec = BatchSpec(
                horizon=model.cfg.horizon,
                future_stride=pcfg.future_stride,
                semantic_counts=tuple(pcfg.semantic_counts),
            )
            opt = make_optimizer(model, pcfg)
            runs[impl] = {
                "model": model,
                "opt": opt,
                "spec": spec,
                "g": torch.Generator().manual_seed(cfg.seed),
                "step": 0,
            }
            result["parameters"] = model.num_parameters()["trainable"]
        for impl in cfg.impls:
            _block(runs[impl], impl, cfg.warmup, train_ds, pcfg)
        times = {impl: [] for impl in cfg.impls}
        for b in range(cfg.blocks):
            order = cfg.impls if b % 2 == 0 else cfg.impls[::-1]  # alternate who goes first
            for impl in order:
                times[impl].append(_block(runs[impl], impl, cfg.steps_per_block, train_ds, pcfg))
            if progress:
                print(f"bench train: rho {rho}, block {b + 1}/{cfg.blocks}", flush=True)
        ref = cfg.impls[0]
        row = {}
        for impl in cfg.impls:
            med = statistics.median(times[impl])
            row[impl] = {
                "ms_per_step": 1e3 * med,
                "steps_per_s": 1.0 / med,
                "block_ms": [1e3 * t for t in times[impl]],
            }
            ratios = [a / t for a, t in zip(times[ref], times[impl], strict=True)]  # paired by block
            row[impl]["speedup_vs_" + ref] = statistics.median(ratios)
        result["rho"][str(rho)] = row
    if cfg.out:
        write_json_atomic(cfg.out, result)
    return result


def _block(run: dict, impl: str, n: int, data, pcfg: PretrainConfig) -> float:
    """Seconds per step of ``n`` training steps of ``run`` with attention ``impl``."""
    with use_attention(impl):
        start = time.perf_counter()
        for _ in range(n):
            train_step(run["model"], run["opt"], data, run["spec"], pcfg, run["step"], run["g"])
            run["step"] += 1
        return (time.perf_counter() - start) / max(1, n)


def format_table(result: dict) -> str:
    c, m = result["config"], result["machine"]
    impls, ref = c["impls"], c["impls"][0]
    lines = [
        f"Machine: {m['processor']}, {m['cpus']} CPUs, {c['threads']} torch thread(s)"
        + (f", {m['gpu']}" if "gpu" in m else "")
        + f"; `{c['model']}` "
        f"({result['parameters']:,} parameters), batch {c['batch_size']}, {result['frames']} frames; "
        f"median of {c['blocks']} blocks of {c['steps_per_block']} steps",
        "",
        "| rho | "
        + " | ".join(f"{i} ms / step" for i in impls)
        + " | "
        + " | ".join(f"{i} speed-up" for i in impls[1:])
        + " |",
        "|---|" + "---|" * (2 * len(impls) - 1),
    ]
    for rho, row in result["rho"].items():
        ms = " | ".join(f"{row[i]['ms_per_step']:.1f}" for i in impls)
        up = " | ".join(f"{row[i]['speedup_vs_' + ref]:.2f}x" for i in impls[1:])
        lines.append(f"| {rho} | {ms} | {up} |")
    return "\n".join(lines)
