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


class SemanticStatePrimer(TensorDictPrimer):
    """A :class:`~torchrl.envs.TensorDictPrimer` whose partial resets keep the env's observations.

    TorchRL 0.14's primer, with a callable default and ``single_default_value=True``, answers a partial
    reset (``"_reset"`` True for some envs only, as a ``Collector`` does when one env of a batch is done)
    with a tensordict of the primed keys alone, so the reset envs' observations are lost. This one writes
    the reset values into the reset rows with ``torch.where`` and keeps everything else.
    """

    def _reset_func(self, tensordict, tensordict_reset: TensorDictBase) -> TensorDictBase:
        if tensordict is None:
            return super()._reset_func(tensordict, tensordict_reset)
        reset = tensordict.get(self.reset_key, None)
        if reset is None or reset.all() or not reset.any():
            return super()._reset_func(tensordict, tensordict_reset)
        rows = reset.reshape(tensordict_reset.batch_size)
        fresh = self.default_value(reset=None)  # full-batch reset values
        for key in self.primers.keys(True, True):
            value = fresh.get(key)
            prev = tensordict.get(key, None)
            prev = tensordict_reset.get(key, None) if prev is None else prev
            prev = torch.zeros_like(value) if prev is None else prev
            mask = rows.reshape(*rows.shape, *([1] * (value.ndim - rows.ndim)))
            tensordict_reset.set(key, torch.where(mask, value, prev))
        return tensordict_reset


def make_tensordict_primer(tokenizer: Tokenizer, batch_shape: tuple[int, ...] = ()) -> TensorDictPrimer:
    """The primer that registers, resets and carries the semantic state (append it to the env).

    Args:
        tokenizer: encodes the reset texts (``"None."``, ``"<start>"``).
        batch_shape: the env's batch shape (``()`` for one env, ``(n,)`` for a batched env).
    """
    return SemanticStatePrimer(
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


def subtask_matches(
    subtask: torch.Tensor, subtask_len: torch.Tensor, true_subtask: torch.Tensor, true_len: torch.Tensor
) -> torch.Tensor:
    """``[*B]`` bool: the carried subtask (ids ``[*B, Ls]``, length) is the true one, token for token."""
    return (subtask == true_subtask).all(-1) & (subtask_len == true_len)


def state_unchanged(td: TensorDictBase) -> torch.Tensor:
    """``[*B]`` bool: the state the policy wrote to ``("next", "semantic", ...)`` equals the carried root
    state, token for token (on KEEP it always does; on UPDATE it means the planner wrote it back as it
    was). Where the policy wrote no state at all (every row kept), the env carries the root one: all True."""
    present = set(td.keys(True))
    missing = [k for k in keys.SEM_STATE_KEYS if k not in present]
    if missing:
        raise KeyError(f"state_unchanged needs the carried semantic state; missing {missing}")
    same = torch.ones(td.batch_size, dtype=torch.bool, device=td.device)
    for key in keys.SEM_STATE_KEYS:
        if ("next", *key) not in present:
            continue
        eq = td.get(key) == td.get(("next", *key))
        same &= eq.reshape(*td.batch_size, -1).all(-1) if eq.dim() > td.batch_dims else eq
    return same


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


def apply_generations(
    tokenizer: Tokenizer,
    rows: torch.Tensor,
    gen_ids: torch.Tensor,
    gen_lens: torch.Tensor,
    state: tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor],
) -> tuple[tuple[torch.Tensor, ...], torch.Tensor, torch.Tensor, torch.Tensor]:
    """Turns generated ``Memory Add: ... Current Subtask: ...`` outputs into new semantic states.

    ``S_t = (m_{t-} + increment, subtask)`` for each generating row (paper Sec. 3.2). An unparsable output,
    or an item or subtask the vocabulary or the padded length cannot hold, keeps ``S_{t-}`` and counts a
    parse failure; a memory too long for ``MEMORY_LEN`` drops its oldest items and counts them. Used by the
    policy at inference and by scheduled sampling at training, so both see the same states.

    Args:
        tokenizer: the planner's vocabulary.
        rows: ``[R]`` int64 indices of the rows that generated.
        gen_ids / gen_lens: ``[R, L]`` generated ids (padded with ``<pad>``) and ``[R]`` decoded token
            counts (reported as ``n_tokens``), in ``rows`` order.
        state: ``(memory [B, Lm], memory_len [B], subtask [B, Ls], subtask_len [B])`` = ``S_{t-}``.

    Returns:
        ``((memory, memory_len, subtask, subtask_len), n_tokens [B], n_truncated [B], n_parse_fail [B])``;
        new tensors (CPU), the input is not modified; rows not in ``rows`` keep ``S_{t-}``.
    """
    from .labels import memory_text, parse_generation, parse_memory_text

    memory, memory_len, subtask, subtask_len = (x.detach().clone().cpu() for x in state)
    b = memory.shape[0]
    n_tokens = torch.zeros(b, dtype=torch.int64)
    n_trunc = torch.zeros(b, dtype=torch.int64)
    n_fail = torch.zeros(b, dtype=torch.int64)
    gen_ids, gen_lens = gen_ids.cpu(), gen_lens.cpu()
    for j, row in enumerate(rows.tolist()):
        n_tokens[row] = gen_lens[j]
        parsed = parse_generation(tokenizer.decode(gen_ids[j].tolist()))  # pads are skipped
        if parsed is None:
            n_fail[row] = 1
            continue
        increment, new_subtask = parsed
        try:
            prev = parse_memory_text(tokenizer.decode(memory[row, : memory_len[row]].tolist()))
            items, dropped = prev + increment, 0
            while len(tokenizer.encode(memory_text(items))) > keys.MEMORY_LEN and items:
                items, dropped = items[1:], dropped + 1  # drop the oldest item
            m_ids, m_len = tokenizer.encode_padded(memory_text(items), keys.MEMORY_LEN)
            s_ids, s_len = tokenizer.encode_padded(new_subtask, keys.SUBTASK_LEN)
        except ValueError:
            n_fail[row] = 1
            continue
        memory[row], memory_len[row] = torch.as_tensor(m_ids), m_len
        subtask[row], subtask_len[row] = torch.as_tensor(s_ids), s_len
        n_trunc[row] = dropped
    return (memory, memory_len, subtask, subtask_len), n_tokens, n_trunc, n_fail
