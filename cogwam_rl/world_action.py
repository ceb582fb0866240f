"""The world-action Mixture-of-Transformers (paper Sec. 3.4, App. A, Fig. "attention masks" (b)).

Three token groups share ONE multi-head self-attention per layer but keep their own parameters (the
Mixture-of-Transformers of Liang et al. 2024): per group and per layer a LayerNorm, Q/K/V/output
projections (``group width -> mot_heads * mot_head_dim -> group width``; the attention space is shared,
App. A: "head dimension 128 for both") and a feed-forward block.

* context: the current visual tokens Z_t (width ``d_model``), the shared visual anchor;
* world stream (width ``world_width``, narrower, App. A Tab. "Model architecture"):
  ``[H^w projected ; noisy future latents projected + t(tau_w)]``;
* action stream (width ``action_width``): ``[H^a projected ; noisy action chunk projected + t(tau_a) +
  learned chunk-step positions]``.

Attention mask (Sec. 3.4: "a structured attention mask prevents Action tokens from attending to
future-latent tokens"): context rows see context only; world rows see context + world rows; action rows
see context + action rows; the streams never see each other, so masked keys contribute exactly zero and
the action output does not depend on anything in the world stream. At inference the world stream is
removed (Sec. 3.4), i.e. ``world_cond=None`` leaves its tokens out of the sequence altogether.
"""

from __future__ import annotations

import math

import torch
from torch import Tensor, nn

from .attention import masked_attention
from .flow_matching import sinusoidal_embedding, timestep_embedding
from .model_config import ModelConfig

__all__ = ["WorldActionMoT"]

# App. A Tab. "Model architecture": feed-forward dim = 4 x hidden dim in both streams (2048/512, 4096/1024).
MOT_FFN_MULT = 4
CONTEXT, WORLD, ACTION = 0, 1, 2


class _GroupBlock(nn.Module):
    """One layer's parameters of one token group (pre-LN attention projections + feed-forward).

    ``kv_only`` keeps just the LayerNorm and K/V projections: used for the context group's last layer,
    where context rows are only read as keys/values (their queries and FFN output would be unused).
    """

    def __init__(self, width: int, heads: int, head_dim: int, dropout: float, kv_only: bool = False) -> None:
        super().__init__()
        inner = heads * head_dim
        self.heads, self.head_dim, self.kv_only = heads, head_dim, kv_only
        self.norm1 = nn.LayerNorm(width)
        self.k = nn.Linear(width, inner)
        self.v = nn.Linear(width, inner)
        if not kv_only:
            self.q = nn.Linear(width, inner)
            self.o = nn.Linear(inner, width)
            self.norm2 = nn.LayerNorm(width)
            self.ffn = nn.Sequential(
                nn.Linear(width, MOT_FFN_MULT * width), nn.GELU(), nn.Linear(MOT_FFN_MULT * width, width)
            )
            self.drop = nn.Dropout(dropout)

    def _heads(self, t: Tensor) -> Tensor:
        """``[B, N, heads * head_dim]`` -> ``[B, heads, N, head_dim]``."""
        return t.unflatten(-1, (self.heads, self.head_dim)).transpose(1, 2)

    def project(self, x: Tensor) -> tuple[Tensor | None, Tensor, Tensor]:
        """Queries (None if ``kv_only``), keys, values ``[B, heads, N, head_dim]`` of rows ``x [B, N, W]``."""
        h = self.norm1(x)
        q = None if self.kv_only else self._heads(self.q(h))
        return q, self._heads(self.k(h)), self._heads(self.v(h))

    def finish(self, x: Tensor, attn: Tensor) -> Tensor:
        """Updated rows ``[B, N, W]``: attention ``attn [B, heads, N, head_dim]`` and FFN residuals."""
        x = x + self.drop(self.o(attn.transpose(1, 2).flatten(2)))
        return x + self.drop(self.ffn(self.norm2(x)))


