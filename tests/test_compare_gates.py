"""``compare-gates``: row parsing, one table over the same seeds with paired intervals, cache re-use, the
plots, and learned gates (``ppo_gate`` checkpoint, ``sb3:<path>``, ``saved``) as rows."""

from __future__ import annotations

import json

import pytest

from cogwam_rl.algos.compare_gates import CompareGatesConfig, compare_gates, parse_rows
from cogwam_rl.cli import main
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.gate_net import GateNet, save_gate_net
from cogwam_rl.policy import make_policy, save_policy

TASK = "sequence_press"


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("runs")
    env = make_torchrl_env(TASK)
    policy = make_policy(env, "tiny", gate="event")
    save_policy(policy, root / "pre" / "checkpoint")
    save_policy(make_policy(env, "tiny", semantic=False), root / "no_state" / "checkpoint")
    net = GateNet([policy.cfg.d_model, 2])
    save_gate_net(root / "gate", net)
    return root


def test_rows_cross_plain_specs_with_checkpoints_and_keep_pinned_ones():
    rows = parse_rows(["runs/a", "runs/b/checkpoint"], ["sync", "mine=event@runs/c", "oracle@d"])
    assert [(r.label, r.spec, r.checkpoint) for r in rows] == [
        ("sync@a", "sync", "runs/a"),
        ("sync@b", "sync", "runs/b/checkpoint"),
        ("mine", "event", "runs/c"),
        ("oracle@d", "oracle", "d"),
    ]
    assert [r.label for r in parse_rows(["x"], ["sb3:some/path", "async:3"])] == ["sb3:some/path", "async:3"]
    with pytest.raises(ValueError, match="distinct"):
        parse_rows(["x"], ["sync", "sync"])
    with pytest.raises(ValueError, match="no gate spec"):
        parse_rows(["x"], ["=@x"])


def test_compare_gates_table_plots_and_cache(runs, tmp_path, monkeypatch):
    pre = str(runs / "pre")
    cfg = CompareGatesConfig(
        checkpoints=[pre],
        gates=[
            "sync",
            "async:3",
            "event",
            "oracle",
            f"sb3:{runs / 'gate'}",
            f"no_state=sync@{runs / 'no_state'}",
        ],
        tasks=[TASK],
        episodes=2,
        workers=1,
        processes=1,
        max_steps=40,
        cache=str(tmp_path / "cache"),
        n_boot=200,
        out=str(tmp_path / "cmp"),
    )
    result = compare_gates(cfg, progress=False)
    out = tmp_path / "cmp"
    data = json.loads((out / "compare.json").read_text())
    assert data["baseline"] == "event"
    labels = [r["label"] for r in data["rows"]]
    assert labels == ["sync", "async:3", "event", "oracle", f"sb3:{runs / 'gate'}", "no_state"]
    by = {r["label"]: r for r in data["rows"]}
    # sync regenerates at every decision, async:3 at every third (the first forced)
    assert by["sync"]["overall"]["regen_per_episode"] == by["sync"]["overall"]["steps_per_episode"] == 4
    assert by["async:3"]["overall"]["regen_per_episode"] == 2
    assert by["event"]["vs_baseline"] == {}
    assert set(by["sync"]["vs_baseline"]) == {"success", "ssr", "regen"}
    assert by["sync"]["vs_baseline"]["regen"]["mean"] == pytest.approx(
        4 - by["event"]["overall"]["regen_per_episode"]
    )
    assert by["no_state"]["semantic"] is False and "regen" not in by["no_state"]["vs_baseline"]
    md = (out / "compare.md").read_text()
    assert "| event |" in md and "baseline" in md and "SR / SSR per task" in md
    for f in ("plots/bars.png", "plots/frontier.png", f"timelines/{TASK}_std_3000000.png"):
        assert (out / f).is_file(), f
    # a second run re-uses every cached episode
    from cogwam_rl.algos.eval import evaluation

    def fail(policy, task, variant, seeds, **k):
        if seeds:
            raise AssertionError(f"episodes {seeds} were rolled out again")
        return []

    monkeypatch.setattr(evaluation, "run_episodes", fail)
    again = compare_gates(cfg, progress=False)
    assert [r["overall"] for r in again["rows"]] == [r["overall"] for r in result["rows"]]


def test_compare_gates_command_line_and_saved_gate(runs, tmp_path, capsys):
    rc = main(
        [
            "--no-progress",
            "compare-gates",
            f"checkpoints=[{runs / 'pre'}]",
            "gates=[event,saved]",
            f"tasks=[{TASK}]",
            "episodes=1",
            "workers=1",
            "processes=2",
            "max_steps=20",
            "n_boot=50",
            f"cache={tmp_path / 'cache'}",
            f"out={tmp_path / 'cmp'}",
        ]
    )
    assert rc == 0
    assert "| saved |" in capsys.readouterr().out
    rows = json.loads((tmp_path / "cmp" / "compare.json").read_text())["rows"]
    assert rows[1]["gate"] == "event"  # the checkpoint's saved gate
    untimed = [{k: v for k, v in r["overall"].items() if not k.endswith("_ms")} for r in rows]
    assert untimed[0] == untimed[1]  # the same gate: the same episodes (timings differ between processes)


def test_missing_checkpoint_and_bad_baseline_are_named(runs, tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere"):
        compare_gates(
            CompareGatesConfig(checkpoints=["nowhere"], tasks=[TASK], out=str(tmp_path)), progress=False
        )
    with pytest.raises(ValueError, match="baseline"):
        compare_gates(
            CompareGatesConfig(
                checkpoints=[str(runs / "pre")], baseline="nope", tasks=[TASK], out=str(tmp_path)
            ),
            progress=False,
        )
