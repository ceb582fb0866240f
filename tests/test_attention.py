"""Masked attention (cogwam_rl.attention): fused kernel vs the explicit formula, masking, switching."""

from __future__ import annotations

import math

import pytest
import torch

from cogwam_rl.attention import attention_impl, masked_attention, use_attention
from cogwam_rl.model_config import ModelConfig
from cogwam_rl.world_action import WorldActionMoT


def _inputs(seed: int = 0, b: int = 3, h: int = 2, nq: int = 5, nk: int = 7, hd: int = 4):
    g = torch.Generator().manual_seed(seed)
    q, k, v = (torch.randn(b, h, n, hd, generator=g) for n in (nq, nk, nk))
    allowed = torch.rand(b, 1, nq, nk, generator=g) > 0.4
    allowed[0, 0, 1] = False  # a row with no allowed key
    allowed[1, 0, :, 2] = False  # a key nobody may see
    return q, k, v, allowed


def test_known_answer_one_allowed_key_returns_its_value():
    q, k, v, _ = _inputs()
    allowed = torch.zeros(3, 1, 5, 7, dtype=torch.bool)
    allowed[..., 4] = True
    for impl in ("sdpa", "explicit"):
        with use_attention(impl):
            out = masked_attention(q, k, v, allowed)
        torch.testing.assert_close(out, v[:, :, 4:5].expand_as(out))


def test_known_answer_uniform_when_scores_tie():
    q, k, v, _ = _inputs()
    k = torch.zeros_like(k)  # every score 0: softmax is uniform over the allowed keys
    allowed = torch.zeros(3, 1, 5, 7, dtype=torch.bool)
    allowed[..., :3] = True
    with use_attention("sdpa"):
        out = masked_attention(q, k, v, allowed)
    torch.testing.assert_close(out, v[:, :, :3].mean(2, keepdim=True).expand_as(out))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sdpa_matches_explicit_outputs_and_gradients(seed):
    q, k, v, allowed = _inputs(seed)
    outs, grads = {}, {}
    for impl in ("sdpa", "explicit"):
        qq, kk, vv = (t.clone().requires_grad_(True) for t in (q, k, v))
        with use_attention(impl):
            out = masked_attention(qq, kk, vv, allowed)
        (out * torch.arange(out.numel()).reshape(out.shape).sin()).sum().backward()
        outs[impl], grads[impl] = out.detach(), [t.grad for t in (qq, kk, vv)]
    torch.testing.assert_close(outs["sdpa"], outs["explicit"], atol=1e-5, rtol=1e-5)
    for a, b in zip(grads["sdpa"], grads["explicit"], strict=True):
        torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-5)
    # and the explicit formula is the textbook one on a row with keys
    scores = (q[2, 0, 0] @ k[2, 0].T) / math.sqrt(q.shape[-1])
    w = torch.softmax(scores.masked_fill(~allowed[2, 0, 0], float("-inf")), -1)
    torch.testing.assert_close(outs["explicit"][2, 0, 0], w @ v[2, 0], atol=1e-6, rtol=1e-6)


@pytest.mark.parametrize("impl", ["sdpa", "explicit"])
def test_masked_keys_have_no_effect_and_empty_rows_are_zero(impl):
    q, k, v, allowed = _inputs()
    with use_attention(impl):
        out = masked_attention(q, k, v, allowed)
        k2, v2 = k.clone(), v.clone()
        k2[1, :, 2] += 100.0  # key 2 of row 1 is never allowed
        v2[1, :, 2] += 100.0
        out2 = masked_attention(q, k2, v2, allowed)
    assert torch.isfinite(out).all()
    assert (out[0, :, 1] == 0).all()  # the row without keys
    torch.testing.assert_close(out[1], out2[1])


def test_use_attention_restores_and_rejects_unknown():
    assert attention_impl() == "sdpa"
    with use_attention("explicit"):
        assert attention_impl() == "explicit"
        with (
            pytest.raises(ValueError, match="unknown attention implementation 'flash'"),
            use_attention("flash"),
        ):
            pass
        assert attention_impl() == "explicit"
    assert attention_impl() == "sdpa"


def test_mot_velocities_agree_across_implementations():
    cfg = ModelConfig(d_model=16, world_width=8, action_width=16, mot_layers=2, mot_heads=2, mot_head_dim=8)
    torch.manual_seed(0)
    mot = WorldActionMoT(cfg).eval()
    b, nz = 2, 3
    args = dict(
        context=torch.randn(b, nz, cfg.d_model),
        action_cond=torch.randn(b, cfg.horizon, cfg.d_model),
        action_tokens=torch.randn(b, cfg.horizon, cfg.action_dim),
        tau_a=torch.rand(b),
        world_cond=torch.randn(b, cfg.n_world_queries, cfg.d_model),
        world_tokens=torch.randn(b, 6, cfg.teacher_dim),
        tau_w=torch.rand(b),
        context_mask=torch.tensor([[True, True, False], [True, False, False]]),
    )
    outs = {}
    for impl in ("sdpa", "explicit"):
        with use_attention(impl), torch.no_grad():
            outs[impl] = mot(**args)
    for a, b_ in zip(outs["sdpa"], outs["explicit"], strict=True):
        torch.testing.assert_close(a, b_, atol=1e-5, rtol=1e-5)
