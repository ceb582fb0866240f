"""``device=`` of pretrain, validate, evaluate, quickstart and bench train: device names are checked before
any work with errors that name the problem; on a CUDA machine, a run draws the same batches as on the CPU,
ends close to it, and resumes across devices (those tests are skipped without a GPU)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
import torch
from pretrain_helpers import tiny_pretrain_config
from safetensors.torch import load_file

from cogwam_rl.algos.bc import PretrainConfig, train
from cogwam_rl.algos.bc.validate_checkpoint import ValidateConfig, validate_checkpoint
from cogwam_rl.cli import main
from cogwam_rl.device import module_device, resolve_device
from cogwam_rl.envs.demos import DemosConfig, make_demos

CUDA = torch.cuda.is_available()
needs_cuda = pytest.mark.skipif(not CUDA, reason="needs a CUDA GPU")


@pytest.mark.parametrize(
    "name, message",
    [
        ("gpu", "device='gpu' is not a device name"),
        ("", "device='' is not a device name"),
        ("xla", "unsupported device type 'xla'"),
    ],
)
def test_resolve_device_names_what_is_wrong(name, message):
    with pytest.raises(ValueError, match=message):
        resolve_device(name)


def test_resolve_device_accepts_the_cpu_and_refuses_an_absent_gpu():
    assert resolve_device("cpu") == torch.device("cpu")
    if not CUDA:
        with pytest.raises(ValueError, match="device='cuda': no CUDA GPU is usable here"):
            resolve_device("cuda")
    else:
        count = torch.cuda.device_count()
        with pytest.raises(ValueError, match=f"only {count} CUDA device"):
            resolve_device(f"cuda:{count}")


def test_module_device_follows_the_parameters():
    assert module_device(torch.nn.Linear(2, 2)) == torch.device("cpu")
    assert module_device(torch.nn.ReLU()) == torch.device("cpu")  # no parameters


def test_pretrain_refuses_a_bad_device_before_any_work(tmp_path):
    out = tmp_path / "run"
    cfg = PretrainConfig(data=[str(tmp_path / "no_data")], device="gpu", out=str(out))
    with pytest.raises(ValueError, match="device='gpu'"):  # not the missing data: the device comes first
        train(cfg, progress=False)
    assert not out.exists()


@pytest.mark.parametrize("command", ["pretrain", "validate", "evaluate", "quickstart"])
def test_every_command_with_a_device_exits_2_naming_a_bad_one(command, tmp_path, capsys):
    args = [f"out={tmp_path / 'out'}", "device=gpu"]
    if command in ("validate", "evaluate"):
        args.append(f"checkpoint={tmp_path}")  # not a checkpoint either: the device is checked first
    assert main([command, *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"cogwam-rl {command}: error: ") and "device='gpu'" in err
    assert not (tmp_path / "out").exists()


# -- on a CUDA machine --------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("device_demos")
    make_demos(
        DemosConfig(tasks=["sequence_press"], episodes=4, workers=1, val_fraction=0.25, out=str(out)), False
    )
    return out


def _cfg(folder: Path, out: Path, **kw) -> PretrainConfig:
    # scheduled sampling from the first step, so that the greedy decode runs on the device too
    return tiny_pretrain_config(folder, out, **({"name": "d", "log_every": 1, "rho": [[0.0, 0.5]]} | kw))


def _history(out: Path) -> list[dict]:
    return [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]


def _weights(out: Path) -> dict[str, torch.Tensor]:
    return load_file(str(out / "checkpoint" / "model.safetensors"))


@needs_cuda
def test_a_cuda_run_draws_what_the_cpu_run_draws_and_ends_close_to_it(folder, tmp_path):
    train(_cfg(folder, tmp_path / "cpu"), progress=False)
    summary = train(_cfg(folder, tmp_path / "cuda", device="cuda"), progress=False)
    cpu, gpu = _history(tmp_path / "cpu"), _history(tmp_path / "cuda")
    assert [r["ss_share"] for r in cpu] == [r["ss_share"] for r in gpu]  # same CPU generator draws
    assert gpu[0]["total"] == pytest.approx(cpu[0]["total"], rel=1e-3)  # same weights, batch and noise
    a, b = _weights(tmp_path / "cpu"), _weights(tmp_path / "cuda")
    assert a.keys() == b.keys() and all(v.device.type == "cpu" for v in b.values())
    assert all(torch.allclose(a[k], b[k], atol=1e-3, rtol=1e-2) for k in a)
    assert summary["validation"]  # validation ran on the device too


@needs_cuda
def test_a_run_checkpointed_on_the_cpu_resumes_on_cuda(folder, tmp_path):
    train(_cfg(folder, tmp_path / "ref"), progress=False)
    train(_cfg(folder, tmp_path / "moved"), progress=False)
    shutil.rmtree(tmp_path / "moved" / "checkpoints" / "step_8")  # keep step 4, then resume it on the GPU
    summary = train(_cfg(folder, tmp_path / "moved", device="cuda", resume=True), progress=False)
    assert summary["resumed_from"] == 4
    a, b = _weights(tmp_path / "ref"), _weights(tmp_path / "moved")
    assert all(torch.allclose(a[k], b[k], atol=1e-3, rtol=1e-2) for k in a)


@needs_cuda
def test_validate_on_cuda_matches_the_cpu(folder, tmp_path):
    train(_cfg(folder, tmp_path / "run", steps=4), progress=False)
    rows = {}
    for device in ("cpu", "cuda"):
        cfg = ValidateConfig(
            checkpoint=str(tmp_path / "run"),
            frames=8,
            decision_points=16,
            generations=4,
            batch_size=8,
            device=device,
        )
        rows[device] = validate_checkpoint(cfg, progress=False)["rows"]
    for r_cpu, r_gpu in zip(rows["cpu"], rows["cuda"], strict=True):
        assert r_cpu["decision_f1"] == pytest.approx(r_gpu["decision_f1"], abs=0.05)
        assert r_cpu["action_mse"] == pytest.approx(r_gpu["action_mse"], rel=0.05)
