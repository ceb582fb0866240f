"""Known-answer tests of the flow-matching utilities (paper App. B: shifted schedule, Euler 20 steps)."""

from __future__ import annotations

import math

import pytest
import torch
from torch.testing import assert_close

from cogwam_rl.flow_matching import (
    euler_sample,
    flow_matching_loss,
    inference_taus,
    interpolate,
    sample_train_tau,
    shifted_sigma,
    timestep_embedding,
    velocity_target,
)


def test_shifted_sigma_known_values_and_monotone():
    # s u / (1 + (s - 1) u) with s = 5
    assert shifted_sigma(0.0) == 0.0
    assert shifted_sigma(1.0) == 1.0
    assert shifted_sigma(0.5) == pytest.approx(2.5 / 3.0, abs=1e-15)
    assert shifted_sigma(0.2) == pytest.approx(1.0 / 1.8, abs=1e-15)
    assert shifted_sigma(0.25, shift=3.0) == pytest.approx(0.75 / 1.5, abs=1e-15)
    assert shifted_sigma(0.37, shift=1.0) == pytest.approx(0.37, abs=1e-15)  # shift 1 = identity
    u = torch.linspace(0, 1, 101, dtype=torch.float64)
    sigma = shifted_sigma(u)
    assert isinstance(sigma, torch.Tensor) and sigma.dtype == torch.float64
    assert_close(sigma, 5 * u / (1 + 4 * u), rtol=0, atol=1e-15)
    assert torch.all(sigma[1:] > sigma[:-1])
    assert sigma[0].item() == 0.0 and sigma[-1].item() == 1.0
    assert torch.all(sigma[1:-1] > u[1:-1])  # shift > 1 moves mass towards noise
    with pytest.raises(ValueError):
        shifted_sigma(0.5, shift=0.0)


def test_sample_train_tau_uses_only_discrete_timesteps():
    T = 10
    gen = torch.Generator().manual_seed(0)
    tau = sample_train_tau(4000, shift=5.0, num_train_timesteps=T, generator=gen)
    assert tau.shape == (4000,) and tau.dtype == torch.float32
    allowed = shifted_sigma(torch.arange(1, T + 1, dtype=torch.float64) / T).to(torch.float32)
    assert torch.isin(tau, allowed).all()
    assert torch.unique(tau).numel() == T  # every k in {1..T} occurs, and nothing else (no tau = 0)
    assert tau.min().item() == allowed[0].item() and tau.max().item() == 1.0
    again = sample_train_tau(
        4000, shift=5.0, num_train_timesteps=T, generator=torch.Generator().manual_seed(0)
    )
    assert torch.equal(tau, again)
    # Default T = 1000: u = tau / (s - (s - 1) tau) inverts the schedule; k = u T is an integer.
    tau = sample_train_tau(512, generator=torch.Generator().manual_seed(1)).double()
    k = tau / (5.0 - 4.0 * tau) * 1000
    assert_close(k, k.round(), rtol=0, atol=1e-3)
    assert k.round().min() >= 1 and k.round().max() <= 1000


def test_interpolate_endpoints_and_broadcast():
    x = torch.randn(3, 4, 2)
    eps = torch.randn(3, 4, 2)
    assert torch.equal(interpolate(x, eps, torch.zeros(3)), x)
    assert torch.equal(interpolate(x, eps, torch.ones(3)), eps)
    tau = torch.tensor([0.0, 0.25, 1.0])
    out = interpolate(x, eps, tau)
    assert_close(out[1], 0.75 * x[1] + 0.25 * eps[1])
    assert torch.equal(out[0], x[0]) and torch.equal(out[2], eps[2])
    assert torch.equal(velocity_target(x, eps), eps - x)
    # d x_tau / d tau = eps - x: finite difference of the path equals the target
    t0, t1 = torch.full((3,), 0.3), torch.full((3,), 0.7)
    assert_close((interpolate(x, eps, t1) - interpolate(x, eps, t0)) / 0.4, eps - x, rtol=1e-5, atol=1e-5)
    with pytest.raises(ValueError):
        interpolate(x, eps, torch.zeros(2))


