"""Progressive semantic conditioning (scheduled sampling, paper Sec. 3.5).

With probability ``rho_k`` a physical sample conditions the world and action branches on the planner's
own Semantic State ``S^_t`` instead of the annotation ``S*_t``. ``S^_t`` is what inference would produce
from the annotated previous state ``S*_{t-}``:

- ``mode="greedy"`` (default, exact): the decision head reads ``[Z_t | instruction | S*_{t-} | slot]``;
  on UPDATE (``P(UPDATE) >= decision_threshold``) the planner greedily decodes ``Memory Add: ...
  Current Subtask: ...`` (at most ``max_new_tokens``) and the output is applied like the policy does
  (:func:`cogwam_rl.semantic_state.apply_generations`); on KEEP ``S^_t = S*_{t-}``.
- ``mode="teacher_forced"`` (cheaper approximation, documented as such): the generation is the argmax of
  one teacher-forced forward over the *annotated* target, i.e. each token is predicted from the correct
  prefix; it over-estimates the quality of a free-running decode.

Nothing here is differentiated: the semantic head stays supervised by the annotation (``semantic_losses``).
"""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from cogwam_rl import keys
from cogwam_rl.dataset import DemoDataset
from cogwam_rl.device import module_device
from cogwam_rl.policy import CogWAMModel
from cogwam_rl.semantic_state import apply_generations

from .objective import semantic_path_cache, trim_padding

MODES = ("greedy", "teacher_forced")
SEM_ORDER = (keys.SEM_MEMORY, keys.SEM_MEMORY_LEN, keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN)


@torch.no_grad()
def predicted_states(
    model: CogWAMModel, data: DemoDataset, idx: torch.Tensor, mode: str = "greedy"
) -> tuple[tuple[torch.Tensor, ...], dict[str, float]]:
    """``S^_t`` for frames ``idx`` of ``data`` and a few statistics.

    Returns:
        ``((memory [R, Lm], memory_len [R], subtask [R, Ls], subtask_len [R]), stats)`` with ``stats`` =
        ``{"update_share": ..., "parse_fail": ..., "subtask_match": ...}`` (the share of rows whose
        predicted subtask equals the annotated ``S*_t``'s).
    """
    if mode not in MODES:
        raise ValueError(f"unknown scheduled-sampling mode {mode!r}; valid: {', '.join(MODES)}")
    was_training = model.training
    model.eval()
    try:
        sem = data.semantic_at(idx)  # on the CPU; the model's inputs go to its device
        prev = tuple(sem.get(k) for k in SEM_ORDER)  # full width, as the policy carries it
        inputs = trim_padding(sem.clone()).to(module_device(model))
        planner = model.semantic_planner
        cache = semantic_path_cache(model, inputs)
        logits, _ = planner.decide(cache)
        update = (torch.softmax(logits.float(), -1)[:, 1] >= model.cfg.decision_threshold).cpu()
        rows = torch.nonzero(update).squeeze(-1)
        if len(rows) == 0:
            new, fail = tuple(x.clone() for x in prev), torch.zeros(len(idx))
        else:
            dev = logits.device
            if mode == "greedy":
                ids, lens = planner.generate(cache, rows=update.to(dev))
            else:
                target = sem.get(("target", "generation"))[rows].to(dev)
                t_len = sem.get(("target", "generation_len"))[rows].to(dev)
                out = planner.teacher_forced_logits(cache.select(update), target, t_len)
                pred = out.argmax(-1)
                beyond = torch.arange(pred.shape[1], device=pred.device)[None] > t_len[:, None]
                pred = pred.masked_fill(beyond, planner.pad_id)
                ids, lens = _cut_at_eos(pred, planner.eos_id, planner.pad_id)
            new, _, _, fail = apply_generations(data.tokenizer, rows, ids.cpu(), lens.cpu(), prev)
    finally:
        model.train(was_training)
    true_sub = data.td.get(("text", "subtask"))[idx]
    stats = {
        "update_share": float(update.float().mean()),
        "parse_fail": float(fail.float().sum() / max(1, int(update.sum()))),
        "subtask_match": float((new[2] == true_sub).all(-1).float().mean()),
    }
    return new, stats


def _cut_at_eos(ids: torch.Tensor, eos: int, pad: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Pads everything from the first ``eos`` on; lengths = tokens up to and including it."""
    is_eos = ids == eos
    after = torch.cumsum(is_eos.long(), dim=1) > 0
    out = ids.masked_fill(after, pad)
    first = torch.where(is_eos.any(1), is_eos.float().argmax(1) + 1, torch.full_like(ids[:, 0], ids.shape[1]))
    return out, first


def condition_on_predictions(
    model: CogWAMModel,
    data: DemoDataset,
    batch: TensorDictBase,
    rho: float,
    generator: torch.Generator,
    mode: str = "greedy",
) -> dict[str, float]:
    """Replaces the annotated ``keys.SEM_*`` of a share ``rho`` of a physical batch (rows drawn with
    ``generator``) with predicted states, in place. Returns the rows' share and :func:`predicted_states`
    statistics (empty when no row is drawn)."""
    if rho <= 0.0:
        return {}
    pick = torch.rand(batch.batch_size[0], generator=generator) < rho
    if not pick.any():
        return {"ss_share": 0.0}
    rows = torch.nonzero(pick).squeeze(-1)
    new, stats = predicted_states(model, data, batch.get("index")[rows], mode)
    for key, value in zip(SEM_ORDER, new, strict=True):
        full = batch.get(key).clone()
        full[rows] = value.to(full)
        batch.set(key, full)
    return {"ss_share": float(pick.float().mean()), **{f"ss_{k}": v for k, v in stats.items()}}
