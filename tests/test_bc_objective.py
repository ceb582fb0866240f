"""The joint imitation objective on a tiny real dataset and model: finite parts, gradients where they
belong, and a loss that goes down when fitting a fixed batch."""

from __future__ import annotations

import pytest
import torch

from cogwam_rl.algos.bc import ObjectiveConfig, physical_losses, semantic_losses, total_loss
from cogwam_rl.dataset import DemoDataset
from cogwam_rl.envs.demos import DemosConfig, make_demos
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.policy import make_policy


@pytest.fixture(scope="module")
def data(tmp_path_factory):
    out = tmp_path_factory.mktemp("bc")
    make_demos(
        DemosConfig(tasks=["handover"], episodes=3, workers=1, val_fraction=0.0, out=str(out)), progress=False
    )
    ds = DemoDataset(out, "train")
    gen = torch.Generator().manual_seed(0)
    return ds.physical_batch(16, generator=gen), ds.semantic_batch(generator=gen)


@pytest.fixture()
def model():
    env = make_torchrl_env("handover")
    net = make_policy(env, "tiny").model
    net.train()
    return net


def test_parts_are_finite_and_weighted_as_the_paper(data, model):
    loss, parts = total_loss(model, *data, ObjectiveConfig(), torch.Generator().manual_seed(1))
    assert set(parts) == {"action", "world", "decision", "generation", "total"}
    assert all(torch.isfinite(torch.tensor(v)) for v in parts.values())
    expected = parts["action"] + 1.0 * parts["world"] + 0.005 * (parts["decision"] + parts["generation"])
    assert parts["total"] == pytest.approx(expected, rel=1e-5)


def test_gradients_reach_the_trainable_parts_and_not_the_teacher(data, model):
    loss, _ = total_loss(model, *data, ObjectiveConfig(lambda_sem=1.0), torch.Generator().manual_seed(2))
    loss.backward()
    for name in ("encoder", "planner", "mot"):
        grads = [p.grad for p in getattr(model, name).parameters() if p.grad is not None]
        assert grads and sum(float(g.abs().sum()) for g in grads) > 0, name
    assert all(p.grad is None for p in model.teacher.parameters())


def test_fitting_a_fixed_batch_lowers_every_part(data, model):
    physical, semantic = data
    opt = torch.optim.AdamW(model.parameters(), lr=3e-3)
    cfg = ObjectiveConfig(lambda_sem=1.0, gen_on_keep=1.0)

    def evaluate():
        with torch.no_grad():
            phys = physical_losses(model, physical, torch.Generator().manual_seed(9))
            sem = semantic_losses(model, semantic, cfg, torch.Generator().manual_seed(9))
        return {k: float(v) for k, v in {**phys, **sem}.items()}

    before = evaluate()
    for step in range(40):
        loss, _ = total_loss(model, physical, semantic, cfg, torch.Generator().manual_seed(step))
        opt.zero_grad()
        loss.backward()
        opt.step()
    after = evaluate()
    for key in ("action", "decision", "generation"):
        assert after[key] < 0.8 * before[key], (key, before[key], after[key])


def test_a_separate_semantic_path_splits_the_gradients(data):
    """``separate_semantic``: L_action + L_world train the action path only, L_sem the semantic path only."""
    model = make_policy(make_torchrl_env("handover"), "tiny", separate_semantic=True).model
    model.train()
    physical, semantic = data

    def reached(module):
        return sum(float(p.grad.abs().sum()) for p in module.parameters() if p.grad is not None)

    phys = physical_losses(model, physical, torch.Generator().manual_seed(3))
    (phys["action"] + phys["world"]).backward()
    assert min(reached(model.encoder), reached(model.planner), reached(model.mot)) > 0
    assert reached(model.sem_encoder) == 0 and reached(model.sem_planner) == 0
    model.zero_grad(set_to_none=True)
    sem = semantic_losses(model, semantic, ObjectiveConfig(gen_on_keep=1.0), torch.Generator().manual_seed(3))
    (sem["decision"] + sem["generation"]).backward()
    assert min(reached(model.sem_encoder), reached(model.sem_planner)) > 0
    assert reached(model.encoder) == reached(model.planner) == reached(model.mot) == 0
