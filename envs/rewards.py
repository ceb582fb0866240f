"""The fine-tuning reward: stage progress minus the gate's costs (:class:`StageProgressReward`), and the
per-tick predicates the costs and the evaluation share (:func:`stale_steps`, :func:`noop_steps`,
:func:`oracle_errors`).

The transform goes on the outer env (:func:`cogwam_rl.envs.torchrl_env.make_torchrl_env` puts it there):
it reads the policy's root ``("gate", "decision")`` and ``("semantic", ...)`` keys, which a transform
inside ``ParallelEnv`` workers would not see.
"""

from __future__ import annotations

from typing import NamedTuple

import torch
from tensordict import TensorDictBase
from torchrl.envs import Transform

from cogwam_rl import keys
from cogwam_rl.semantic_state import state_unchanged, subtask_matches


class StageProgressReward(Transform):
    """Replaces the base reward by stage progress over the tick, minus a cost per regeneration.

    ``reward = newly completed stages + 1 on success [+ dense_scale x in-stage shaping]
    - regen_cost x UPDATE - stale_cost x stale - noop_cost x no-op - needless_cost x needless
    - late_cost x late``.
    Stage progress is read from ``("stage", "done")`` at the root (previous tick) and in ``next``; the
    decision from the policy's root ``("gate", "decision")``. *Stale*: the gate kept a carried subtask
    that is not the env's true subtask at this tick (the true stage advanced, the state did not). *No-op*:
    an UPDATE after the forced first one whose regenerated state (the policy's ``("next", "semantic",
    ...)``) equals the carried one, a regeneration that changed nothing (see :func:`noop_steps`).
    *Needless*: an UPDATE that no true transition asked for, the evaluation's ``needless_per_episode``.
    *Late*: a KEEP while a true stage change has not yet been answered by an UPDATE, one per tick of the
    evaluation's transition delay (both :func:`oracle_errors`: the two ways a gate departs from the
    ``oracle`` gate's decisions). Stale, needless and late read the sim's true stages, privileged
    information that the simulator gives fine-tuning and that inference never sees. Apply it on the outer
    env: inside ``ParallelEnv`` workers the policy's root keys are not visible. ``regen_cost`` may be
    changed between steps (a Lagrange multiplier does).

    The needless and late costs need the true stage count at each env's last UPDATE; the transform keeps
    it (``stage_at_update``, one entry per env) and each episode's forced first UPDATE sets it afresh.
    ``needless_total`` and ``late_total`` count the ticks it has charged, for logs.
    """

    def __init__(
        self,
        regen_cost: float = 0.0,
        dense_scale: float = 0.0,
        stale_cost: float = 0.0,
        noop_cost: float = 0.0,
        needless_cost: float = 0.0,
        late_cost: float = 0.0,
    ) -> None:
        super().__init__(in_keys=[keys.STAGE_DONE, keys.STAGE_SUCCESS], out_keys=[keys.REWARD])
        self.regen_cost, self.dense_scale = float(regen_cost), float(dense_scale)
        self.stale_cost, self.noop_cost = float(stale_cost), float(noop_cost)
        self.needless_cost, self.late_cost = float(needless_cost), float(late_cost)
        self.stage_at_update: torch.Tensor | None = None
        self.needless_total = self.late_total = 0

    def _step(self, tensordict: TensorDictBase, next_tensordict: TensorDictBase) -> TensorDictBase:
        prev_done = tensordict.get(keys.STAGE_DONE)
        done = next_tensordict.get(keys.STAGE_DONE)
        newly = (done.sum(-1) - prev_done.sum(-1)).clamp_min(0).float()
        success = next_tensordict.get(keys.STAGE_SUCCESS) & ~tensordict.get(keys.STAGE_SUCCESS)
        reward = newly + success.float()
        if self.dense_scale:
            reward = reward + self.dense_scale * next_tensordict.get(keys.STAGE_SHAPING)
        if self.regen_cost:
            decision = tensordict.get(keys.GATE_DECISION, None)
            if decision is None:
                raise KeyError(f"regen_cost={self.regen_cost} needs the policy's {keys.GATE_DECISION}")
            reward = reward - self.regen_cost * decision.float()
        if self.stale_cost:
            reward = reward - self.stale_cost * stale_steps(tensordict).float()
        if self.noop_cost:
            reward = reward - self.noop_cost * noop_steps(tensordict).float()
        if self.needless_cost or self.late_cost:
            errors = oracle_errors(tensordict, self.stage_at_update)
            self.stage_at_update = errors.stage_at_update
            self.needless_total += int(errors.needless.sum()) if self.needless_cost else 0
            self.late_total += int(errors.late.sum()) if self.late_cost else 0
            reward = reward - self.needless_cost * errors.needless.float()
            reward = reward - self.late_cost * errors.late.float()
        next_tensordict.set(keys.REWARD, reward.unsqueeze(-1))
        return next_tensordict

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return tensordict_reset


