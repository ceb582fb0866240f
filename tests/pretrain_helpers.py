"""Shared by the pretraining tests: a `tiny` run of a few steps with small validation budgets."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from cogwam_rl.algos.bc import PretrainConfig
from cogwam_rl.policy import load_model_config


def tiny_pretrain_config(folder: Path, out: Path, **kw) -> PretrainConfig:
    """8 steps of batch 8 of `tiny` on the dataset ``folder`` into ``out``; ``kw`` overrides any field."""
    base = PretrainConfig(
        name="t",
        data=[str(folder)],
        model=load_model_config("tiny"),
        steps=8,
        batch_size=8,
        log_every=2,
        checkpoint_every=4,
        out=str(out),
        threads=1,
        logger="csv",
    )
    base.val.every = 4
    base.val.frames = 8
    base.val.decision_points = 16
    base.val.generations = 2
    base.val.batch_size = 8
    return replace(base, **kw)
