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
=================  ===========================================================================

Every gate but ``never`` forces an UPDATE on the first decision of an episode (``t < offset``: there is
no previous state to keep).
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import torch


@dataclass
class GateInput:
    """What a gate may look at for a ``[B]`` batch of decision points.

    Attributes:
        n_decisions: decisions already taken in the episode ``[B]`` (0 = first).
        logits: the decision head's KEEP/UPDATE logits ``[B, 2]``.
        stage_changed: the env's true stage changed during the last tick ``[B]`` (oracles only).
    """

    n_decisions: torch.Tensor
    logits: torch.Tensor
    stage_changed: torch.Tensor | None = None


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


GATE_NAMES = ("sync", "async:<n>", "event[:<p>]", "oracle", "oracle_state", "never")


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
    except ValueError as err:
        raise ValueError(f"bad gate spec {spec!r}: {err}") from None
    raise ValueError(f"unknown gate spec {spec!r}; valid: {', '.join(GATE_NAMES)}")
