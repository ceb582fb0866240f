"""Scripted experts, one per task (``make_expert(env)`` picks the env's)."""

from __future__ import annotations

from .base import Expert, make_expert_for
from .drawer import DrawerExpert
from .fill_box import FillBoxExpert
from .handover import HandoverExpert
from .sequence_press import SequencePressExpert
from .stack import StackExpert

EXPERTS: dict[str, type[Expert]] = {
    "sequence_press": SequencePressExpert,
    "handover": HandoverExpert,
    "stack": StackExpert,
    "fill_box": FillBoxExpert,
    "drawer": DrawerExpert,
}


def make_expert(env, *, noise_std: float = 0.0, seed: int | None = None, rest_jitter: float = 0.0) -> Expert:
    """The scripted expert for ``env``'s task, with ``reset()`` and ``act(obs, info) -> action``.

    Args:
        env: an env from :func:`cogwam_rl.envs.make` (wrappers are looked through).
        noise_std: Gaussian action noise std (DART-style), in normalised action units.
        seed: seed of the noise and rest-pose generators.
        rest_jitter: idle arms rest at a random offset from home, redrawn every stage (metres; see
            :class:`Expert`).
    """
    return make_expert_for(env, EXPERTS, noise_std=noise_std, seed=seed, rest_jitter=rest_jitter)


__all__ = ["EXPERTS", "Expert", "make_expert"]