def stale_steps(td: TensorDictBase) -> torch.Tensor:
    """``[*B]`` bool: the decision was KEEP while the carried subtask (root ``("semantic", ...)``) differs
    from the env's true subtask at the tick (token ids and lengths)."""
    decision = td.get(keys.GATE_DECISION, None)
    if decision is None:
        raise KeyError(f"stale_cost needs the policy's {keys.GATE_DECISION}")
    same = subtask_matches(
        td.get(keys.SEM_SUBTASK),
        td.get(keys.SEM_SUBTASK_LEN),
        td.get(keys.TRUE_SUBTASK),
        td.get(keys.TRUE_SUBTASK_LEN),
    )
    return (decision == keys.KEEP) & ~same


def noop_steps(td: TensorDictBase) -> torch.Tensor:
    """``[*B]`` bool: a no-op UPDATE. The decision was UPDATE, it was not the forced first one (root
    ``("semantic", "n_decisions")`` > 0), and the state the policy wrote to ``("next", "semantic", ...)``
    equals the carried root state token for token. The evaluation's ``noop_updates`` records these
    ticks."""
    decision = td.get(keys.GATE_DECISION, None)
    if decision is None:
        raise KeyError(f"noop_cost needs the policy's {keys.GATE_DECISION}")
    return (decision == keys.UPDATE) & (td.get(keys.N_DECISIONS) > 0) & state_unchanged(td)


class OracleErrors(NamedTuple):
    """What :func:`oracle_errors` returns: ``[*B]`` bool flags of one tick, and the carried stage counts."""

    needless: torch.Tensor
    """an UPDATE that no true stage change asked for"""
    late: torch.Tensor
    """a KEEP while a true stage change waits for its UPDATE"""
    needed: torch.Tensor
    """the ``oracle`` gate's decision: the forced first UPDATE, or the true stage count differs from the
    one at the last UPDATE (true where the count at the last UPDATE is unknown)"""
    known: torch.Tensor
    """the stage count at the env's last UPDATE was known before this tick"""
    stage_at_update: torch.Tensor
    """each env's true stage count at its last UPDATE, this tick's included"""


def oracle_errors(td: TensorDictBase, stage_at_update: torch.Tensor | None) -> OracleErrors:
    """Where a tick's decisions depart from the ``oracle`` gate's, which UPDATEs exactly when the true
    stage count (root ``("stage", "done")``) has changed since the last UPDATE.

    An UPDATE is needed when it is the forced first one (root ``("semantic", "n_decisions")`` == 0) or the
    first since the true stage count changed, as in the evaluation's
    :func:`cogwam_rl.algos.eval.metrics.needless_updates`; any other UPDATE is *needless*. A later KEEP
    while the count differs from the one at the last UPDATE is *late*: one per tick of the evaluation's
    transition delay. ``stage_at_update`` holds each env's true stage count at its last UPDATE (None, or
    another shape: unknown, so that nothing is charged before the env's first UPDATE).
    """
    decision = td.get(keys.GATE_DECISION, None)
    if decision is None:
        raise KeyError(f"needless_cost / late_cost need the policy's {keys.GATE_DECISION}")
    stage = td.get(keys.STAGE_DONE).sum(-1)
    if stage_at_update is None or stage_at_update.shape != stage.shape:
        stage_at_update = torch.full_like(stage, -1)
    update, later = decision == keys.UPDATE, td.get(keys.N_DECISIONS) > 0
    known = stage_at_update >= 0
    moved = stage != stage_at_update
    return OracleErrors(
        needless=update & later & ~moved,
        late=~update & later & known & moved,
        needed=~later | moved,
        known=known,
        stage_at_update=torch.where(update, stage, stage_at_update),
    )
