"""``cogwam-rl graft``: a checkpoint made of one run's semantic path and another run's action stream."""

from __future__ import annotations

import json

import pytest
import torch

from cogwam_rl import keys
from cogwam_rl.checkpoint import load_checkpoint
from cogwam_rl.cli import main
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.graft import SEMANTIC_PATH, graft_semantic_path
from cogwam_rl.policy import load_policy, make_policy, save_policy


@pytest.fixture(scope="module")
def env():
    return make_torchrl_env("sequence_press")


@pytest.fixture
def sources(env, tmp_path):
    """Two separate_semantic checkpoints drawn from different seeds (every tensor differs)."""
    paths = {}
    for name, seed in (("sem", 1), ("act", 2)):
        policy = make_policy(
            env, "tiny", gate="event", seed=seed, separate_semantic=True, relative_slots=True
        )
        paths[name] = save_policy(policy, tmp_path / name, extra={"config": {"seed": seed}})
    return paths


def test_the_graft_decides_like_the_semantic_source_and_acts_like_the_action_source(env, sources, tmp_path):
    record = graft_semantic_path(sources["sem"], sources["act"], tmp_path / "graft")
    sem_w, *_ = load_checkpoint(sources["sem"])
    act_w, *_ = load_checkpoint(sources["act"])
    weights, cfg, _, _, meta = load_checkpoint(tmp_path / "graft")
    moved = [k for k in weights if k.startswith(SEMANTIC_PATH)]
    assert record["semantic_tensors"] == len(moved) > 0 and record["action_tensors"] == len(weights) - len(
        moved
    )
    for k, v in weights.items():
        assert torch.equal(v, sem_w[k] if k.startswith(SEMANTIC_PATH) else act_w[k]), k
    assert not torch.equal(
        sem_w["sem_planner.decision_head.linear.weight"], act_w["sem_planner.decision_head.linear.weight"]
    )
    assert meta["extra"]["graft"]["semantic_config"] == {"seed": 1} and meta["extra"]["config"] == {"seed": 2}
    assert meta["gate"] == "event" and cfg.separate_semantic
    # behaviour: the gate's logits are the semantic source's, the KEEP-step actions the action source's
    graft = load_policy(tmp_path / "graft", gate="never", seed=3)
    sem, act = (load_policy(sources[n], gate="never", seed=3) for n in ("sem", "act"))
    td = env.reset().unsqueeze(0)
    logits = graft.decide(td.clone()).gate_input.logits
    torch.testing.assert_close(logits, sem.decide(td.clone()).gate_input.logits)
    assert not torch.allclose(logits, act.decide(td.clone()).gate_input.logits)
    actions = graft(td.clone())[keys.ACTION]
    assert torch.equal(actions, act(td.clone())[keys.ACTION])
    assert not torch.equal(actions, sem(td.clone())[keys.ACTION])


def test_bad_sources_and_outputs_are_refused_with_the_reason(env, sources, tmp_path):
    plain = save_policy(make_policy(env, "tiny", seed=1, relative_slots=True), tmp_path / "plain")
    with pytest.raises(ValueError, match="is not a model.separate_semantic=true checkpoint"):
        graft_semantic_path(plain, sources["act"], tmp_path / "out")
    other = make_policy(env, "tiny", seed=1, separate_semantic=True)  # relative_slots off
    save_policy(other, tmp_path / "other")
    with pytest.raises(ValueError, match="model.relative_slots: semantic False vs action True"):
        graft_semantic_path(tmp_path / "other", sources["act"], tmp_path / "out")
    stats = make_policy(env, "tiny", seed=1, separate_semantic=True, relative_slots=True)
    n = stats.model.sem_encoder.state_encoder.state_mean.shape[-1]
    stats.model.set_state_normalization(torch.full((n,), 0.5), torch.full((n,), 2.0))
    save_policy(stats, tmp_path / "stats")
    with pytest.raises(
        ValueError, match="normalisation statistics differ .*sem_encoder.state_encoder.state_mean"
    ):
        graft_semantic_path(tmp_path / "stats", sources["act"], tmp_path / "out")
    with pytest.raises(ValueError, match="is one of the sources"):
        graft_semantic_path(sources["sem"], sources["act"], sources["act"])
    graft_semantic_path(sources["sem"], sources["act"], tmp_path / "out")
    with pytest.raises(ValueError, match="already holds a checkpoint; pass overwrite=true"):
        graft_semantic_path(sources["act"], sources["sem"], tmp_path / "out")
    graft_semantic_path(sources["act"], sources["sem"], tmp_path / "out", overwrite=True)
    meta = json.loads((tmp_path / "out" / "policy.json").read_text())
    assert meta["extra"]["graft"]["semantic"].endswith("act")
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        graft_semantic_path(tmp_path / "missing", sources["act"], tmp_path / "out2")


def test_graft_command(sources, tmp_path, capsys):
    out = tmp_path / "cli"
    assert main(["graft", f"semantic={sources['sem']}", f"action={sources['act']}", f"out={out}"]) == 0
    assert "semantic-path tensors from" in capsys.readouterr().out
    assert (out / "model.safetensors").is_file()
    assert main(["graft", f"semantic={sources['sem']}", f"out={tmp_path / 'x'}"]) == 2
    assert "graft needs semantic=<checkpoint> and action=<checkpoint>" in capsys.readouterr().err