class _Stream(nn.Module):
    """A generative stream: input embedding of ``[cond ; noisy tokens]``, per-layer blocks, output head."""

    def __init__(
        self, cfg: ModelConfig, width: int, token_dim: int, out_dim: int, n_positions: int | None
    ) -> None:
        super().__init__()
        self.width = width
        self.cond_proj = nn.Linear(cfg.d_model, width)
        self.token_proj = nn.Linear(token_dim, width)
        self.time_mlp = nn.Sequential(nn.Linear(width, width), nn.SiLU(), nn.Linear(width, width))
        # Learned positions over a fixed-length token set (the H chunk steps); None: fixed sinusoids
        # over however many tokens come (the future latents, Nf arbitrary), so rows stay distinguishable.
        self.pos = nn.Parameter(torch.zeros(n_positions, width)) if n_positions is not None else None
        self.blocks = nn.ModuleList(
            _GroupBlock(width, cfg.mot_heads, cfg.mot_head_dim, cfg.dropout) for _ in range(cfg.mot_layers)
        )
        self.final_norm = nn.LayerNorm(width)
        self.head = nn.Linear(width, out_dim)

    def embed(self, cond: Tensor, tokens: Tensor, tau: Tensor) -> Tensor:
        """Rows ``[B, Nc + Nt, W]`` from ``cond [B, Nc, d_model]``, ``tokens [B, Nt, D]``, ``tau [B]``."""
        batch, n_tokens = tokens.shape[0], tokens.shape[1]
        tau = torch.as_tensor(tau, device=tokens.device).reshape(-1).expand(batch)
        t_emb = self.time_mlp(timestep_embedding(tau, self.width).to(tokens.dtype))  # [B, W]
        x = self.token_proj(tokens) + t_emb[:, None, :]
        if self.pos is not None:
            if n_tokens > self.pos.shape[0]:
                raise ValueError(f"{n_tokens} tokens but only {self.pos.shape[0]} learned positions")
            x = x + self.pos[:n_tokens]
        else:
            idx = torch.arange(n_tokens, device=tokens.device)
            x = x + sinusoidal_embedding(idx, self.width).to(tokens.dtype)
        return torch.cat([self.cond_proj(cond), x], dim=1)

    def readout(self, rows: Tensor, n_tokens: int) -> Tensor:
        """Velocity ``[B, Nt, out_dim]`` from the last ``n_tokens`` (noisy-token) rows of ``rows``."""
        return self.head(self.final_norm(rows[:, rows.shape[1] - n_tokens :]))


