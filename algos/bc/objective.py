"""The joint imitation objective ``L = L_action + lambda_world L_world + lambda_sem L_sem`` (paper Sec. 3.5).

- ``L_action``: flow matching of the action chunk (masked at episode ends), action stream conditioned on
  the ACTION queries over [Z_t | instruction | S_t].
- ``L_world``: flow matching of the frozen teacher's latents of the observation ``future_stride`` frames
  ahead, world stream conditioned on the WORLD queries (training only; inference never runs it).
- ``L_sem``: the decision cross-entropy over [Z_t | instruction | S_{t-} | slot] on valid decision points,
  plus the next-token cross-entropy of ``Memory Add: ... Current Subtask: ...`` on UPDATE samples and a
  ``gen_on_keep`` share of KEEP samples. The two label spans are disjoint and carry no relative weight.

The physical batch is conditioned on the annotated state ``S_t`` here; scheduled sampling (conditioning a
share ``rho_k`` on the planner's own prediction) is the trainer's job.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
import torch.nn.functional as F
from tensordict import TensorDictBase

from cogwam_rl import keys
from cogwam_rl.dataset import generation_mask
from cogwam_rl.flow_matching import flow_matching_loss, interpolate, sample_train_tau
from cogwam_rl.planner import generation_loss
from cogwam_rl.policy import CogWAMModel


@dataclass
class ObjectiveConfig:
    """Attributes:
    lambda_world / lambda_sem: the paper's defaults (1.0, 0.005).
    gen_on_keep: share of KEEP decision points whose "Memory Add: none." target trains generation.
    """

    lambda_world: float = 1.0
    lambda_sem: float = 0.005
    gen_on_keep: float = 0.25


def _images(model: CogWAMModel, batch: TensorDictBase) -> dict[str, torch.Tensor] | None:
    cams = model.policy_spec.cameras
    return {c: batch.get(keys.image_key(c)) for c in cams} if cams else None


def encode_inputs(model: CogWAMModel, batch: TensorDictBase, *, semantic: bool = False):
    """``(Z_t, its mask, the [Z_t | instruction] planner cache)`` of a batch, for the action path or,
    with ``semantic=True``, for the semantic path (the same modules unless ``separate_semantic``)."""
    encoder = model.semantic_encoder if semantic else model.encoder
    planner = model.semantic_planner if semantic else model.planner
    z, z_mask = encoder(batch.get(keys.STATE), _images(model, batch))
    ctx = planner.encode_context(z, z_mask, batch.get(keys.INSTRUCTION), batch.get(keys.INSTRUCTION_LEN_KEY))
    return z, z_mask, ctx


def semantic_cache(model: CogWAMModel, ctx, batch: TensorDictBase, *, semantic: bool = False):
    """The context extended with the batch's ``keys.SEM_*`` (the context itself without a Semantic State);
    ``semantic`` as in :func:`encode_inputs` (it must match the one ``ctx`` came from)."""
    if not model.cfg.semantic:
        return ctx
    planner = model.semantic_planner if semantic else model.planner
    return planner.extend(
        ctx,
        batch.get(keys.SEM_MEMORY),
        batch.get(keys.SEM_MEMORY_LEN),
        batch.get(keys.SEM_SUBTASK),
        batch.get(keys.SEM_SUBTASK_LEN),
    )


def physical_losses(
    model: CogWAMModel, batch: TensorDictBase, generator: torch.Generator | None = None
) -> dict[str, torch.Tensor]:
    """``{"action": L_action, "world": L_world}`` on a physical batch (``DemoDataset.physical_batch``)."""
    z, z_mask, ctx = encode_inputs(model, batch)
    h_world, h_act = model.planner.queries(semantic_cache(model, ctx, batch))
    b = z.shape[0]
    actions = model.normalize_action(batch.get(keys.ACTION))  # flow matching on normalised chunks
    # noise and flow times come from the CPU generator whatever the device (cogwam_rl.device)
    dev = actions.device
    eps_a = torch.randn(actions.shape, generator=generator).to(dev)
    tau_a = sample_train_tau(
        b, shift=model.cfg.fm_shift, num_train_timesteps=model.cfg.fm_train_timesteps, generator=generator
    ).to(dev)
    world_kwargs = {}
    if model.cfg.world:
        future = model.teacher(_future_observation(model, batch))
        eps_w = torch.randn(future.shape, generator=generator).to(dev)
        tau_w = sample_train_tau(
            b, shift=model.cfg.fm_shift, num_train_timesteps=model.cfg.fm_train_timesteps, generator=generator
        ).to(dev)
        world_kwargs = dict(world_cond=h_world, world_tokens=interpolate(future, eps_w, tau_w), tau_w=tau_w)
    v_world, v_act = model.mot(
        z, h_act, interpolate(actions, eps_a, tau_a), tau_a, context_mask=z_mask, **world_kwargs
    )
    out = {"action": flow_matching_loss(v_act, actions, eps_a, mask=~batch.get("action_is_pad"))}
    if model.cfg.world:
        valid = batch.get(("future", "valid"))[:, None].expand(future.shape[:2])
        out["world"] = flow_matching_loss(v_world, future, eps_w, mask=valid)
    else:
        out["world"] = torch.zeros(())
    return out


def _future_observation(model: CogWAMModel, batch: TensorDictBase) -> torch.Tensor:
    if model.policy_spec.cameras:  # physical batches carry the future *state* only, so far
        raise NotImplementedError("the world target for pixel policies needs future frames in the batch")
    return batch.get(("future", "state"))


def semantic_path_cache(model: CogWAMModel, batch: TensorDictBase):
    """``[Z_t | instruction | S_{t-}]`` of a batch in the semantic path: what the decision slot and the
    generation read (``model.semantic_planner``'s cache)."""
    _, _, ctx = encode_inputs(model, batch, semantic=True)
    return semantic_cache(model, ctx, batch, semantic=True)


def _decision_ce(logits: torch.Tensor, batch: TensorDictBase) -> torch.Tensor:
    target, valid = batch.get(("target", "decision")), batch.get(("target", "valid"))
    return F.cross_entropy(logits[valid], target[valid]) if valid.any() else logits.sum() * 0.0


def decision_loss(model: CogWAMModel, batch: TensorDictBase) -> torch.Tensor:
    """The decision cross-entropy of :func:`semantic_losses` alone (no generation forward)."""
    logits, _ = model.semantic_planner.decide(semantic_path_cache(model, batch))
    return _decision_ce(logits, batch)


def semantic_losses(
    model: CogWAMModel, batch: TensorDictBase, cfg: ObjectiveConfig, generator: torch.Generator | None = None
) -> dict[str, torch.Tensor]:
    """``{"decision": CE, "generation": CE}`` on a semantic batch (``DemoDataset.semantic_batch``)."""
    if not model.cfg.semantic:
        return {"decision": torch.zeros(()), "generation": torch.zeros(())}
    planner = model.semantic_planner
    cache = semantic_path_cache(model, batch)  # S_{t-}
    logits, _ = planner.decide(cache)
    decision = _decision_ce(logits, batch)
    target = batch.get(("target", "decision"))
    rows = generation_mask(target.cpu(), cfg.gen_on_keep, generator).to(target.device)
    if rows.any():
        sub = cache.select(rows)
        gen_ids, gen_len = (
            batch.get(("target", "generation"))[rows],
            batch.get(("target", "generation_len"))[rows],
        )
        gen_logits = planner.teacher_forced_logits(sub, gen_ids, gen_len)
        generation = generation_loss(gen_logits, gen_ids, gen_len, planner.eos_id)
    else:
        generation = logits.sum() * 0.0
    return {"decision": decision, "generation": generation}


def total_loss(
    model: CogWAMModel,
    physical: TensorDictBase,
    semantic: TensorDictBase,
    cfg: ObjectiveConfig,
    generator: torch.Generator | None = None,
) -> tuple[torch.Tensor, dict[str, float]]:
    """``L = L_action + lambda_world L_world + lambda_sem (L_decision + L_generation)`` and its parts."""
    phys = physical_losses(model, physical, generator)
    sem = semantic_losses(model, semantic, cfg, generator)
    loss = (
        phys["action"]
        + cfg.lambda_world * phys["world"]
        + cfg.lambda_sem * (sem["decision"] + sem["generation"])
    )
    parts = {k: float(v.detach()) for k, v in {**phys, **sem}.items()}
    parts["total"] = float(loss.detach())
    return loss, parts


def trim_padding(batch: TensorDictBase) -> TensorDictBase:
    """Cuts the padded token columns no row of the batch uses (instruction, memory, subtask, generation
    target), in place.

    Exact: planner positions count real tokens only and padding is never a key, so the outputs do not
    change; the planner just runs fewer columns (memory and generation targets are padded to 96 ids and rarely
    use 30).
    """
    for ids_key, len_key in (
        (keys.INSTRUCTION, keys.INSTRUCTION_LEN_KEY),
        (keys.SEM_MEMORY, keys.SEM_MEMORY_LEN),
        (keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN),
        (("target", "generation"), ("target", "generation_len")),
    ):
        if ids_key in batch.keys(True, True):
            width = max(1, int(batch.get(len_key).max()))
            batch.set(ids_key, batch.get(ids_key)[:, :width].contiguous())
    return batch
