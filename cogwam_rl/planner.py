"""The planner: the VLM's role in CogWAM, one causal transformer with a KV cache (paper Sec. 3.2-3.3, App. A).

One sequence per row, built in stages that each extend the KV cache of the previous one:

* context (:meth:`Planner.encode_context`): ``[visual Z_t | instruction l]``;
* semantic (:meth:`Planner.extend`): ``[... | memory m | subtask s]``, the Semantic State S;
* decision (:meth:`Planner.decide`): ``[... | decision slot]`` -> KEEP/UPDATE logits (Sec. 3.2, one forward);
* generation (:meth:`Planner.generate`): ``[... | decision slot | <bos> | y_1 ...]``, Delta m and s on UPDATE;
* queries (:meth:`Planner.queries`): ``[... semantic | WORLD queries | ACTION queries]`` -> H^w, H^a
  (Sec. 3.3; WORLD before ACTION in the causal order, so H^w never sees the ACTION queries, Sec. 5.1.1).

Attention (paper App. A.1, Fig. "attention masks" (a)): visual tokens attend bidirectionally to all visual
tokens and to nothing else; every later token attends causally to all earlier tokens, visual ones included.
Padding (id == ``pad_id``, at or beyond the row's length, or ``False`` in ``visual_mask``) is never a key.
Position indices count only the real tokens of a row, so a row's outputs do not depend on the batch padding.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import Tensor, nn
from torch.nn import functional as F

from .attention import masked_attention
from .model_config import ModelConfig

KEEP, UPDATE = 0, 1
"""Class indices of the decision logits (as :data:`cogwam_rl.labels.KEEP` / ``UPDATE``)."""
SEG_VISUAL, SEG_INSTR, SEG_MEMORY, SEG_SUBTASK, SEG_DECISION, SEG_WORLD, SEG_ACTION, SEG_GENERATED = range(8)
"""Segment types, each with a learned embedding added to its tokens."""
N_SEGMENTS = 8


@dataclass(frozen=True, eq=False)
class PlannerCache:
    """Keys/values of a sequence prefix, per layer. Immutable: every planner call returns a new cache.

    Attributes:
        keys: per layer, ``[B, n_heads, T, head_dim]``.
        values: per layer, ``[B, n_heads, T, head_dim]``.
        key_mask: ``[B, T]`` bool, True where the cached token is real (may be attended to).
        next_pos: ``[B]`` int64, the position index of the row's next real token (= its real tokens so far).
        last_segment: segment type (``SEG_*``) of the last appended segment.
    """

    keys: tuple[Tensor, ...]
    values: tuple[Tensor, ...]
    key_mask: Tensor
    next_pos: Tensor
    last_segment: int

    @property
    def batch_size(self) -> int:
        """B."""
        return self.key_mask.shape[0]

    def select(self, rows: Tensor) -> PlannerCache:
        """A new cache of the rows ``rows`` (bool ``[B]`` or an index tensor ``[B']``), in index order."""
        idx = rows.nonzero().squeeze(-1) if rows.dtype == torch.bool else rows.long()
        idx = idx.to(self.key_mask.device)
        return PlannerCache(
            keys=tuple(k.index_select(0, idx) for k in self.keys),
            values=tuple(v.index_select(0, idx) for v in self.values),
            key_mask=self.key_mask.index_select(0, idx),
            next_pos=self.next_pos.index_select(0, idx),
            last_segment=self.last_segment,
        )


class Block(nn.Module):
    """Pre-LN transformer block (``x + attn(ln(x))``, ``x + mlp(ln(x))``) whose attention takes a boolean mask
    and the cached keys/values of earlier tokens."""

    def __init__(self, d_model: int, n_heads: int, ffn_mult: int, dropout: float = 0.0) -> None:
        super().__init__()
        if d_model % n_heads:
            raise ValueError(f"d_model {d_model} is not a multiple of n_heads {n_heads}")
        self.n_heads, self.head_dim = n_heads, d_model // n_heads
        self.ln1, self.ln2 = nn.LayerNorm(d_model), nn.LayerNorm(d_model)
        self.qkv, self.proj = nn.Linear(d_model, 3 * d_model), nn.Linear(d_model, d_model)
        self.mlp = nn.Sequential(
            nn.Linear(d_model, ffn_mult * d_model), nn.GELU(), nn.Linear(ffn_mult * d_model, d_model)
        )
        self.dropout = nn.Dropout(dropout)

    def forward(
        self, x: Tensor, mask: Tensor, past_k: Tensor | None = None, past_v: Tensor | None = None
    ) -> tuple[Tensor, Tensor, Tensor]:
        """Runs the new tokens ``x`` attending to ``[past | x]``.

        Args:
            x: ``[B, L, d_model]`` new tokens.
            mask: ``[B, L, T0 + L]`` bool, True where query ``i`` may attend to key ``j``.
            past_k / past_v: ``[B, heads, T0, head_dim]`` or None (T0 = 0).

        Returns:
            ``(out [B, L, d_model], keys [B, heads, T0 + L, head_dim], values [same])``.
        """
        b, n, d = x.shape
        qkv = self.qkv(self.ln1(x)).view(b, n, 3, self.n_heads, self.head_dim)
        q, k, v = qkv.permute(2, 0, 3, 1, 4)
        if past_k is not None:
            k, v = torch.cat([past_k, k], dim=2), torch.cat([past_v, v], dim=2)
        # Masked keys get exactly zero weight; a query with no allowed key at all (a padding query) gets
        # a zero output instead of NaN.
        p = self.dropout.p if self.training else 0.0
        att = masked_attention(q, k, v, mask.unsqueeze(1), dropout_p=p)  # [B, heads, L, head_dim]
        x = x + self.dropout(self.proj(att.transpose(1, 2).reshape(b, n, d)))
        return x + self.dropout(self.mlp(self.ln2(x))), k, v


class DecisionHead(nn.Module):
    """KEEP/UPDATE head on the decision slot's features (paper Sec. 3.2); usable on stored features alone.

    Args:
        d_model: feature width.
    """

    def __init__(self, d_model: int) -> None:
        super().__init__()
        self.norm = nn.LayerNorm(d_model)
        self.linear = nn.Linear(d_model, 2)

    def forward(self, features: Tensor) -> Tensor:
        """Features ``[*, d_model]`` -> logits ``[*, 2]`` (index 0 = KEEP, 1 = UPDATE)."""
        return self.linear(self.norm(features))


class Planner(nn.Module):
    """Causal transformer planner with a KV cache, decision slot, generation head and WORLD/ACTION queries.

    Args:
        cfg: model sizes (``d_model``, ``n_layers``, ``n_heads``, ``ffn_mult``, ``n_world_queries``,
            ``horizon``, ``max_new_tokens``, ``shared_query``, ``dropout``).
        vocab_size: tokenizer size.
        pad_id / bos_id / eos_id: special token ids (as :class:`cogwam_rl.tokenizer.Tokenizer`).
        max_len: size of the learned position table (real tokens per row).
    """

    def __init__(
        self,
        cfg: ModelConfig,
        vocab_size: int,
        *,
        pad_id: int = 0,
        bos_id: int = 1,
        eos_id: int = 2,
        max_len: int = 512,
    ) -> None:
        super().__init__()
        self.cfg, self.vocab_size, self.max_len = cfg, vocab_size, max_len
        self.pad_id, self.bos_id, self.eos_id = pad_id, bos_id, eos_id
        d = cfg.d_model
        self.tok_emb = nn.Embedding(vocab_size, d)
        self.pos_emb = nn.Embedding(max_len, d)
        self.seg_emb = nn.Embedding(N_SEGMENTS, d)
        self.decision_slot = nn.Parameter(torch.empty(1, d))
        # Sec. 3.3: learned WORLD (n_world_queries) and ACTION (horizon) queries; the shared-query ablation
        # (Sec. 4) uses one set of `horizon` queries for both outputs.
        if cfg.shared_query:
            self.shared_queries = nn.Parameter(torch.empty(cfg.horizon, d))
            self.world_queries = self.action_queries = None
        else:
            self.shared_queries = None
            self.world_queries = nn.Parameter(torch.empty(cfg.n_world_queries, d))
            self.action_queries = nn.Parameter(torch.empty(cfg.horizon, d))
        self.emb_dropout = nn.Dropout(cfg.dropout)
        self.blocks = nn.ModuleList(
            Block(d, cfg.n_heads, cfg.ffn_mult, cfg.dropout) for _ in range(cfg.n_layers)
        )
        self.ln_f = nn.LayerNorm(d)
        self.lm_head = nn.Linear(d, vocab_size, bias=False)
        self.decision_head = DecisionHead(d)
        self.reset_parameters()

    def reset_parameters(self) -> None:
        """GPT-style init: N(0, 0.02) weights, embeddings and learned tokens; zero biases; unit norms."""
        for module in self.modules():
            if isinstance(module, nn.Linear | nn.Embedding):
                nn.init.normal_(module.weight, std=0.02)
                if getattr(module, "bias", None) is not None:
                    nn.init.zeros_(module.bias)
            elif isinstance(module, nn.LayerNorm):
                nn.init.ones_(module.weight)
                nn.init.zeros_(module.bias)
        for p in (self.decision_slot, self.world_queries, self.action_queries, self.shared_queries):
            if p is not None:
                nn.init.normal_(p, std=0.02)

    def num_parameters(self) -> int:
        """Number of parameters."""
        return sum(p.numel() for p in self.parameters())

    # -- core --------------------------------------------------------------------------------------
    def _run(
        self, x: Tensor, valid: Tensor, segments: Tensor, cache: PlannerCache | None
    ) -> tuple[Tensor, PlannerCache]:
        """Runs new tokens on top of ``cache`` (or of nothing): their hidden states and a new cache.

        Args:
            x: ``[B, L, d_model]`` token contents (embedded ids, visual features or learned tokens).
            valid: ``[B, L]`` bool, the real tokens.
            segments: ``[L]`` int64 segment type per column.
            cache: the prefix, or None.

        Returns:
            ``(hidden [B, L, d_model]`` before the final LayerNorm, ``cache`` of ``[prefix | new]``).
        """
        b, n, _ = x.shape
        dev = x.device
        is_vis = segments == SEG_VISUAL
        if cache is not None and bool(is_vis.any()):
            raise ValueError("visual tokens must open the sequence (encode_context)")
        start = torch.zeros(b, dtype=torch.long, device=dev) if cache is None else cache.next_pos
        steps = valid.long()
        pos = start[:, None] + torch.cumsum(steps, dim=1) - steps  # position of each real token
        if bool(valid.any()) and int(pos[valid].max()) >= self.max_len:
            raise ValueError(f"sequence longer than max_len={self.max_len} real tokens")
        pos = pos.clamp(max=self.max_len - 1)
        h = self.emb_dropout(x + self.pos_emb(pos) + self.seg_emb(segments)[None])
        # App. A.1, Fig. "attention masks" (a): visual<->visual bidirectional (nothing else), causal after.
        causal = torch.ones(n, n, dtype=torch.bool, device=dev).tril()
        new = torch.where(is_vis[:, None], is_vis[:, None] & is_vis[None, :], causal)
        mask = new[None] & valid[:, None, :]  # [B, L, L]
        if cache is not None:
            mask = torch.cat([cache.key_mask[:, None, :].expand(b, n, -1), mask], dim=2)
        no_past = [(None, None)] * len(self.blocks)
        past = no_past if cache is None else zip(cache.keys, cache.values, strict=True)
        kv = []
        for block, (past_k, past_v) in zip(self.blocks, past, strict=True):
            h, k, v = block(h, mask, past_k, past_v)
            kv.append((k, v))
        key_mask = valid if cache is None else torch.cat([cache.key_mask, valid], dim=1)
        keys, values = (tuple(t) for t in zip(*kv, strict=True))
        out = PlannerCache(keys, values, key_mask, start + steps.sum(1), int(segments[-1]))
        return h, out

    def lm_logits(self, hidden: Tensor) -> Tensor:
        """Next-token logits of block outputs: ``[*, d_model] -> [*, vocab]`` (final LayerNorm + head)."""
        return self.lm_head(self.ln_f(hidden))

    # -- sequence pieces: (contents [B, L, d_model], valid [B, L], segment type) -----------------------
    def _ids_piece(self, ids: Tensor, lengths: Tensor, segment: int) -> tuple[Tensor, Tensor, int]:
        ar = torch.arange(ids.shape[1], device=ids.device)
        valid = (ar[None, :] < lengths.to(ids.device)[:, None]) & (ids != self.pad_id)
        return self.tok_emb(ids), valid, segment

    def _learned_piece(self, tokens: Tensor, batch: int, segment: int) -> tuple[Tensor, Tensor, int]:
        valid = torch.ones(batch, tokens.shape[0], dtype=torch.bool, device=tokens.device)
        return tokens.unsqueeze(0).expand(batch, -1, -1), valid, segment

    def _context_pieces(
        self, visual: Tensor, visual_mask: Tensor | None, instr: Tensor, instr_len: Tensor
    ) -> list[tuple[Tensor, Tensor, int]]:
        if visual.shape[-1] != self.cfg.d_model:
            raise ValueError(f"visual tokens must have width d_model={self.cfg.d_model}, got {visual.shape}")
        if visual_mask is None:
            visual_mask = torch.ones(visual.shape[:2], dtype=torch.bool, device=visual.device)
        return [(visual, visual_mask.bool(), SEG_VISUAL), self._ids_piece(instr, instr_len, SEG_INSTR)]

    def _query_pieces(self, batch: int) -> list[tuple[Tensor, Tensor, int]]:
        # Sec. 3.3: WORLD queries before ACTION queries in the causal order (Sec. 5.1.1: no world-loss
        # gradient reaches the ACTION queries). The shared set takes the ACTION segment type.
        if self.shared_queries is not None:
            return [self._learned_piece(self.shared_queries, batch, SEG_ACTION)]
        return [
            self._learned_piece(self.world_queries, batch, SEG_WORLD),
            self._learned_piece(self.action_queries, batch, SEG_ACTION),
        ]

    def _run_pieces(
        self, pieces: list[tuple[Tensor, Tensor, int]], cache: PlannerCache | None
    ) -> tuple[Tensor, PlannerCache]:
        x = torch.cat([p[0] for p in pieces], dim=1)
        valid = torch.cat([p[1] for p in pieces], dim=1)
        segments = torch.cat([torch.full((p[0].shape[1],), p[2], dtype=torch.long) for p in pieces])
        return self._run(x, valid, segments.to(x.device), cache)

    # -- public API --------------------------------------------------------------------------------
    def encode_context(
        self, visual: Tensor, visual_mask: Tensor | None, instr: Tensor, instr_len: Tensor
    ) -> PlannerCache:
        """Runs ``[visual | instruction]`` and caches it.

        Args:
            visual: ``[B, Nz, d_model]`` visual tokens Z_t.
            visual_mask: ``[B, Nz]`` bool (True = real token) or None (all real).
            instr: ``[B, Li]`` int64 instruction ids, padded with ``pad_id``.
            instr_len: ``[B]`` instruction lengths.

        Returns:
            The context cache (T = Nz + Li).
        """
        return self._run_pieces(self._context_pieces(visual, visual_mask, instr, instr_len), None)[1]

    def extend(
        self, cache: PlannerCache, memory: Tensor, memory_len: Tensor, subtask: Tensor, subtask_len: Tensor
    ) -> PlannerCache:
        """Appends the Semantic State S = (memory, subtask) (Sec. 3.2), leaving ``cache`` as it was: the
        context cache can be extended again with S_t after an UPDATE (the shared prefix reuses the KV cache).

        Args:
            cache: a context cache (:meth:`encode_context`).
            memory: ``[B, Lm]`` memory ids; memory_len ``[B]``.
            subtask: ``[B, Ls]`` subtask ids; subtask_len ``[B]``.

        Returns:
            A new cache of ``[context | memory | subtask]``.
        """
        pieces = [
            self._ids_piece(memory, memory_len, SEG_MEMORY),
            self._ids_piece(subtask, subtask_len, SEG_SUBTASK),
        ]
        return self._run_pieces(pieces, cache)[1]

    def decide_step(self, cache: PlannerCache) -> tuple[Tensor, Tensor, PlannerCache]:
        """:meth:`decide`, also returning the cache with the decision slot appended (for generation/training).

        Args:
            cache: a semantic (or context) cache.

        Returns:
            ``(logits [B, 2], features [B, d_model], cache of [... | decision slot])``.
        """
        if cache.last_segment in (SEG_DECISION, SEG_GENERATED):
            raise ValueError("the cache already holds a decision slot; pass the semantic cache")
        slot = self._learned_piece(self.decision_slot, cache.batch_size, SEG_DECISION)
        h, slot_cache = self._run_pieces([slot], cache)
        features = h[:, 0]
        return self.decision_head(features), features, slot_cache

    def decide(self, cache: PlannerCache) -> tuple[Tensor, Tensor]:
        """KEEP/UPDATE decision in one forward of the decision slot on top of the cache (Sec. 3.2).

        Args:
            cache: a semantic cache (:meth:`extend`), holding S_{t-}.

        Returns:
            ``(logits [B, 2]`` (0 = KEEP, 1 = UPDATE), ``features [B, d_model]``): the slot's last-block
            output (before the final LayerNorm; :class:`DecisionHead` normalises it), storable for PPO.
        """
        logits, features, _ = self.decide_step(cache)
        return logits, features

    def _slot_cache(self, cache: PlannerCache) -> PlannerCache:
        if cache.last_segment == SEG_DECISION:
            return cache
        return self.decide_step(cache)[2]

    @torch.no_grad()
    def generate(
        self, cache: PlannerCache, *, max_new_tokens: int | None = None, rows: Tensor | None = None
    ) -> tuple[Tensor, Tensor]:
        """Greedy decoding of ``(Delta m_t, s_t)`` after the decision slot (Sec. 3.2), with the KV cache.

        The sequence continues ``[... | decision slot | <bos> | y_1 ...]``. ``cache`` may be the semantic
        cache (the decision slot is then recomputed here: one token, for the selected rows only) or the slot
        cache from :meth:`decide_step` (reused as is). ``pad_id``, ``bos_id`` are never generated; no grad.

        Args:
            cache: semantic cache or decision-slot cache, batch B.
            max_new_tokens: decoding budget per row, eos included (default ``cfg.max_new_tokens``).
            rows: bool ``[B]`` or index tensor ``[B']``: decode only these rows (the UPDATE rows).

        Returns:
            ``(ids [B', L]`` int64 without eos, padded with ``pad_id``, L = the longest; ``steps [B']`` int64,
            the decoded tokens per row including the eos step, i.e. the forward steps each row needed).
        """
        budget = self.cfg.max_new_tokens if max_new_tokens is None else int(max_new_tokens)
        if budget < 1:
            raise ValueError(f"max_new_tokens must be >= 1, got {budget}")
        if rows is not None:
            cache = cache.select(rows)
        dev, b = cache.key_mask.device, cache.batch_size
        out = torch.full((b, budget), self.pad_id, dtype=torch.long, device=dev)
        steps = torch.zeros(b, dtype=torch.long, device=dev)
        ended = torch.zeros(b, dtype=torch.bool, device=dev)
        if b == 0:
            return out[:, :0], steps
        cache = self._slot_cache(cache)
        token = torch.full((b, 1), self.bos_id, dtype=torch.long, device=dev)
        for step in range(budget):
            alive = ~ended  # finished rows feed an invalid pad token: they are never attended to again
            h, cache = self._run_pieces([self._ids_piece(token, alive.long(), SEG_GENERATED)], cache)
            logits = self.lm_logits(h[:, -1])
            logits[:, [self.pad_id, self.bos_id]] = float("-inf")
            nxt = logits.argmax(-1)
            steps += alive.long()
            keep = alive & (nxt != self.eos_id)
            out[keep, step] = nxt[keep]
            ended |= alive & ~keep
            if bool(ended.all()):
                break
            token = torch.where(ended, torch.full_like(nxt, self.pad_id), nxt)[:, None]
        lengths = (out != self.pad_id).sum(1)
        return out[:, : int(lengths.max())], steps

    def teacher_forced_logits(self, cache: PlannerCache, target: Tensor, target_len: Tensor) -> Tensor:
        """Next-token logits over ``[... | decision slot | <bos> target]`` for training generation (Sec. 3.5).

        Args:
            cache: semantic cache or decision-slot cache (:meth:`decide_step`), batch B.
            target: ``[B, Lg]`` target ids, padded with ``pad_id``; target_len ``[B]``.

        Returns:
            ``[B, Lg + 1, vocab]``: position j predicts target token j; position ``target_len`` predicts eos.
        """
        ids = torch.cat([torch.full_like(target[:, :1], self.bos_id), target], dim=1)
        piece = self._ids_piece(ids, target_len.to(ids.device) + 1, SEG_GENERATED)
        h, _ = self._run_pieces([piece], self._slot_cache(cache))
        return self.lm_logits(h)

    def queries(self, cache: PlannerCache) -> tuple[Tensor, Tensor]:
        """Appends ``[WORLD queries | ACTION queries]`` on the semantic cache; returns H^w, H^a (Sec. 3.3).

        Args:
            cache: a semantic cache (holding S_t), or a context cache (no-semantic ablation).

        Returns:
            ``(H^w [B, n_world_queries, d_model], H^a [B, horizon, d_model])`` after the final LayerNorm. With
            ``shared_query`` both are the same ``[B, horizon, d_model]`` tensor.
        """
        if cache.last_segment in (SEG_DECISION, SEG_GENERATED, SEG_WORLD, SEG_ACTION):
            raise ValueError("queries go on the semantic cache, not after a decision slot or queries")
        h, _ = self._run_pieces(self._query_pieces(cache.batch_size), cache)
        h = self.ln_f(h)
        if self.shared_queries is not None:
            return h, h
        n_w = self.cfg.n_world_queries
        return h[:, :n_w], h[:, n_w:]

    def full_forward(
        self,
        visual: Tensor,
        visual_mask: Tensor | None,
        instr: Tensor,
        instr_len: Tensor,
        semantic: tuple[Tensor, Tensor, Tensor, Tensor] | None = None,
        *,
        decision_slot: bool = False,
        generated: tuple[Tensor, Tensor] | None = None,
        queries: bool = False,
    ) -> tuple[Tensor, Tensor]:
        """``[visual | instr | memory | subtask]``, then ``[slot | generated]`` or ``[WORLD | ACTION]``, in
        one forward without a cache (the reference of the cached path, for tests).

        Args:
            visual, visual_mask, instr, instr_len: as :meth:`encode_context`.
            semantic: ``(memory, memory_len, subtask, subtask_len)`` as :meth:`extend`, or None.
            decision_slot: append the decision slot.
            generated: ``(ids [B, Lg], lengths [B])`` after the slot (``<bos>`` first, put by the caller).
            queries: append the WORLD and ACTION queries (not with a decision slot).

        Returns:
            ``(hidden [B, T, d_model]`` block outputs before the final LayerNorm, ``valid [B, T]`` bool).
        """
        if queries and (decision_slot or generated is not None):
            raise ValueError("queries follow the Semantic State directly, not a decision slot")
        b = visual.shape[0]
        pieces = self._context_pieces(visual, visual_mask, instr, instr_len)
        if semantic is not None:
            memory, memory_len, subtask, subtask_len = semantic
            pieces += [self._ids_piece(memory, memory_len, SEG_MEMORY)]
            pieces += [self._ids_piece(subtask, subtask_len, SEG_SUBTASK)]
        if decision_slot or generated is not None:
            pieces.append(self._learned_piece(self.decision_slot, b, SEG_DECISION))
        if generated is not None:
            pieces.append(self._ids_piece(*generated, SEG_GENERATED))
        if queries:
            pieces += self._query_pieces(b)
        h, cache = self._run_pieces(pieces, None)
        return h, cache.key_mask


def generation_loss(logits: Tensor, target: Tensor, target_len: Tensor, eos_id: int) -> Tensor:
    """Masked cross-entropy of :meth:`Planner.teacher_forced_logits` (L_gen, Sec. 3.5): labels are the
    targets at positions ``0 .. target_len - 1`` and ``eos_id`` at ``target_len``, later positions are
    ignored; the mean is over all labelled tokens of the batch.

    Args:
        logits: ``[B, Lg + 1, vocab]``; target: ``[B, Lg]`` ids; target_len: ``[B]``; eos_id: the eos id.

    Returns:
        Scalar loss.
    """
    b, n, vocab = logits.shape
    if n != target.shape[1] + 1:
        raise ValueError(f"logits must have Lg + 1 = {target.shape[1] + 1} positions, got {n}")
    lengths = target_len.to(target.device).long()
    labels = torch.cat([target.long(), target.new_zeros(b, 1).long()], dim=1)
    labels = labels.scatter(1, lengths[:, None], eos_id)
    mask = torch.arange(n, device=target.device)[None, :] <= lengths[:, None]
    ce = F.cross_entropy(logits.reshape(-1, vocab), labels.reshape(-1), reduction="none").view(b, n)
    return ce.masked_fill(~mask, 0.0).sum() / mask.sum().clamp(min=1)