def test_loss_known_value_and_mask():
    x = torch.zeros(2, 3, 1)
    eps = torch.tensor([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]).unsqueeze(-1)
    pred = torch.zeros(2, 3, 1, requires_grad=True)
    # unmasked: mean of eps^2 = 91 / 6
    assert_close(flow_matching_loss(pred, x, eps), torch.tensor(91.0 / 6.0))
    valid = torch.tensor([[True, True, False], [True, False, False]])
    loss = flow_matching_loss(pred, x, eps, valid)
    assert_close(loss, torch.tensor((1.0 + 4.0 + 16.0) / 3.0))
    loss.backward()
    # d/dpred of sum((pred - eps)^2) / 3 = 2 (pred - eps) / 3 on valid entries, 0 on padded ones
    expected = torch.where(valid[..., None], -2.0 * eps / 3.0, torch.zeros_like(eps))
    assert_close(pred.grad, expected)
    # padded entries may hold garbage: value and gradient stay finite and unchanged
    bad = torch.tensor([[0.0, 0.0, float("nan")], [0.0, float("inf"), float("nan")]]).unsqueeze(-1)
    pred2 = bad.clone().requires_grad_(True)
    loss2 = flow_matching_loss(pred2, x, eps, valid)
    assert_close(loss2, loss.detach())
    loss2.backward()
    assert_close(pred2.grad, expected)
    # a [B] mask broadcasts over the trailing dims
    assert_close(flow_matching_loss(pred, x, eps, torch.tensor([False, True])), torch.tensor(77.0 / 3.0))


def test_loss_all_invalid_is_zero_and_gradient_safe():
    pred = torch.randn(2, 3, 4, requires_grad=True)
    loss = flow_matching_loss(
        pred, torch.randn(2, 3, 4), torch.randn(2, 3, 4), torch.zeros(2, 3, dtype=torch.bool)
    )
    assert loss.item() == 0.0
    loss.backward()
    assert torch.equal(pred.grad, torch.zeros_like(pred))
    with pytest.raises(TypeError):
        flow_matching_loss(pred, pred.detach(), pred.detach(), torch.ones(2, 3))


def test_inference_taus_grid():
    taus = inference_taus(20, 5.0)
    assert taus.shape == (21,)
    assert taus[0].item() == 1.0 and taus[-1].item() == 0.0
    assert torch.all(taus[1:] < taus[:-1])
    i = 7
    u = 1 - i / 20
    assert taus[i].item() == pytest.approx(5 * u / (1 + 4 * u), abs=1e-15)
    assert_close(inference_taus(4, 1.0), torch.tensor([1.0, 0.75, 0.5, 0.25, 0.0], dtype=torch.float64))


def test_euler_constant_field_and_tau_batches():
    noise = torch.randn(3, 5, 2)
    c = torch.randn(5, 2)
    seen = []

    def velocity(x, tau):
        seen.append(tau.clone())
        return c.expand_as(x)

    out = euler_sample(velocity, noise, steps=20, shift=5.0)
    # sum of the (negative) steps telescopes to tau_N - tau_0 = -1
    assert_close(out, noise - c, rtol=0, atol=1e-6)
    assert len(seen) == 20
    expected = inference_taus(20, 5.0)[:-1].to(torch.float32)
    for tau, value in zip(seen, expected, strict=True):
        assert tau.shape == (3,) and tau.dtype == noise.dtype
        assert torch.equal(tau, torch.full((3,), value.item()))


def test_euler_linear_field_matches_discrete_solution():
    noise = torch.randn(4, 3, dtype=torch.float64)
    a = -0.7
    out = euler_sample(lambda x, tau: a * x, noise, steps=20, shift=5.0)
    taus = inference_taus(20, 5.0)
    factor = math.prod(1.0 + a * (taus[i + 1] - taus[i]).item() for i in range(20))
    assert_close(out, factor * noise, rtol=1e-12, atol=1e-12)
    # the ODE solution exp(-a) is only approached, the discrete scheme is what is integrated
    assert abs(factor - math.exp(-a)) > 1e-4


def test_euler_recovers_data_with_exact_straight_path_velocity():
    # For a single data point x0 the true velocity along x_tau = (1-tau) x0 + tau eps is (x - x0)/tau;
    # Euler on a straight path is exact, for any grid.
    x0 = torch.randn(2, 6)
    noise = torch.randn(2, 6)
    with torch.no_grad():
        out = euler_sample(lambda x, tau: (x - x0) / tau[:, None], noise, steps=20, shift=5.0)
    assert_close(out, x0, rtol=0, atol=1e-5)
    # gradient mode is left to the caller
    noise = noise.requires_grad_(True)
    euler_sample(lambda x, tau: -x, noise, steps=3).sum().backward()
    assert noise.grad is not None


def test_timestep_embedding_known_values():
    emb = timestep_embedding(torch.tensor([0.0, 0.001, 0.5]), 8)
    assert emb.shape == (3, 8)
    assert torch.equal(emb[0], torch.tensor([1.0, 1, 1, 1, 0, 0, 0, 0]))
    freqs = torch.exp(-math.log(10000.0) * torch.arange(4) / 4)
    for row, tau in ((1, 0.001), (2, 0.5)):
        args = tau * 1000.0 * freqs
        assert_close(emb[row], torch.cat([torch.cos(args), torch.sin(args)]), rtol=1e-5, atol=1e-5)
    odd = timestep_embedding(torch.tensor([0.3, 0.9]), 5)
    assert odd.shape == (2, 5) and torch.equal(odd[:, -1], torch.zeros(2))
    assert not torch.allclose(emb[1], emb[2])
