"""The main job end to end at toy size: demos -> two pretraining runs -> evaluation -> comparison."""

from __future__ import annotations

import json

from cogwam_rl.algos.quickstart import QuickstartConfig, run


def test_quickstart_runs_every_stage_and_reuses_its_work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # demonstrations are generated under ./data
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
    meta = json.loads((out / "no_state" / "checkpoint" / "policy.json").read_text())
    assert meta["model"]["semantic"] is False
    again = run(cfg, progress=False)  # everything is reused: same numbers
    assert again["metrics"] == summary["metrics"]
