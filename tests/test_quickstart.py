"""The main job end to end at toy size: demos -> two pretraining runs -> evaluation -> comparison."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest
import yaml

import cogwam_rl.algos.quickstart as quickstart
from cogwam_rl.algos.quickstart import QuickstartConfig, run


def test_quickstart_runs_every_stage_and_reuses_its_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # demonstrations are generated under ./data
    loaded = []  # the sampler noise of every policy the quickstart evaluates

    def recording_load_policy(*args, **kwargs):
        policy = real_load_policy(*args, **kwargs)
        loaded.append(policy.noise_scale)
        return policy

    real_load_policy = quickstart.load_policy
    monkeypatch.setattr(quickstart, "load_policy", recording_load_policy)
    cfg = QuickstartConfig(
        out=str(tmp_path / "qs"),
        model="tiny",
        steps=4,
        batch_size=4,
        demo_episodes=2,
        episodes=2,
        workers=2,
        max_steps=30,
        video=False,
        gates=["sync", "event"],
        train_seed=3,
        noise_scale=0.0,
    )
    summary = run(cfg, progress=False)
    out = tmp_path / "qs"
    for name in ("metrics.json", "compare.md", "plots/success.png", "cogwam/checkpoint/model.safetensors"):
        assert (out / name).is_file(), name
    assert (out / "no_state" / "checkpoint" / "policy.json").is_file()
    assert set(summary["metrics"]) == {"cogwam sync", "cogwam event", "no_state"}
    assert any(p.endswith(".png") and "timelines" in p for p in summary["media"])
    md = (out / "compare.md").read_text()
    assert "no_state" in md and "baseline" in md
    assert "training seed 3, sampler noise x0" in md.splitlines()[0]
    assert loaded == [0.0, 0.0, 0.0]  # sync, event and the baseline, all at the asked noise
    for name in ("cogwam", "no_state"):
        assert yaml.safe_load((out / name / "config.yaml").read_text())["seed"] == 3
    meta = json.loads((out / "no_state" / "checkpoint" / "policy.json").read_text())
    assert meta["model"]["semantic"] is False
    again = run(cfg, progress=False)  # everything is reused: same numbers
    assert again["metrics"] == summary["metrics"]
    with pytest.raises(ValueError, match=r"another recipe.*seed: checkpoint 3 vs now 4"):
        run(replace(cfg, train_seed=4), progress=False)  # not the models of seed 3 under seed 4's name


def test_quickstart_rejects_a_negative_noise_scale(tmp_path):
    with pytest.raises(ValueError, match="noise_scale must be >= 0"):
        run(QuickstartConfig(out=str(tmp_path / "qs"), noise_scale=-0.5), progress=False)
