"""The ``cogwam-rl`` command line: subcommands with Hydra-style ``key=value`` overrides.

Each subcommand composes ``configs/<name>.yaml`` into its dataclass (typos fail with the list of valid
keys) and calls the Python function that does the work, so every run can also be scripted. This is the
one core-level module that imports ``cogwam_rl.envs`` and ``cogwam_rl.algos``.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from .config import ConfigError, compose, to_yaml


@dataclass(frozen=True)
class Command:
    config: str
    help: str
    run: Callable[[list[str], bool], None]


def _envs(overrides: list[str], _: bool) -> None:
    from cogwam_rl.envs.catalog import EnvsConfig, describe_tasks

    print(describe_tasks(compose("envs", overrides, EnvsConfig)), end="")


def _gallery(overrides: list[str], _: bool) -> None:
    from cogwam_rl.envs.gallery import GalleryConfig, render_gallery

    cfg = compose("gallery", overrides, GalleryConfig)
    for path in render_gallery(cfg):
        print(path)


def _bench_env(overrides: list[str], _: bool) -> None:
    from cogwam_rl.envs.bench import BenchEnvConfig, bench_env, format_table

    cfg = compose("bench_env", overrides, BenchEnvConfig)
    result = bench_env(cfg)
    print(format_table(result))
    if cfg.out:
        print(f"\nwritten: {cfg.out}")


def _bench_policy(overrides: list[str], _: bool) -> None:
    from cogwam_rl.algos.bench_policy import BenchPolicyConfig, bench_policy, format_table

    cfg = compose("bench_policy", overrides, BenchPolicyConfig)
    print(format_table(bench_policy(cfg)))
    if cfg.out:
        print(f"\nwritten: {cfg.out}")


def _bench_train(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.bench_train import BenchTrainConfig, bench_train, format_table

    cfg = compose("bench_train", overrides, BenchTrainConfig)
    print(format_table(bench_train(cfg, progress=progress)))
    if cfg.out:
        print(f"\nwritten: {cfg.out}")


def _teacher(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.teacher import TeacherConfig, train_teacher

    cfg = compose("teacher", overrides, TeacherConfig)
    summary = train_teacher(cfg, progress=progress)
    print(
        f"teacher: {summary['frames']} frames, reconstruction loss {summary['first_loss']:.4f} -> "
        f"{summary['last_loss']:.4f}; written: {cfg.out}"
    )


def _experts(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.envs.expert_eval import ExpertCheckConfig, check_experts, format_table

    cfg = compose("experts", overrides, ExpertCheckConfig)
    summary = check_experts(cfg, progress=progress)
    print(format_table(summary))
    for key, entry in summary["tasks"].items():
        steps = ", ".join(f"{s:g}" for s in entry["stage_steps"])
        print(f"{key}: median control steps per stage (expert): {steps}")
    if cfg.out:
        print(f"\nwritten: {cfg.out}")


def _demos(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.envs.demos import DemosConfig, format_summary, make_demos

    cfg = compose("demos", overrides, DemosConfig)
    meta = make_demos(cfg, progress=progress)
    print(format_summary(meta))
    print(f"\nwritten: {cfg.out}")


def _pretrain(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.bc import PretrainConfig, train

    train(compose("pretrain", overrides, PretrainConfig), progress=progress)


def _validate(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.bc.validate_checkpoint import ValidateConfig, format_validation, validate_checkpoint

    cfg = compose("validate", overrides, ValidateConfig)
    print(format_validation(validate_checkpoint(cfg, progress=progress)))
    if cfg.out:
        print(f"\nwritten: {cfg.out} (validation.json, validation.md)")


def _evaluate(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.eval import EvalConfig, evaluate, format_table

    result = evaluate(compose("evaluate", overrides, EvalConfig), progress=progress)
    print(format_table(result))
    timing, media = result["timing"], ", media" if result["media"] else ""
    print(f"\n{timing['episodes_run']} episodes run, {timing['episodes_cached']} cached ({result['cache']})")
    print(f"written: {result['out']} (metrics.json, episodes.csv, metrics.md{media})")


def _graft(overrides: list[str], _: bool) -> None:
    from .graft import GraftConfig, run_graft

    run_graft(compose("graft", overrides, GraftConfig))


def _compare(overrides: list[str], _: bool) -> None:
    from cogwam_rl.algos.eval.compare_runs import CompareConfig, compare_evaluations

    cfg = compose("compare", overrides, CompareConfig)
    table, _ = compare_evaluations(cfg)
    print(table)
    if cfg.out:
        print(f"\nwritten: {cfg.out}")


def finetune_schema(overrides: list[str]):
    """``(schema, run)`` of the ``algo=`` a finetune command line chooses (default ``ppo_gate``)."""
    from .config import ConfigError, config_dir

    algo = next((o.split("=", 1)[1] for o in overrides if o.startswith("algo=")), "ppo_gate")
    if algo == "ppo_gate":
        from cogwam_rl.algos.ppo_gate import PPOGateConfig, finetune

        return PPOGateConfig, finetune
    if algo == "sb3":
        from cogwam_rl.algos.sb3_gate import SB3GateConfig, finetune

        return SB3GateConfig, finetune
    if algo == "exposure":
        from cogwam_rl.algos.exposure import ExposureConfig, finetune

        return ExposureConfig, finetune
    known = sorted(p.stem for p in (config_dir() / "algo").glob("*.yaml"))
    raise ConfigError(f"unknown algo {algo!r}; known: {', '.join(known)}")


def _finetune(overrides: list[str], progress: bool) -> None:
    schema, run = finetune_schema(overrides)
    run(compose("finetune", overrides, schema), progress=progress)


def _compare_gates(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.compare_gates import CompareGatesConfig, compare_gates

    result = compare_gates(compose("compare_gates", overrides, CompareGatesConfig), progress=progress)
    print((Path(result["out"]) / "compare.md").read_text())


def _quickstart(overrides: list[str], progress: bool) -> None:
    from cogwam_rl.algos.quickstart import QuickstartConfig, run

    run(compose("quickstart", overrides, QuickstartConfig), progress=progress)


COMMANDS: dict[str, Command] = {
    "envs": Command("envs", "list the tasks with their stage checklists", _envs),
    "gallery": Command("gallery", "render every task's cameras to PNG", _gallery),
    "bench env": Command("bench_env", "physics / env / pixel / expert throughput per task", _bench_env),
    "bench policy": Command(
        "bench_policy", "per-gate decide / generate / act cost of the policy", _bench_policy
    ),
    "bench train": Command(
        "bench_train", "pretraining-step throughput per attention implementation", _bench_train
    ),
    "teacher": Command("teacher", "pretrain the frozen pixel teacher on rendered frames", _teacher),
    "experts": Command("experts", "expert success from reset and perturbed states; random policy", _experts),
    "demos": Command("demos", "scripted-expert demonstrations with semantic labels (TED layout)", _demos),
    "pretrain": Command(
        "pretrain", "imitation pretraining of the CogWAM policy on demonstrations", _pretrain
    ),
    "finetune": Command(
        "finetune", "closed-loop fine-tuning: algo=ppo_gate (gate PPO, budgeted) | sb3 | exposure", _finetune
    ),
    "validate": Command(
        "validate", "a checkpoint's validation metrics per task and split (train vs held-out)", _validate
    ),
    "evaluate": Command("evaluate", "closed-loop evaluation of a checkpoint (SR, delay, ...)", _evaluate),
    "compare": Command("compare", "paired comparison of evaluations over the same seeds", _compare),
    "graft": Command(
        "graft", "one checkpoint from two: a run's semantic path on another run's action stream", _graft
    ),
    "compare-gates": Command(
        "compare_gates", "gate policies side by side: deployment cost, success, frontier plot", _compare_gates
    ),
    "quickstart": Command("quickstart", "the main job (make quickstart)", _quickstart),
}


def _schema_help(config: str) -> str:
    """The composed defaults of a command, for ``--help``."""
    try:
        from .config import config_dir

        return (config_dir() / f"{config}.yaml").read_text()
    except OSError:
        return ""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cogwam-rl",
        description="Closed-loop fine-tuning of CogWAM semantic-state policies on dual-arm MuJoCo tasks.",
        epilog="Overrides are Hydra-style key=value pairs, e.g.  cogwam-rl gallery size=128 tasks=[handover]",
    )
    parser.add_argument("--no-progress", action="store_true", help="hide progress bars")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    bench = None
    for name, cmd in COMMANDS.items():
        words = name.split()
        if len(words) == 2:
            if bench is None:
                bench_parser = sub.add_parser(
                    words[0], help="benchmarks (bench env, bench policy, bench train)"
                )
                bench = bench_parser.add_subparsers(dest="target", metavar="TARGET")
            p = bench.add_parser(
                words[1],
                help=cmd.help,
                epilog=_schema_help(cmd.config),
                formatter_class=argparse.RawDescriptionHelpFormatter,
            )
        else:
            p = sub.add_parser(
                name,
                help=cmd.help,
                epilog=_schema_help(cmd.config),
                formatter_class=argparse.RawDescriptionHelpFormatter,
            )
        p.add_argument("overrides", nargs="*", metavar="key=value")
        p.add_argument("--print-config", action="store_true", help="print the composed config and exit")
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    name = args.command if args.command != "bench" else f"bench {args.target}"
    if name not in COMMANDS:
        parser.parse_args([args.command, "--help"])
        return 2
    cmd = COMMANDS[name]
    try:
        if args.print_config:
            finetune = cmd.config == "finetune"
            schema = finetune_schema(args.overrides)[0] if finetune else _schemas()[cmd.config]
            print(to_yaml(compose(cmd.config, args.overrides, schema)), end="")
            return 0
        start = time.perf_counter()
        cmd.run(args.overrides, not args.no_progress)
        print(f"[cogwam-rl {name}] done in {time.perf_counter() - start:.1f} s", file=sys.stderr)
    except ConfigError as err:
        print(f"cogwam-rl {name}: config error: {err}", file=sys.stderr)
        return 2
    except (ValueError, FileNotFoundError) as err:  # bad values, missing checkpoints or datasets
        print(f"cogwam-rl {name}: error: {err}", file=sys.stderr)
        return 2
    return 0


def _schemas() -> dict[str, type]:
    from cogwam_rl.algos.bc import PretrainConfig
    from cogwam_rl.algos.bc.validate_checkpoint import ValidateConfig
    from cogwam_rl.algos.bench_policy import BenchPolicyConfig
    from cogwam_rl.algos.bench_train import BenchTrainConfig
    from cogwam_rl.algos.compare_gates import CompareGatesConfig
    from cogwam_rl.algos.eval import EvalConfig
    from cogwam_rl.algos.eval.compare_runs import CompareConfig
    from cogwam_rl.algos.quickstart import QuickstartConfig
    from cogwam_rl.algos.teacher import TeacherConfig
    from cogwam_rl.envs.bench import BenchEnvConfig
    from cogwam_rl.envs.catalog import EnvsConfig
    from cogwam_rl.envs.demos import DemosConfig
    from cogwam_rl.envs.expert_eval import ExpertCheckConfig
    from cogwam_rl.envs.gallery import GalleryConfig

    from .graft import GraftConfig

    return {
        "envs": EnvsConfig,
        "gallery": GalleryConfig,
        "bench_env": BenchEnvConfig,
        "experts": ExpertCheckConfig,
        "quickstart": QuickstartConfig,
        "demos": DemosConfig,
        "bench_policy": BenchPolicyConfig,
        "bench_train": BenchTrainConfig,
        "teacher": TeacherConfig,
        "pretrain": PretrainConfig,
        "compare": CompareConfig,
        "graft": GraftConfig,
        "evaluate": EvalConfig,
        "validate": ValidateConfig,
        "compare_gates": CompareGatesConfig,
        "finetune": finetune_schema([])[0],
    }


if __name__ == "__main__":
    sys.exit(main())
