"""``cogwam-rl finetune algo=exposure``: DAgger over the Semantic State (on-policy exposure correction)."""

from .config import ExposureAlgo, ExposureConfig
from .samples import MixedReplay, StageLabels, offline_samples, onpolicy_samples, training_views
from .schedules import beta_at, rho_for
from .train import collection_stats, demo_tasks, finetune, offline_demos

__all__ = [
    "ExposureAlgo",
    "ExposureConfig",
    "MixedReplay",
    "StageLabels",
    "beta_at",
    "collection_stats",
    "demo_tasks",
    "finetune",
    "offline_demos",
    "offline_samples",
    "onpolicy_samples",
    "rho_for",
    "training_views",
]
