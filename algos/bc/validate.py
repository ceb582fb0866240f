"""Validation on the dataset's held-out episodes (paper App. B.3).

- ``action_mse``: MSE of one sampled chunk (Euler, the inference solver) against the logged chunk, on
  real (non-padded) steps.
- ``reverse_kl``: a sample-based reverse-KL-style measure. ``K`` chunks are drawn per frame; per action
  element the samples are summarised by a Gaussian ``q = N(mu, s^2)`` and compared with a Gaussian
  ``p = N(a*, sigma^2)`` around the logged value: ``KL(q || p) = log(sigma / s) + (s^2 + (mu - a*)^2) /
  (2 sigma^2) - 1/2``, averaged over real elements. Unlike the MSE of a mean prediction, it is large when
  the drawn samples spread between modes or sit away from the demonstrated chunk.
- ``decision_precision / recall / f1`` (UPDATE = positive) on every valid decision point.
- ``subtask_match``: on UPDATE decision points, the subtask of the greedy generation from the annotated
  previous state equals the annotated subtask after N1 normalisation; ``parse_fail`` the unparsable share.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from cogwam_rl import keys
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.device import module_device
from cogwam_rl.flow_matching import euler_sample
from cogwam_rl.labels import normalize, parse_generation
from cogwam_rl.policy import CogWAMModel

from .objective import encode_inputs, semantic_cache, semantic_path_cache


@dataclass
class ValidationConfig:
    """Attributes:
    every: validate every this many steps (0 = only at the end).
    frames: held-out frames for the action metrics.
    samples: chunks drawn per frame for ``reverse_kl`` (>= 2).
    sigma: width of the Gaussian around the logged action in ``reverse_kl`` (action units).
    decision_points: at most this many valid decision points for precision / recall / F1.
    generations: at most this many UPDATE points decoded for ``subtask_match``.
    batch_size: rows per forward.
    """

    every: int = 500
    frames: int = 128
    samples: int = 4
    sigma: float = 0.1
    decision_points: int = 512
    generations: int = 48
    batch_size: int = 64


def sample_chunks(model: CogWAMModel, batch, noise: torch.Tensor) -> torch.Tensor:
    """Action chunks ``[B, H, A]`` sampled by Euler from ``noise`` for a batch with its ``keys.SEM_*``."""
    z, z_mask, ctx = encode_inputs(model, batch)
    _, h_act = model.planner.queries(semantic_cache(model, ctx, batch))

    def velocity(x: torch.Tensor, tau: torch.Tensor) -> torch.Tensor:
        return model.mot(z, h_act, x, tau, context_mask=z_mask)[1]

    steps, shift = model.cfg.fm_inference_steps, model.cfg.fm_shift
    return model.denormalize_action(euler_sample(velocity, noise, steps=steps, shift=shift)).clamp(-1.0, 1.0)


def gaussian_reverse_kl(
    samples: torch.Tensor, target: torch.Tensor, mask: torch.Tensor, sigma: float
) -> float:
    """Mean over real elements of ``KL(N(mu, s^2) || N(target, sigma^2))``.

    Args:
        samples: ``[K, B, H, A]`` drawn chunks (K >= 2).
        target: ``[B, H, A]`` logged chunks; mask ``[B, H]`` True on real steps.
    """
    if samples.shape[0] < 2:
        raise ValueError("reverse_kl needs at least 2 samples per frame")
    mu = samples.mean(0)
    var = samples.var(0, unbiased=False).clamp_min(1e-8)
    kl = 0.5 * torch.log(sigma**2 / var) + (var + (mu - target) ** 2) / (2 * sigma**2) - 0.5
    m = mask[..., None].expand_as(kl)
    return float(kl[m].mean()) if m.any() else float("nan")


def decision_scores(pred: torch.Tensor, target: torch.Tensor) -> dict[str, float]:
    """Precision / recall / F1 of UPDATE (1) predictions; 0 where undefined."""
    tp = int(((pred == 1) & (target == 1)).sum())
    fp = int(((pred == 1) & (target == 0)).sum())
    fn = int(((pred == 0) & (target == 1)).sum())
    precision = tp / (tp + fp) if tp + fp else 0.0
    recall = tp / (tp + fn) if tp + fn else 0.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    return {"decision_precision": precision, "decision_recall": recall, "decision_f1": f1}


@torch.no_grad()
def validate(model: CogWAMModel, data: DemoDataset, cfg: ValidationConfig, seed: int = 0) -> dict[str, float]:
    """The validation metrics of the module docs on ``data`` (the held-out split), with a fixed seed so
    that every validation of a run sees the same frames and noise."""
    was_training = model.training
    model.eval()
    g = torch.Generator().manual_seed(seed)
    out: dict[str, float] = {}
    try:
        out.update(_action_metrics(model, data, cfg, g))
        if model.cfg.semantic:
            out.update(_semantic_metrics(model, data, cfg, g))
    finally:
        model.train(was_training)
    return out


def _action_metrics(model, data, cfg: ValidationConfig, g) -> dict[str, float]:
    spec, dev = BatchSpec(horizon=model.cfg.horizon), module_device(model)
    se, n, kls = 0.0, 0, []
    for start in range(0, cfg.frames, cfg.batch_size):
        b = min(cfg.batch_size, cfg.frames - start)
        batch = data.physical_batch(b, spec, generator=g).to(dev)  # drawn on the CPU (cogwam_rl.device)
        target, real = batch.get(keys.ACTION), ~batch.get("action_is_pad")
        rep = batch.expand(cfg.samples, b).reshape(-1)
        noise = torch.randn((cfg.samples * b, *target.shape[1:]), generator=g).to(dev)
        draws = sample_chunks(model, rep, noise).reshape(cfg.samples, *target.shape)
        err = ((draws[0] - target) ** 2).mean(-1)
        se, n = se + float(err[real].sum()), n + int(real.sum())
        kls.append(gaussian_reverse_kl(draws, target, real, cfg.sigma) * int(real.sum()))
    return {"action_mse": se / max(n, 1), "reverse_kl": sum(kls) / max(n, 1)}


def _semantic_metrics(model, data: DemoDataset, cfg: ValidationConfig, g) -> dict[str, float]:
    dps = data.decision_points[data.valid[data.decision_points]]
    if len(dps) > cfg.decision_points:
        dps = dps[torch.randperm(len(dps), generator=g)[: cfg.decision_points]]
    dev = module_device(model)
    preds, targets = [], []
    for chunk in dps.split(cfg.batch_size):
        sem = data.semantic_at(chunk)
        targets.append(sem.get(("target", "decision")))
        sem = sem.to(dev)
        logits, _ = model.semantic_planner.decide(semantic_path_cache(model, sem))
        preds.append((torch.softmax(logits, -1)[:, 1] >= model.cfg.decision_threshold).long().cpu())
    out = decision_scores(torch.cat(preds), torch.cat(targets))
    ups = data.pools["update"]
    if len(ups) > cfg.generations:
        ups = ups[torch.randperm(len(ups), generator=g)[: cfg.generations]]
    match = fail = 0
    for chunk in ups.split(cfg.batch_size):
        sem = data.semantic_at(chunk).to(dev)
        ids, _ = model.semantic_planner.generate(semantic_path_cache(model, sem))
        ids = ids.cpu()
        for j, i in enumerate(chunk.tolist()):
            parsed = parse_generation(data.tokenizer.decode(ids[j].tolist()))
            true_sub = data._text(("text", "subtask"), i)
            if parsed is None:
                fail += 1
            elif normalize(parsed[1]) == normalize(true_sub):
                match += 1
    out["subtask_match"] = match / max(1, len(ups))
    out["parse_fail"] = fail / max(1, len(ups))
    return out
