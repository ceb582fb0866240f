"""``cogwam-rl finetune algo=ppo_gate``: PPO on the KEEP/UPDATE gate (fixed cost or budgeted)."""

from .config import PPOGateAlgo, PPOGateConfig
from .train import (
    TRAINED,
    LagrangeCost,
    batch_stats,
    fill_next_features,
    finetune,
    freeze_all_but_gate,
    kl_to_reference,
    make_gate_actor,
    make_value_head,
    temper_decision_head,
)

__all__ = [
    "TRAINED",
    "LagrangeCost",
    "PPOGateAlgo",
    "PPOGateConfig",
    "batch_stats",
    "fill_next_features",
    "finetune",
    "freeze_all_but_gate",
    "kl_to_reference",
    "make_gate_actor",
    "make_value_head",
    "temper_decision_head",
]
