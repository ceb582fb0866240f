"""Imitation pretraining of the CogWAM policy (paper Sec. 3.5, App. B-C): ``train(cfg)`` is
``cogwam-rl pretrain``."""

from .config import OptimConfig, PretrainConfig
from .objective import ObjectiveConfig, physical_losses, semantic_losses, total_loss
from .schedule import lr_factor, rho_at
from .train import train
from .validate import ValidationConfig, validate

__all__ = [
    "ObjectiveConfig",
    "OptimConfig",
    "PretrainConfig",
    "ValidationConfig",
    "lr_factor",
    "physical_losses",
    "rho_at",
    "semantic_losses",
    "total_loss",
    "train",
    "validate",
]
