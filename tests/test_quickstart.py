"""The main job end to end at toy size: demos -> two pretraining runs -> evaluation -> comparison."""

from __future__ import annotations

import json
import shutil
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
    # every episode came from the two evaluation processes (the baseline's while CogWAM trained)
    assert all(t["episodes_run"] == 0 and t["episodes_cached"] == 2 for t in summary["timing"].values())
    assert set(summary["seconds"]) == {"demos", "pretrain", "evaluate", "report", "total"}
    again = run(cfg, progress=False)  # everything is reused: same numbers
    assert again["metrics"] == summary["metrics"]
    # the same models evaluated in this process alone give the same records
    alone = tmp_path / "alone"
    for name in ("cogwam", "no_state"):
        shutil.copytree(out / name, alone / name)
    sequential = run(replace(cfg, out=str(alone), parallel_eval=False), progress=False)
    assert all(t["episodes_run"] == 2 for t in sequential["timing"].values())
    assert _outcomes(sequential["metrics"]) == _outcomes(summary["metrics"])
    with pytest.raises(ValueError, match=r"another recipe.*seed: checkpoint 3 vs now 4"):
        run(replace(cfg, train_seed=4), progress=False)  # not the models of seed 3 under seed 4's name


def _outcomes(metrics: dict) -> dict:
    """The metrics without the measured latencies (wall-clock: they differ from run to run)."""
    timed = {"decide_ms", "generate_ms", "act_ms", "latency_ms"}
    out = {}
    for name, m in metrics.items():
        groups = {"overall": m["overall"], **m["groups"]}
        out[name] = {g: {k: v for k, v in row.items() if k not in timed} for g, row in groups.items()}
    assert all("sr" in row and "delay_ms" in row for rows in out.values() for row in rows.values())
    return out


def test_quickstart_rejects_a_negative_noise_scale(tmp_path):
    with pytest.raises(ValueError, match="noise_scale must be >= 0"):
        run(QuickstartConfig(out=str(tmp_path / "qs"), noise_scale=-0.5), progress=False)
