"""World-action MoT (paper Sec. 3.4, Fig. "attention masks" (b)): masking, streams, gradients."""

from __future__ import annotations

import dataclasses

import pytest
import torch

from cogwam_rl.model_config import ModelConfig
from cogwam_rl.world_action import WorldActionMoT

CFG = ModelConfig(
    d_model=32,
    world_width=16,
    action_width=32,
    mot_layers=2,
    mot_heads=2,
    mot_head_dim=8,
    horizon=5,
    n_world_queries=4,
    teacher_dim=6,
)
B, NZ, NF = 3, 7, 14


def make_model(cfg: ModelConfig = CFG, seed: int = 0) -> WorldActionMoT:
    torch.manual_seed(seed)
    return WorldActionMoT(cfg).eval()


def make_inputs(seed: int = 1) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    return {
        "context": torch.randn(B, NZ, CFG.d_model, generator=g),
        "action_cond": torch.randn(B, CFG.horizon, CFG.d_model, generator=g),
        "action_tokens": torch.randn(B, CFG.horizon, CFG.action_dim, generator=g),
        "tau_a": torch.rand(B, generator=g),
        "world_cond": torch.randn(B, CFG.n_world_queries, CFG.d_model, generator=g),
        "world_tokens": torch.randn(B, NF, CFG.teacher_dim, generator=g),
        "tau_w": torch.rand(B, generator=g),
    }


def perturbed(inputs: dict[str, torch.Tensor], key: str) -> dict[str, torch.Tensor]:
    out = dict(inputs)
    out[key] = inputs[key] + torch.randn_like(inputs[key])
    return out


def test_shapes_and_parameter_groups():
    model = make_model()
    world, action = model(**make_inputs())
    assert world.shape == (B, NF, CFG.teacher_dim)
    assert action.shape == (B, CFG.horizon, CFG.action_dim)
    counts = model.num_parameters()
    assert set(counts) == {"context", "world", "action"}
    assert sum(counts.values()) == sum(p.numel() for p in model.parameters())
    assert 0 < counts["world"] < counts["action"]  # world stream narrower (App. A)
    # every group has its own parameters: no tensor is shared between groups
    ids = [{id(p) for p in m.parameters()} for m in (model.context, model.world, model.action)]
    assert not (ids[0] & ids[1] or ids[0] & ids[2] or ids[1] & ids[2])
    # a shorter chunk uses the first learned positions
    inputs = make_inputs()
    inputs["action_tokens"] = inputs["action_tokens"][:, :3]
    assert model(**inputs)[1].shape == (B, 3, CFG.action_dim)


@pytest.mark.parametrize("key", ["world_tokens", "world_cond", "tau_w"])
def test_world_inputs_never_reach_action_stream(key):
    model = make_model()
    inputs = make_inputs()
    with torch.no_grad():
        world0, action0 = model(**inputs)
        world1, action1 = model(**perturbed(inputs, key))
    assert torch.equal(action0, action1)  # bit for bit: masked keys contribute exactly zero
    assert not torch.allclose(world0, world1)


@pytest.mark.parametrize("key", ["action_tokens", "action_cond", "tau_a"])
def test_action_inputs_never_reach_world_stream(key):
    model = make_model()
    inputs = make_inputs()
    with torch.no_grad():
        world0, action0 = model(**inputs)
        world1, action1 = model(**perturbed(inputs, key))
    assert torch.equal(world0, world1)
    assert not torch.allclose(action0, action1)


def test_context_reaches_both_streams():
    model = make_model()
    inputs = make_inputs()
    with torch.no_grad():
        world0, action0 = model(**inputs)
        world1, action1 = model(**perturbed(inputs, "context"))
    assert not torch.allclose(world0, world1) and not torch.allclose(action0, action1)


def test_action_output_same_without_world_stream():
    model = make_model()
    inputs = make_inputs()
    with torch.no_grad():
        _, with_world = model(**inputs)
        world, without = model(
            inputs["context"], inputs["action_cond"], inputs["action_tokens"], inputs["tau_a"]
        )
    assert world is None
    torch.testing.assert_close(without, with_world, rtol=0, atol=1e-5)


def test_masked_context_tokens_change_nothing():
    model = make_model()
    inputs = make_inputs()
    mask = torch.ones(B, NZ, dtype=torch.bool)
    mask[:, -2:] = False
    mask[1, 0] = False
    changed = dict(inputs)
    context = inputs["context"].clone()
    context[:, -2:] += 10.0
    context[1, 0] -= 3.0
    changed["context"] = context
    with torch.no_grad():
        world0, action0 = model(**inputs, context_mask=mask)
        world1, action1 = model(**changed, context_mask=mask)
        _, action_unmasked = model(**changed)
    assert torch.equal(world0, world1) and torch.equal(action0, action1)
    assert not torch.allclose(action0, action_unmasked)  # the same change matters when not masked
    # an all-padded context is still finite (streams attend to their own rows only)
    with torch.no_grad():
        world2, action2 = model(**inputs, context_mask=torch.zeros(B, NZ, dtype=torch.bool))
    assert torch.isfinite(world2).all() and torch.isfinite(action2).all()


def _grads(module: torch.nn.Module) -> list[torch.Tensor | None]:
    return [p.grad for p in module.parameters()]


def _is_zero(grad: torch.Tensor | None) -> bool:
    return grad is None or bool(torch.all(grad == 0))


def test_world_loss_sends_no_gradient_into_action_stream():
    model = make_model()
    world, _ = model(**make_inputs())
    world.square().sum().backward()
    assert all(_is_zero(g) for g in _grads(model.action))
    assert all(not _is_zero(g) for g in _grads(model.world))  # every world parameter is used
    assert any(not _is_zero(g) for g in _grads(model.context))  # shared visual anchor


def test_action_loss_sends_no_gradient_into_world_stream():
    model = make_model()
    _, action = model(**make_inputs())
    action.square().sum().backward()
    assert all(_is_zero(g) for g in _grads(model.world))
    assert all(not _is_zero(g) for g in _grads(model.action))
    assert all(not _is_zero(g) for g in _grads(model.context))


def test_input_gradients_respect_the_mask():
    model = make_model()
    inputs = {k: v.clone().requires_grad_(True) for k, v in make_inputs().items()}
    _, action = model(**inputs)
    action.sum().backward()
    assert _is_zero(inputs["world_tokens"].grad) and _is_zero(inputs["world_cond"].grad)
    assert not _is_zero(inputs["action_tokens"].grad) and not _is_zero(inputs["context"].grad)


def test_deterministic_given_seed():
    inputs = make_inputs()
    with torch.no_grad():
        w0, a0 = make_model(seed=3)(**inputs)
        w1, a1 = make_model(seed=3)(**inputs)
        w2, _ = make_model(seed=4)(**inputs)
    assert torch.equal(w0, w1) and torch.equal(a0, a1)
    assert not torch.allclose(w0, w2)


def test_action_only_ablation():
    cfg = dataclasses.replace(CFG, world=False)
    model = make_model(cfg)
    assert model.world is None and model.num_parameters()["world"] == 0
    inputs = make_inputs()
    world, action = model(inputs["context"], inputs["action_cond"], inputs["action_tokens"], inputs["tau_a"])
    assert world is None and action.shape == (B, CFG.horizon, CFG.action_dim)
    with pytest.raises(ValueError):
        model(**inputs)
    with pytest.raises(ValueError):
        make_model()(**{k: v for k, v in inputs.items() if k != "tau_w"})
