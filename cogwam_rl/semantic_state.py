"""The Semantic State S = (memory of completed events, active subtask) as env-side tensordict entries.

The paper's Semantic State persists across action chunks and changes only on UPDATE (Sec. 3.2); the
official release keeps it on the client (env) side and serves a stateless policy. In TorchRL terms it is
a recurrent state: registered in the env specs by a :class:`~torchrl.envs.TensorDictPrimer`, set to
the reset value with every episode, copied from step to step by the primer (KEEP needs no write), and
overwritten only where the policy writes ``("next", "semantic", ...)`` (UPDATE). State travels as
fixed-shape int64 token ids, never as strings (strings through ``ParallelEnv`` pipes are slow).

Reset value: memory ``"None."``, subtask ``"<start>"`` (an explicit empty marker, never the first stage,
which would leak ground truth), counters 0.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import TensorDictPrimer

from . import keys
from .labels import MEMORY_NONE, SUBTASK_START
from .tokenizer import Tokenizer


def semantic_spec(shape: tuple[int, ...] = ()) -> Composite:
    """Specs of the carried semantic keys and counters (all int64)."""
    specs = {
        keys.SEM_MEMORY: Unbounded((*shape, keys.MEMORY_LEN), dtype=torch.int64),
        keys.SEM_SUBTASK: Unbounded((*shape, keys.SUBTASK_LEN), dtype=torch.int64),
        keys.SEM_MEMORY_LEN: Unbounded(shape, dtype=torch.int64),
        keys.SEM_SUBTASK_LEN: Unbounded(shape, dtype=torch.int64),
    }
    for key in keys.COUNTER_KEYS:
        specs[key] = Unbounded(shape, dtype=torch.int64)
    spec = Composite(shape=shape)
    for key, leaf in specs.items():
        spec[key] = leaf
    return spec


def reset_values(tokenizer: Tokenizer) -> dict[tuple[str, str], torch.Tensor]:
    """Per-env reset tensors (no batch dimension) of every semantic key."""
    memory, memory_len = tokenizer.encode_padded(MEMORY_NONE, keys.MEMORY_LEN)
    subtask, subtask_len = tokenizer.encode_padded(SUBTASK_START, keys.SUBTASK_LEN)
    out = {
        keys.SEM_MEMORY: torch.as_tensor(memory, dtype=torch.int64),
        keys.SEM_SUBTASK: torch.as_tensor(subtask, dtype=torch.int64),
        keys.SEM_MEMORY_LEN: torch.tensor(memory_len, dtype=torch.int64),
        keys.SEM_SUBTASK_LEN: torch.tensor(subtask_len, dtype=torch.int64),
    }
    for key in keys.COUNTER_KEYS:
        out[key] = torch.tensor(0, dtype=torch.int64)
    return out


class _ResetValue:
    """``default_value`` of the primer: the reset tensordict for the envs being reset.

    A picklable callable (``ParallelEnv`` workers and collectors may copy the transform).
    """

    def __init__(self, tokenizer: Tokenizer, batch_shape: tuple[int, ...] = ()) -> None:
        self.values = reset_values(tokenizer)
        self.batch_shape = tuple(batch_shape)

    def __call__(self, reset: torch.Tensor | None = None) -> TensorDictBase:
        shape = self.batch_shape if reset is None or reset.all() else (int(reset.sum()),)
        td = TensorDict({}, batch_size=shape)
        for key, value in self.values.items():
            td.set(key, value.expand(torch.Size([*shape, *value.shape])).clone())
        return td


def make_tensordict_primer(tokenizer: Tokenizer, batch_shape: tuple[int, ...] = ()) -> TensorDictPrimer:
    """The primer that registers, resets and carries the semantic state (append it to the env).

    Args:
        tokenizer: encodes the reset texts (``"None."``, ``"<start>"``).
        batch_shape: the env's batch shape (``()`` for one env, ``(n,)`` for a batched env).
    """
    return TensorDictPrimer(
        semantic_spec(tuple(batch_shape)),
        default_value=_ResetValue(tokenizer, batch_shape),
        single_default_value=True,
        expand_specs=False,
    )


def write_update(
    td: TensorDictBase,
    update: torch.Tensor,
    memory: torch.Tensor,
    memory_len: torch.Tensor,
    subtask: torch.Tensor,
    subtask_len: torch.Tensor,
) -> TensorDictBase:
    """Writes ``("next", "semantic", ...)`` where ``update`` is True and the carried value elsewhere.

    Args:
        td: the step's input tensordict (root holds the carried state).
        update: ``[*B]`` bool, True for envs that regenerated their state.
        memory, subtask: ``[*B, Lm]`` / ``[*B, Ls]`` int64 new token ids.
        memory_len, subtask_len: ``[*B]`` int64 new lengths.
    """
    new = {
        keys.SEM_MEMORY: memory,
        keys.SEM_SUBTASK: subtask,
        keys.SEM_MEMORY_LEN: memory_len,
        keys.SEM_SUBTASK_LEN: subtask_len,
    }
    for key, value in new.items():
        old = td.get(key)
        mask = update.reshape(*update.shape, *([1] * (old.ndim - update.ndim)))
        td.set(("next", *key), torch.where(mask, value.to(old.dtype), old))
    return td


def decode_state(td: TensorDictBase, tokenizer: Tokenizer) -> list[tuple[str, str]]:
    """``(memory text, subtask text)`` per env of a ``[*B]`` tensordict's root semantic state."""
    flat = td.reshape(-1) if td.batch_dims else td.unsqueeze(0)
    out = []
    for i in range(flat.shape[0]):
        m_len, s_len = int(flat[keys.SEM_MEMORY_LEN][i]), int(flat[keys.SEM_SUBTASK_LEN][i])
        out.append(
            (
                tokenizer.decode(flat[keys.SEM_MEMORY][i, :m_len].tolist()),
                tokenizer.decode(flat[keys.SEM_SUBTASK][i, :s_len].tolist()),
            )
        )
    return out
