"""Closed-loop evaluation of CogWAM policies (``cogwam-rl evaluate``): rollouts per task, variant and
evaluation seed, cached episode records, the paper's metrics (SR, SSR, Score, regenerations, tokens,
latency, transition delay, semantic accuracy), paired bootstrap comparisons, tables, videos and timelines."""

from .cache import EpisodeCache, policy_fingerprint
from .evaluation import EvalConfig, evaluate, evaluate_policy, write_media
from .metrics import (
    compare,
    group_metrics,
    needless_update_ticks,
    needless_updates,
    paired_difference,
    summarize,
    transition_delays,
)
from .report import compare_table, format_table, write_outputs
from .rollout import run_episodes

__all__ = [
    "EpisodeCache",
    "EvalConfig",
    "compare",
    "compare_table",
    "evaluate",
    "evaluate_policy",
    "format_table",
    "group_metrics",
    "needless_update_ticks",
    "needless_updates",
    "paired_difference",
    "policy_fingerprint",
    "run_episodes",
    "summarize",
    "transition_delays",
    "write_media",
    "write_outputs",
]
