"""The spec bundle a policy is built from and a checkpoint stores: the state layout, action and chunk
shapes, cameras and tokenizer identity. ``make_policy`` reads it from an env; a checkpoint restores it,
so a policy can be rebuilt without an env. Core code never imports ``cogwam_rl.envs``: the env side
fills this bundle (``cogwam_rl.envs.policy_spec``)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field


@dataclass(frozen=True)
class StateLayoutSpec:
    """The flat state vector: ``n_arms`` blocks of ``proprio_per_arm``, then ``n_slots`` x ``slot_dim``.

    Inside a slot: type one-hot (``n_types``), colour one-hot (``n_colors``), position (3), quaternion (4),
    visibility (1), slot mask (1, the last entry).
    """

    n_arms: int = 2
    proprio_per_arm: int = 14
    n_slots: int = 12
    slot_dim: int = 23
    n_types: int = 8
    n_colors: int = 6

    @property
    def state_dim(self) -> int:
        return self.n_arms * self.proprio_per_arm + self.n_slots * self.slot_dim

    @property
    def n_entities(self) -> int:
        """Entity tokens of a state: one per arm and one per object slot."""
        return self.n_arms + self.n_slots


@dataclass(frozen=True)
class PolicySpec:
    """Everything about the env a policy depends on."""

    state: StateLayoutSpec = field(default_factory=StateLayoutSpec)
    action_dim: int = 12
    horizon: int = 25
    replan_interval: int = 10
    cameras: tuple[str, ...] = ()
    image_size: int = 64
    vocab_size: int = 0
    vocab_hash: str = ""

    def to_dict(self) -> dict:
        d = asdict(self)
        d["cameras"] = list(self.cameras)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> PolicySpec:
        d = dict(d)
        d["state"] = StateLayoutSpec(**d["state"])
        d["cameras"] = tuple(d["cameras"])
        return cls(**d)
