"""Masked softmax attention shared by the planner and the world-action MoT.

One function for both, two implementations of the same maths:

- ``"sdpa"`` (default): :func:`torch.nn.functional.scaled_dot_product_attention` with a boolean mask (on
  the CPU the fused flash-attention kernel; ``cogwam-rl bench train`` measures what it saves);
- ``"explicit"``: ``softmax(q k^T / sqrt(hd)) v`` written out, the reference the tests compare against.

Both guarantee what the callers rely on: a disallowed key gets exactly zero weight, and a query row with
no allowed key at all (a padding row) gets a zero output, not NaN. They agree to float rounding (about
1e-6), not bit for bit, so a run trained with one does not replay step for step with the other.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager

import torch
import torch.nn.functional as F
from torch import Tensor

IMPLS = ("sdpa", "explicit")
_impl = "sdpa"


def attention_impl() -> str:
    """The implementation :func:`masked_attention` uses now."""
    return _impl


@contextmanager
def use_attention(impl: str) -> Iterator[None]:
    """Runs the block with ``impl`` (one of :data:`IMPLS`) as the attention implementation.

    Raises:
        ValueError: an unknown implementation.
    """
    global _impl
    if impl not in IMPLS:
        raise ValueError(f"unknown attention implementation {impl!r}; valid: {', '.join(IMPLS)}")
    before, _impl = _impl, impl
    try:
        yield
    finally:
        _impl = before


def masked_attention(q: Tensor, k: Tensor, v: Tensor, allowed: Tensor, dropout_p: float = 0.0) -> Tensor:
    """``softmax(q k^T / sqrt(hd)) v`` over the allowed keys only.

    Args:
        q: ``[B, heads, Nq, hd]``; k, v: ``[B, heads, Nk, hd]``.
        allowed: bool, broadcastable to ``[B, heads, Nq, Nk]`` (e.g. ``[B, 1, Nq, Nk]``); True = the query row
            may attend to the key.
        dropout_p: attention-weight dropout (pass 0 at evaluation).

    Returns:
        ``[B, heads, Nq, hd]``; rows with no allowed key are zeros.
    """
    has_key = allowed.any(dim=-1, keepdim=True)
    open_rows = allowed | ~has_key  # a row without keys attends everywhere (finite, no NaN), then is zeroed
    if _impl == "sdpa":
        out = F.scaled_dot_product_attention(q, k, v, attn_mask=open_rows, dropout_p=dropout_p)
    else:
        scores = (q @ k.transpose(-2, -1)) * (1.0 / math.sqrt(q.shape[-1]))
        weights = torch.softmax(scores.masked_fill(~open_rows, float("-inf")), dim=-1)
        out = F.dropout(weights, p=dropout_p) @ v if dropout_p > 0 else weights @ v
    return out * has_key
