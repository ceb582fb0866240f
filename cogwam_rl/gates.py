"""KEEP/UPDATE gate policies, parsed from a string spec (``gate=async:3``; paper Sec. 4, Tab.
"Deployment cost").

=================  ===========================================================================
spec               UPDATE when
=================  ===========================================================================
``sync``           every replanning step (the paper's synchronous baseline)
``async:<n>``      every ``n``-th replanning step of the episode (the paper's 1 Hz asynchronous
                   setting is ``async:3`` at 25 Hz control with a 10-step replanning interval)
``event[:<p>]``    the decision head's P(UPDATE) >= ``p`` (default: the model's threshold); a
                   fine-tuned checkpoint's own head is what this uses when that checkpoint is loaded
``oracle``         the env's true stage changed since the last step (the content is still generated
                   by the model)
``oracle_state``   same timing as ``oracle``, but the env's true state is written (upper bound of
                   perfect semantics; no generation)
``never``          never, not even the first decision: the reset state stays
``sb3:<path>``     an exported gate network (``cogwam-rl finetune algo=sb3``) on the decision
                   features says UPDATE (argmax of its logits / Q-values); ``<path>``: its folder
=================  ===========================================================================

Learned gates in code: :class:`ActorGate` wraps a TorchRL actor over ``("gate", "features")`` (the
``ProbabilisticActor`` of ``ppo_gate``) and records the log-probability of the decision taken.

Every gate but ``never`` forces an UPDATE on the first decision of an episode (``t < offset``: there is
no previous state to keep).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import torch
from tensordict import TensorDict

from . import keys


@dataclass
class GateInput:
    """What a gate may look at for a ``[B]`` batch of decision points.

    Attributes:
        n_decisions: decisions already taken in the episode ``[B]`` (0 = first).
        logits: the decision head's KEEP/UPDATE logits ``[B, 2]``.
        stage_changed: the env's true stage changed during the last tick ``[B]`` (oracles only).
        features: the decision slot's features ``[B, d_model]`` (learned gates).
    """

    n_decisions: torch.Tensor
    logits: torch.Tensor
    stage_changed: torch.Tensor | None = None
    features: torch.Tensor | None = None


class Gate(abc.ABC):
    """A gate maps a :class:`GateInput` to UPDATE decisions ``[B]`` (bool)."""

    spec: str = ""
    writes_truth = False  # oracle_state: the new state is the env's truth, not a generation
    forces_first = True

    def __call__(self, inp: GateInput) -> torch.Tensor:
        update = self.decide(inp).bool()
        if self.forces_first:
            update = update | (inp.n_decisions == 0)
        return update

    @abc.abstractmethod
    def decide(self, inp: GateInput) -> torch.Tensor:
        """UPDATE decisions before the forced first UPDATE."""

    def step(self, inp: GateInput) -> tuple[torch.Tensor, dict]:
        """``(decisions [B] bool, extra output keys)``: what the policy calls (extras: e.g. log-probs)."""
        return self(inp), {}

    @property
    def cache_key(self) -> str:
        """What evaluation caches key on: the spec, plus the weights' hash for learned gates."""
        return self.spec

    def __repr__(self) -> str:
        return f"Gate({self.spec!r})"


class SyncGate(Gate):
    spec = "sync"

    def decide(self, inp: GateInput) -> torch.Tensor:
        return torch.ones_like(inp.n_decisions, dtype=torch.bool)


class AsyncGate(Gate):
    def __init__(self, every: int) -> None:
        if every < 1:
            raise ValueError(f"async:<n> needs n >= 1, got {every}")
        self.every = every
        self.spec = f"async:{every}"

    def decide(self, inp: GateInput) -> torch.Tensor:
        return inp.n_decisions % self.every == 0


class EventGate(Gate):
    """The decision head: UPDATE when P(UPDATE) >= threshold (paper Sec. 3.3, event-triggered)."""

    def __init__(self, threshold: float | None = None) -> None:
        if threshold is not None and not 0.0 < threshold < 1.0:
            raise ValueError(f"event:<p> needs 0 < p < 1, got {threshold}")
        self.threshold = threshold
        self.default_threshold = 0.5  # the policy sets its model's ``decision_threshold`` here
        self.spec = "event" if threshold is None else f"event:{threshold:g}"

    def decide(self, inp: GateInput) -> torch.Tensor:
        p = self.threshold if self.threshold is not None else self.default_threshold
        return torch.softmax(inp.logits.float(), dim=-1)[..., 1] >= p


