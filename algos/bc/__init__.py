"""Imitation pretraining of the CogWAM policy (paper Sec. 3.5, App. B-C)."""

from .objective import ObjectiveConfig, physical_losses, semantic_losses, total_loss

__all__ = ["ObjectiveConfig", "physical_losses", "semantic_losses", "total_loss"]