class WorldActionMoT(nn.Module):
    """World-action Mixture-of-Transformers (Sec. 3.4): predicts world and action flow velocities.

    Args:
        cfg: model configuration; uses ``d_model``, ``world_width``, ``action_width``, ``mot_layers``,
            ``mot_heads``, ``mot_head_dim``, ``horizon``, ``action_dim``, ``teacher_dim``, ``world``
            (False: the "Action MoT" ablation, no world stream is built) and ``dropout``.
    """

    def __init__(self, cfg: ModelConfig) -> None:
        super().__init__()
        self.cfg = cfg
        heads, head_dim = cfg.mot_heads, cfg.mot_head_dim
        self.context = nn.ModuleList(
            _GroupBlock(cfg.d_model, heads, head_dim, cfg.dropout, kv_only=(i == cfg.mot_layers - 1))
            for i in range(cfg.mot_layers)
        )
        self.world = (
            _Stream(cfg, cfg.world_width, cfg.teacher_dim, cfg.teacher_dim, n_positions=None)
            if cfg.world
            else None
        )
        self.action = _Stream(cfg, cfg.action_width, cfg.action_dim, cfg.action_dim, n_positions=cfg.horizon)
        self._init_weights()

    def _init_weights(self) -> None:
        """GPT/DiT-style init: N(0, 0.02) linears, residual outputs scaled by 1/sqrt(2 L), small heads."""
        residual_std = 0.02 / math.sqrt(2 * self.cfg.mot_layers)
        for name, module in self.named_modules():
            if isinstance(module, nn.Linear):
                residual = name.endswith(".o") or name.endswith("ffn.2")
                nn.init.normal_(module.weight, std=residual_std if residual else 0.02)
                nn.init.zeros_(module.bias)
        for stream in (self.world, self.action):
            if stream is None:
                continue
            # Small output init: velocities start near 0 (target eps - x has unit scale) but gradients
            # still reach every stream parameter from the first step.
            nn.init.normal_(stream.head.weight, std=1e-3)
            if stream.pos is not None:
                nn.init.normal_(stream.pos, std=0.02)

    def num_parameters(self) -> dict[str, int]:
        """Trainable parameters per group: ``{"context", "world", "action"}`` (world 0 without a stream)."""

        def count(module: nn.Module | None) -> int:
            return 0 if module is None else sum(p.numel() for p in module.parameters())

        return {"context": count(self.context), "world": count(self.world), "action": count(self.action)}

    def forward(
        self,
        context: Tensor,
        action_cond: Tensor,
        action_tokens: Tensor,
        tau_a: Tensor,
        world_cond: Tensor | None = None,
        world_tokens: Tensor | None = None,
        tau_w: Tensor | None = None,
        *,
        context_mask: Tensor | None = None,
    ) -> tuple[Tensor | None, Tensor]:
        """Predict flow velocities of the noisy future latents and the noisy action chunk.

        Args:
            context: current visual tokens Z_t ``[B, Nz, d_model]``.
            action_cond: ACTION query outputs H^a ``[B, Ha, d_model]``.
            action_tokens: noisy action chunk ``[B, H, action_dim]``, ``H <= cfg.horizon``.
            tau_a: action flow times ``[B]``.
            world_cond: WORLD query outputs H^w ``[B, Nw, d_model]``; None (inference, Sec. 3.4, or
                ``cfg.world=False``) drops the world stream from the sequence entirely.
            world_tokens: noisy future latents ``[B, Nf, teacher_dim]`` (required with ``world_cond``).
            tau_w: world flow times ``[B]`` (required with ``world_cond``).
            context_mask: optional bool ``[B, Nz]``, True = valid; invalid context tokens are never keys.

        Returns:
            ``(world_velocity [B, Nf, teacher_dim] or None, action_velocity [B, H, action_dim])``.
        """
        use_world = world_cond is not None
        if use_world:
            if self.world is None:
                raise ValueError("world_cond given but cfg.world is False (no world stream was built)")
            if world_tokens is None or tau_w is None:
                raise ValueError("world_cond requires world_tokens and tau_w")
        batch, n_ctx = context.shape[0], context.shape[1]
        if context_mask is not None and context_mask.shape != (batch, n_ctx):
            raise ValueError(
                f"context_mask must be [B, Nz]=[{batch}, {n_ctx}], got {tuple(context_mask.shape)}"
            )

        rows: dict[int, Tensor] = {CONTEXT: context}
        if use_world:
            rows[WORLD] = self.world.embed(world_cond, world_tokens, tau_w)
        rows[ACTION] = self.action.embed(action_cond, action_tokens, tau_a)
        order = list(rows)  # sequence layout: [context | world rows | action rows]

        # Fig. "attention masks" (b): group of every position; key k is visible from query row q iff
        # k is a (valid) context token or q and k are in the same stream (context rows: context only).
        device = context.device
        group = torch.cat([torch.full((rows[g].shape[1],), g, device=device) for g in order])
        allowed = (group[None, :] == CONTEXT) | (group[:, None] == group[None, :])  # [N, N]
        key_valid = torch.ones(batch, group.shape[0], dtype=torch.bool, device=device)
        if context_mask is not None:
            key_valid[:, :n_ctx] = context_mask.to(device=device, dtype=torch.bool)
        allowed = (allowed[None] & key_valid[:, None, :])[:, None]  # [B, 1, N, N]

        for layer in range(self.cfg.mot_layers):
            blocks = {CONTEXT: self.context[layer], ACTION: self.action.blocks[layer]}
            if use_world:
                blocks[WORLD] = self.world.blocks[layer]
            qs, ks, vs, q_groups = [], [], [], []
            for g in order:
                q, k, v = blocks[g].project(rows[g])
                ks.append(k)
                vs.append(v)
                if q is not None:
                    qs.append(q)
                    q_groups.append(g)
            # Only the context's last layer lacks queries, and context is first in the sequence.
            q_start = group.shape[0] - sum(q.shape[2] for q in qs)
            out = masked_attention(
                torch.cat(qs, dim=2), torch.cat(ks, dim=2), torch.cat(vs, dim=2), allowed[:, :, q_start:]
            )
            start = 0
            for g in q_groups:
                n = rows[g].shape[1]
                rows[g] = blocks[g].finish(rows[g], out[:, :, start : start + n])
                start += n

        world_velocity = self.world.readout(rows[WORLD], world_tokens.shape[1]) if use_world else None
        action_velocity = self.action.readout(rows[ACTION], action_tokens.shape[1])
        return world_velocity, action_velocity