class OracleGate(Gate):
    spec = "oracle"

    def decide(self, inp: GateInput) -> torch.Tensor:
        if inp.stage_changed is None:
            raise ValueError(f"the {self.spec} gate needs the env's ('stage', 'changed') key")
        return inp.stage_changed.bool()


class OracleStateGate(OracleGate):
    spec = "oracle_state"
    writes_truth = True


class NeverGate(Gate):
    spec = "never"
    forces_first = False

    def decide(self, inp: GateInput) -> torch.Tensor:
        return torch.zeros_like(inp.n_decisions, dtype=torch.bool)


class ActorGate(Gate):
    """Decisions from a TorchRL actor reading ``("gate", "features")``.

    The actor writes ``("gate", "logits")`` and ``("gate", "decision")`` (e.g. a ``ProbabilisticActor``
    with a categorical over KEEP/UPDATE: sampled under ``ExplorationType.RANDOM``, the mode otherwise).
    :meth:`step` returns the logits and the log-probability of the decision actually taken (a forced first
    UPDATE included), so a PPO loss that re-runs the actor on the stored features recovers it exactly.
    """

    def __init__(self, actor, spec: str = "actor") -> None:
        self.actor, self.spec = actor, spec

    def step(self, inp: GateInput) -> tuple[torch.Tensor, dict]:
        if inp.features is None:
            raise ValueError(f"the {self.spec} gate needs the decision features")
        td = TensorDict({keys.GATE_FEATURES: inp.features}, batch_size=[inp.features.shape[0]])
        td = self.actor(td)
        logits = td.get(keys.GATE_LOGITS).float()
        update = td.get(keys.GATE_DECISION).reshape(-1).bool()
        if self.forces_first:
            update = update | (inp.n_decisions.reshape(-1) == 0)
        log_prob = torch.log_softmax(logits, dim=-1).gather(-1, update.long().unsqueeze(-1)).squeeze(-1)
        return update, {keys.GATE_LOGITS: logits.detach(), keys.GATE_LOG_PROB: log_prob.detach()}

    def decide(self, inp: GateInput) -> torch.Tensor:
        return self.step(inp)[0]


class NetGate(Gate):
    """UPDATE where an exported gate network's output on the features is larger for UPDATE (argmax of
    logits or Q-values; ``sb3:<path>``). The network is a :class:`~cogwam_rl.gate_net.GateNet`."""

    def __init__(self, path: str) -> None:
        from .gate_net import load_gate_net

        self.net, self.meta = load_gate_net(path)
        self.spec = f"sb3:{path}"

    @property
    def cache_key(self) -> str:
        return f"sb3:{self.meta['sha256']}"

    def decide(self, inp: GateInput) -> torch.Tensor:
        if inp.features is None:
            raise ValueError(f"the {self.spec} gate needs the decision features")
        with torch.no_grad():
            out = self.net(inp.features.float())
        return out.argmax(-1) == 1


GATE_NAMES = ("sync", "async:<n>", "event[:<p>]", "oracle", "oracle_state", "never", "sb3:<path>")


def parse_gate(spec: str | Gate) -> Gate:
    """A gate from its spec string (see the module table); a :class:`Gate` passes through."""
    if isinstance(spec, Gate):
        return spec
    name, _, arg = str(spec).strip().partition(":")
    try:
        if name == "sync" and not arg:
            return SyncGate()
        if name == "async" and arg:
            return AsyncGate(int(arg))
        if name == "event":
            return EventGate(float(arg) if arg else None)
        if name == "oracle" and not arg:
            return OracleGate()
        if name == "oracle_state" and not arg:
            return OracleStateGate()
        if name == "never" and not arg:
            return NeverGate()
        if name == "sb3" and arg:
            return NetGate(arg)
    except ValueError as err:
        raise ValueError(f"bad gate spec {spec!r}: {err}") from None
    raise ValueError(f"unknown gate spec {spec!r}; valid: {', '.join(GATE_NAMES)}")
