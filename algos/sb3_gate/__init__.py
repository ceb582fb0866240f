"""``cogwam-rl finetune algo=sb3``: a KEEP/UPDATE gate trained by Stable-Baselines3 on ``GateEnv``."""

from .train import SB3GateAlgo, SB3GateConfig, export_gate, finetune

__all__ = ["SB3GateAlgo", "SB3GateConfig", "export_gate", "finetune"]
