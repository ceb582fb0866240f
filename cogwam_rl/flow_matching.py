"""Rectified-flow (flow-matching) utilities shared by the world and action streams.

Convention (paper Sec. 3.5, Eq. "flow interpolation"): ``tau = 0`` is data and ``tau = 1`` is noise,

    x_tau = (1 - tau) * x + tau * eps,        d x_tau / d tau = eps - x,

and the network regresses that velocity (App. B, Tab. "Training hyperparameters": regression target
``eps - x_0``). Training timesteps are drawn from a *shifted uniform* schedule,
``sigma = s u / (1 + (s - 1) u)`` with ``s = 5`` over ``T = 1000`` discrete timesteps, which spends more
of the training signal at high noise. Sampling integrates from noise (``tau = 1``) to data (``tau = 0``)
with 20 Euler steps on the same shifted grid, without classifier-free guidance.

Everything here is a plain function on tensors (no ``nn.Module`` state).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import torch
from torch import Tensor

__all__ = [
    "euler_sample",
    "flow_matching_loss",
    "inference_taus",
    "interpolate",
    "sample_train_tau",
    "shifted_sigma",
    "sinusoidal_embedding",
    "timestep_embedding",
    "velocity_target",
]

VelocityFn = Callable[[Tensor, Tensor], Tensor]


def shifted_sigma(u: float | Tensor, shift: float = 5.0) -> float | Tensor:
    """Shifted schedule ``sigma = shift * u / (1 + (shift - 1) * u)`` (App. B, ``s = 5``).

    Monotone on [0, 1] with ``sigma(0) = 0`` and ``sigma(1) = 1``; ``shift = 1`` is the identity and
    ``shift > 1`` moves mass towards the noise end.

    Args:
        u: uniform time(s) in [0, 1]; a Python float or a tensor of any shape.
        shift: the shift ``s`` (> 0).

    Returns:
        sigma with the type (and, for tensors, the shape and dtype) of ``u``.
    """
    if shift <= 0:
        raise ValueError(f"shift must be positive, got {shift}")
    return shift * u / (1.0 + (shift - 1.0) * u)


def sample_train_tau(
    batch_size: int,
    *,
    shift: float = 5.0,
    num_train_timesteps: int = 1000,
    generator: torch.Generator | None = None,
    device: torch.device | str | None = None,
) -> Tensor:
    """Training flow times: ``k ~ U{1..T}``, ``u = k / T``, ``tau = shifted_sigma(u)`` (App. B).

    Only the ``T`` discrete values ``shifted_sigma(k / T)`` can occur; ``tau = 0`` (clean data) never
    does, ``tau = 1`` (pure noise) does for ``k = T``.

    Args:
        batch_size: B.
        shift: schedule shift ``s``.
        num_train_timesteps: T (paper: 1000).
        generator: optional RNG (must live on ``device``).
        device: device of the result.

    Returns:
        tau ``[B]`` float32.
    """
    if num_train_timesteps < 1:
        raise ValueError(f"num_train_timesteps must be >= 1, got {num_train_timesteps}")
    k = torch.randint(1, num_train_timesteps + 1, (batch_size,), generator=generator, device=device)
    u = k.to(torch.float64) / num_train_timesteps
    return shifted_sigma(u, shift).to(torch.float32)


def _expand_like(tau: Tensor, x: Tensor) -> Tensor:
    """``tau`` ``[B]`` (or 0-d) viewed as ``[B, 1, ..., 1]`` to broadcast over ``x`` ``[B, ...]``."""
    tau = torch.as_tensor(tau, dtype=x.dtype, device=x.device)
    if tau.ndim == 0:
        return tau
    if tau.ndim != 1 or tau.shape[0] != x.shape[0]:
        raise ValueError(f"tau must be [B] with B={x.shape[0]}, got shape {tuple(tau.shape)}")
    return tau.reshape(tau.shape[0], *([1] * (x.ndim - 1)))


def interpolate(x: Tensor, eps: Tensor, tau: Tensor) -> Tensor:
    """Noisy sample ``x_tau = (1 - tau) x + tau eps`` (Eq. "flow interpolation").

    Args:
        x: clean data ``[B, ...]`` (e.g. an action chunk ``[B, H, A]``).
        eps: Gaussian noise, same shape as ``x``.
        tau: flow times ``[B]`` (or a 0-d tensor), broadcast over the trailing dims.

    Returns:
        ``x_tau`` with the shape of ``x``.
    """
    t = _expand_like(tau, x)
    return (1.0 - t) * x + t * eps


def velocity_target(x: Tensor, eps: Tensor) -> Tensor:
    """Regression target ``eps - x`` (the constant velocity of the straight path), shape of ``x``."""
    return eps - x


def flow_matching_loss(pred: Tensor, x: Tensor, eps: Tensor, mask: Tensor | None = None) -> Tensor:
    """Mean squared error between the predicted velocity and ``eps - x`` (Sec. 3.5, L_action / L_world).

    Args:
        pred: predicted velocity ``[B, ...]`` (e.g. ``[B, H, A]``).
        x: clean data, shape of ``pred``.
        eps: noise, shape of ``pred``.
        mask: optional bool mask over the leading dims of ``x`` (e.g. ``[B, H]`` or ``[B]``; also
            anything broadcastable to them), True = VALID entry (e.g. a real, not padded, chunk step).
            The mean runs over valid elements only; padded entries may even hold inf/NaN.

    Returns:
        Scalar loss. With no valid entry it is exactly 0 and every gradient is 0 (finite).
    """
    if pred.shape != x.shape or eps.shape != x.shape:
        raise ValueError(
            f"shape mismatch: pred {tuple(pred.shape)}, x {tuple(x.shape)}, eps {tuple(eps.shape)}"
        )
    diff = pred - velocity_target(x, eps)
    if mask is None:
        return diff.square().mean()
    if mask.dtype != torch.bool:
        raise TypeError(f"mask must be bool (True = valid), got {mask.dtype}")
    if mask.ndim > x.ndim:
        raise ValueError(f"mask has {mask.ndim} dims, data only {x.ndim}")
    valid = mask.reshape(*mask.shape, *([1] * (x.ndim - mask.ndim))).expand(x.shape)
    # torch.where on the difference (not on the squared error) keeps NaN/inf in padded entries out of
    # both the value and the gradient.
    diff = torch.where(valid, diff, torch.zeros_like(diff))
    count = valid.sum().clamp_min(1).to(diff.dtype)
    return diff.square().sum() / count


def inference_taus(steps: int = 20, shift: float = 5.0) -> Tensor:
    """Euler grid ``tau_i = shifted_sigma(1 - i / steps)``, i = 0..steps (App. B: 20 steps, s = 5).

    Args:
        steps: number of Euler steps.
        shift: schedule shift ``s``.

    Returns:
        ``[steps + 1]`` float64, strictly decreasing from exactly 1.0 to exactly 0.0.
    """
    if steps < 1:
        raise ValueError(f"steps must be >= 1, got {steps}")
    u = 1.0 - torch.arange(steps + 1, dtype=torch.float64) / steps
    return shifted_sigma(u, shift)


def euler_sample(velocity_fn: VelocityFn, noise: Tensor, *, steps: int = 20, shift: float = 5.0) -> Tensor:
    """Integrate ``dx/dtau = v(x, tau)`` from ``tau = 1`` (noise) to ``tau = 0`` (data) with Euler.

    ``x <- x + (tau_{i+1} - tau_i) * velocity_fn(x, tau_i)`` on the :func:`inference_taus` grid; the
    step sizes are negative. No classifier-free guidance (App. B). Works with or without grad mode
    (it does not disable autograd itself, so a caller may differentiate through it).

    Args:
        velocity_fn: ``(x [B, ...], tau [B]) -> velocity [B, ...]``; ``tau`` is filled with tau_i in the
            dtype and on the device of ``noise``.
        noise: starting point at ``tau = 1``, ``[B, ...]``.
        steps: number of Euler steps (paper: 20).
        shift: schedule shift ``s``.

    Returns:
        The sample at ``tau = 0``, shape of ``noise``.
    """
    taus = inference_taus(steps, shift).tolist()  # Python floats: exact float64 step sizes
    batch = noise.shape[0]
    x = noise
    for i in range(steps):
        tau_i = torch.full((batch,), taus[i], dtype=noise.dtype, device=noise.device)
        x = x + (taus[i + 1] - taus[i]) * velocity_fn(x, tau_i)
    return x


def sinusoidal_embedding(positions: Tensor, dim: int, max_period: float = 10000.0) -> Tensor:
    """Transformer-style sinusoidal features ``[cos(p w_j), sin(p w_j)]``, ``w_j = max_period^(-j/half)``.

    Args:
        positions: ``[N]`` real-valued positions (any float/int dtype).
        dim: embedding width; an odd ``dim`` gets one trailing zero column.
        max_period: lowest frequency's period.

    Returns:
        ``[N, dim]`` float32 (float64 if ``positions`` is float64).
    """
    if dim < 1:
        raise ValueError(f"dim must be >= 1, got {dim}")
    positions = positions.reshape(-1)
    dtype = positions.dtype if positions.dtype in (torch.float32, torch.float64) else torch.float32
    half = dim // 2
    freqs = torch.exp(
        -math.log(max_period) * torch.arange(half, dtype=dtype, device=positions.device) / max(half, 1)
    )
    args = positions.to(dtype)[:, None] * freqs[None, :]
    emb = torch.cat([torch.cos(args), torch.sin(args)], dim=-1)
    if dim % 2:
        emb = torch.cat([emb, emb.new_zeros(emb.shape[0], 1)], dim=-1)
    return emb


def timestep_embedding(tau: Tensor, dim: int) -> Tensor:
    """Sinusoidal embedding of flow times, scaled by 1000 like diffusion timesteps (T = 1000, App. B).

    Args:
        tau: ``[B]`` flow times in [0, 1] (a 0-d tensor is treated as ``[1]``).
        dim: embedding width.

    Returns:
        ``[B, dim]``; at ``tau = 0`` the cosine half is 1 and the sine half 0.
    """
    return sinusoidal_embedding(torch.as_tensor(tau).reshape(-1) * 1000.0, dim)
