"""The command line: config composition, errors, and each subcommand at tiny sizes."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import cogwam_rl.envs as E
from cogwam_rl.cli import main
from cogwam_rl.config import ConfigError, compose
from cogwam_rl.envs.gallery import GalleryConfig


def test_compose_applies_overrides_and_types():
    cfg = compose("gallery", ["size=32", "tasks=[handover]"], GalleryConfig)
    assert isinstance(cfg, GalleryConfig) and cfg.size == 32 and cfg.tasks == ["handover"]


@pytest.mark.parametrize(
    ("override", "message"),
    [("sise=3", "unknown key 'sise'"), ("size=abc", "could not be converted"), ("size", "not key=value")],
)
def test_compose_errors_name_the_problem(override, message):
    with pytest.raises(ConfigError, match=message) as err:
        compose("gallery", [override], GalleryConfig)
    assert "valid keys: tasks, variant, size" in str(err.value)


def test_compose_group_choice_and_plain_field_of_the_same_name():
    """``model=tiny`` picks the config group in ``pretrain`` and sets the plain string in ``quickstart``."""
    from cogwam_rl.algos.bc.config import PretrainConfig
    from cogwam_rl.algos.quickstart import QuickstartConfig

    pre = compose("pretrain", ["model=tiny", "model.semantic=false"], PretrainConfig)
    assert pre.model.name == "tiny" and pre.model.d_model == 64 and pre.model.semantic is False
    quick = compose("quickstart", ["model=tiny", "steps=7", "lr=2e-4"], QuickstartConfig)
    assert (quick.model, quick.steps, quick.lr) == ("tiny", 7, 2e-4)


def test_envs_command_lists_checklists(capsys):
    assert main(["envs"]) == 0
    out = capsys.readouterr().out
    assert "sequence_press" in out and "observe the order:" in out and "left arm: pick up the" in out


def test_gallery_command_writes_pngs(tmp_path):
    assert main(["--no-progress", "gallery", "size=32", "mid_steps=3", f"out={tmp_path}"]) == 0
    names = sorted(p.name for p in tmp_path.glob("*.png"))
    assert "handover.png" in names and "sequence_press_wrist_left.png" in names
    assert len(names) == 4 * len(E.list_tasks())  # 3 cameras + the montage per task


def test_bench_env_command_writes_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    args = [
        "bench",
        "env",
        "tasks=[handover]",
        "raw_steps=200",
        "rounds=1",
        "pixel_steps=5",
        "expert_episodes=1",
        f"out={out}",
    ]
    assert main(args) == 0
    result = json.loads(out.read_text())["tasks"]["handover"]
    assert result["state_steps_per_s"] > 0 and result["pixel_steps_per_s"] > 0
    assert "mj_step/s" in capsys.readouterr().out


def test_bad_override_exits_2(capsys):
    assert main(["gallery", "nope=1"]) == 2
    assert "unknown key 'nope'" in capsys.readouterr().err


def test_a_missing_checkpoint_exits_2_with_a_message_instead_of_a_traceback(tmp_path, capsys):
    for command in ("evaluate", "validate"):
        assert main([command, f"checkpoint={tmp_path / 'nothing'}"]) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"cogwam-rl {command}: error: ") and "no checkpoint" in err


def test_console_script_runs_in_a_subprocess():
    proc = subprocess.run(
        [sys.executable, "-m", "cogwam_rl.cli", "envs", "tasks=[handover]"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    assert "right arm: put the" in proc.stdout
