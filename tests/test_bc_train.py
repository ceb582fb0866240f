"""Imitation pretraining: schedules (known answers), exact padding trim, scheduled sampling, a short real
run with its outputs, resume after SIGKILL (same parameters as an uninterrupted run), corrupt
checkpoints, and multi-folder data."""

from __future__ import annotations

import importlib
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import asdict, replace
from pathlib import Path

import pytest
import torch
from pretrain_helpers import tiny_pretrain_config
from safetensors.torch import load_file

from cogwam_rl.algos.bc import ObjectiveConfig, PretrainConfig, lr_factor, rho_at, semantic_losses, train
from cogwam_rl.algos.bc.objective import physical_losses, trim_padding
from cogwam_rl.algos.bc.sampling import condition_on_predictions
from cogwam_rl.algos.bc.validate import decision_scores, gaussian_reverse_kl
from cogwam_rl.checkpoint import load_checkpoint
from cogwam_rl.dataset import DemoDataset
from cogwam_rl.envs.demos import DemosConfig, make_demos
from cogwam_rl.model_config import ModelConfig
from cogwam_rl.policy import load_model_config, load_policy


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("bc_demos")
    cfg = DemosConfig(tasks=["sequence_press"], episodes=4, workers=1, val_fraction=0.25, out=str(out))
    make_demos(cfg, progress=False)
    return out


_cfg = tiny_pretrain_config


# -- schedules ---------------------------------------------------------------------------------------
def test_rho_follows_the_paper_ramp():
    assert rho_at(0.0) == 0.0
    assert rho_at(0.59) == 0.0
    assert rho_at(0.6) == 0.0
    assert rho_at(0.7) == pytest.approx(0.1)
    assert rho_at(0.8) == pytest.approx(0.2)
    assert rho_at(0.9) == pytest.approx(0.35)
    assert rho_at(1.0) == pytest.approx(0.5)
    assert rho_at(0.5, []) == 0.0
    assert rho_at(0.75, [[0.5, 0.4]]) == pytest.approx(0.4)
    with pytest.raises(ValueError, match="increase"):
        rho_at(0.5, [[0.5, 0.1], [0.4, 0.2]])
    with pytest.raises(ValueError, match="outside"):
        rho_at(0.5, [[0.5, 1.5]])


def test_lr_warms_up_then_follows_a_cosine_to_the_floor():
    assert lr_factor(0, 100, 10, 0.0) == pytest.approx(0.1)
    assert lr_factor(9, 100, 10, 0.0) == pytest.approx(1.0)
    assert lr_factor(10, 100, 10, 0.0) == pytest.approx(1.0)
    assert lr_factor(55, 100, 10, 0.0) == pytest.approx(0.5)  # half way through the cosine
    assert lr_factor(100, 100, 10, 0.01) == pytest.approx(0.01)
    mid = 0.01 + 0.99 * 0.5 * (1 + math.cos(math.pi * 0.2))  # (28 - 10) / 90 of the cosine
    assert lr_factor(28, 100, 10, 0.01) == pytest.approx(mid)


def test_validation_measures_known_answers():
    s = decision_scores(torch.tensor([1, 1, 0, 0, 1]), torch.tensor([1, 0, 1, 0, 1]))
    assert s["decision_precision"] == pytest.approx(2 / 3)
    assert s["decision_recall"] == pytest.approx(2 / 3)
    assert s["decision_f1"] == pytest.approx(2 / 3)
    target = torch.zeros(1, 2, 1)
    mask = torch.ones(1, 2, dtype=torch.bool)
    exact = torch.stack([target - 0.1, target + 0.1])  # mean on target, std 0.1 = sigma: KL 0
    assert gaussian_reverse_kl(exact, target, mask, sigma=0.1) == pytest.approx(0.0, abs=1e-5)
    shifted = exact + 0.1  # mean one sigma off: KL 1/2
    assert gaussian_reverse_kl(shifted, target, mask, sigma=0.1) == pytest.approx(0.5, abs=1e-4)


# -- objective details -------------------------------------------------------------------------------
def _model(ds: DemoDataset, **kw):
    from cogwam_rl.policy import CogWAMModel
    from cogwam_rl.spec import PolicySpec

    spec = PolicySpec(vocab_size=len(ds.tokenizer), vocab_hash=ds.tokenizer.hash)
    torch.manual_seed(0)
    return CogWAMModel(ModelConfig(**kw), spec)


def test_trimming_the_padding_changes_no_loss(folder):
    ds = DemoDataset(folder, "train")
    model = _model(ds)
    batch = ds.physical_batch(6, generator=torch.Generator().manual_seed(1))
    full = physical_losses(model, batch.clone(), torch.Generator().manual_seed(2))
    trimmed_batch = trim_padding(batch.clone())
    assert trimmed_batch.get(("semantic", "memory")).shape[1] < batch.get(("semantic", "memory")).shape[1]
    trimmed = physical_losses(model, trimmed_batch, torch.Generator().manual_seed(2))
    for k in full:
        assert float(trimmed[k]) == pytest.approx(float(full[k]), rel=1e-5, abs=1e-6)


def test_trimming_the_generation_targets_changes_no_semantic_loss(folder):
    ds = DemoDataset(folder, "train")
    model = _model(ds)
    sem = ds.semantic_batch(generator=torch.Generator().manual_seed(4))
    full = semantic_losses(model, sem.clone(), ObjectiveConfig(), torch.Generator().manual_seed(5))
    cut = trim_padding(sem.clone())
    assert cut.get(("target", "generation")).shape[1] < sem.get(("target", "generation")).shape[1]
    trimmed = semantic_losses(model, cut, ObjectiveConfig(), torch.Generator().manual_seed(5))
    for k in full:
        assert float(trimmed[k]) == pytest.approx(float(full[k]), rel=1e-5, abs=1e-6)


def test_memoised_generation_targets_equal_freshly_built_ones(folder):
    ds = DemoDataset(folder, "train")
    idx = torch.arange(0, len(ds), 7)
    first = ds.semantic_at(idx)
    assert ds._targets  # filled
    again = ds.semantic_at(idx)
    fresh = DemoDataset(folder, "train")
    fresh_at = fresh.semantic_at(idx)
    for key in (("target", "generation"), ("target", "generation_len")):
        assert torch.equal(first.get(key), again.get(key))
        assert torch.equal(first.get(key), fresh_at.get(key))
    # the batch holds copies: editing it leaves the memo as it was
    again.get(("target", "generation")).fill_(0)
    assert torch.equal(ds.semantic_at(idx).get(("target", "generation")), first.get(("target", "generation")))


def test_the_optimizer_steps_foreach_bit_for_bit_like_the_per_tensor_loop(folder, tmp_path):
    from cogwam_rl.algos.bc.train import make_optimizer

    ds = DemoDataset(folder, "train")
    cfg = _cfg(folder, tmp_path)
    params = {}
    for foreach in (True, False):
        model = _model(ds)
        opt = make_optimizer(model, cfg)
        assert all(g["foreach"] for g in opt.param_groups)
        for g in opt.param_groups:
            g["foreach"] = foreach
        gen = torch.Generator().manual_seed(3)
        for _ in range(3):
            batch = ds.physical_batch(6, generator=gen)
            loss = sum(physical_losses(model, batch, gen).values())
            opt.zero_grad()
            loss.backward()
            opt.step()
        params[foreach] = [p.detach().clone() for p in model.parameters()]
    assert all(torch.equal(a, b) for a, b in zip(params[True], params[False], strict=True))


def test_a_resumed_optimizer_keeps_the_running_codes_implementation_flags(folder):
    from cogwam_rl.algos.runlog import restore_trainer, trainer_state

    model = _model(DemoDataset(folder, "train"))
    old = torch.optim.AdamW(model.parameters(), lr=1e-3)  # foreach=None, as before foreach=True
    tensors, meta = trainer_state(old, torch.Generator())
    assert meta["param_groups"][0]["foreach"] is None
    new = torch.optim.AdamW(model.parameters(), lr=5e-4, foreach=True)
    restore_trainer(new, torch.Generator(), tensors, meta)
    assert new.param_groups[0]["foreach"] is True
    assert new.param_groups[0]["lr"] == 1e-3  # the saved hyperparameters are restored


def test_generation_loss_ignores_keep_targets_when_gen_on_keep_is_zero(folder):
    ds = DemoDataset(folder, "train")
    model = _model(ds)
    sem = ds.semantic_batch(generator=torch.Generator().manual_seed(0))
    keep = sem.get(("target", "decision")) == 0
    assert keep.any() and (~keep).any()
    cfg = ObjectiveConfig(gen_on_keep=0.0)
    before = semantic_losses(model, sem, cfg)["generation"]
    garbled = sem.clone()
    gen = garbled.get(("target", "generation")).clone()
    gen[keep] = torch.randint(3, len(ds.tokenizer), gen[keep].shape)
    garbled.set(("target", "generation"), gen)
    after = semantic_losses(model, garbled, cfg)["generation"]
    assert float(after) == pytest.approx(float(before))
    gen[~keep] = torch.randint(3, len(ds.tokenizer), gen[~keep].shape)  # UPDATE targets do count
    garbled.set(("target", "generation"), gen)
    assert float(semantic_losses(model, garbled, cfg)["generation"]) != pytest.approx(float(before))


def test_scheduled_sampling_conditions_the_drawn_share_on_predicted_states(folder):
    ds = DemoDataset(folder, "train")
    model = _model(ds, decision_threshold=1e-6)  # every row decides UPDATE
    batch = ds.physical_batch(8, generator=torch.Generator().manual_seed(3))
    original = batch.clone()
    stats = condition_on_predictions(model, ds, batch, 1.0, torch.Generator().manual_seed(0))
    assert stats["ss_share"] == 1.0 and stats["ss_update_share"] == 1.0
    # an untrained planner's output does not parse: inference keeps S_{t-}, and so does the trainer
    prev = ds.previous_state(batch.get("index"))
    fails = stats["ss_parse_fail"]
    if fails == 1.0:
        assert torch.equal(batch.get(("semantic", "memory")), prev.get(("semantic", "memory")))
        assert torch.equal(batch.get(("semantic", "subtask")), prev.get(("semantic", "subtask")))
    assert torch.equal(batch.get(("vla_action", "chunk")), original.get(("vla_action", "chunk")))
    none = ds.physical_batch(8, generator=torch.Generator().manual_seed(3))
    assert condition_on_predictions(model, ds, none, 0.0, torch.Generator()) == {}
    assert torch.equal(none.get(("semantic", "memory")), original.get(("semantic", "memory")))


# -- runs --------------------------------------------------------------------------------------------
def test_a_short_run_writes_its_outputs_and_loads_as_a_policy(folder, tmp_path):
    out = tmp_path / "run"
    summary = train(_cfg(folder, out, steps=8), progress=False)
    assert summary["steps"] == 8 and summary["tasks"] == ["sequence_press"]
    for name in ("config.yaml", "history.jsonl", "summary.json", "plots/training.png"):
        assert (out / name).is_file(), name
    assert sorted(p.name for p in (out / "checkpoints").iterdir()) == ["step_4", "step_8"]
    assert any((out / "logs" / "scalars").glob("action.csv"))
    rows = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows] == [2, 4, 6, 8]
    assert "val/action_mse" in rows[1] and "val/decision_f1" in rows[-1]
    policy = load_policy(out, gate="event")
    assert policy.tokenizer.hash == DemoDataset(folder).tokenizer.hash
    meta = json.loads((out / "checkpoint" / "policy.json").read_text())
    assert meta["extra"]["step"] == 8 and meta["extra"]["tasks"] == ["sequence_press"]
    assert meta["extra"]["task_versions"] == {"sequence_press": 2}  # what evaluate compares against
    mean = torch.tensor(meta["extra"]["state_stats"]["mean"])
    assert torch.allclose(policy.model.encoder.state_encoder.state_mean, mean)
    net = policy.model  # flow matching runs on normalised actions, with the demonstrations' statistics
    assert not torch.equal(net.action_std, torch.ones_like(net.action_std))
    a = torch.rand(3, 25, 12) * 2 - 1
    torch.testing.assert_close(net.denormalize_action(net.normalize_action(a)), a)
    with pytest.raises(ValueError, match="resume=true"):
        train(_cfg(folder, out, steps=8), progress=False)


def test_a_short_run_with_a_separate_semantic_path_samples_from_it(folder, tmp_path):
    from cogwam_rl.algos.ppo_gate import freeze_all_but_gate

    model = replace(load_model_config("tiny"), separate_semantic=True)
    out = tmp_path / "sep"
    train(_cfg(folder, out, steps=6, model=model, rho=[[0.0, 1.0]]), progress=False)
    rows = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert all(r["ss_share"] > 0 for r in rows) and "val/decision_f1" in rows[-1]
    policy = load_policy(out, gate="event")
    enc, sem_enc = policy.model.encoder.state_encoder, policy.model.sem_encoder.state_encoder
    assert torch.equal(enc.state_mean, sem_enc.state_mean) and torch.equal(enc.state_std, sem_enc.state_std)
    trained = freeze_all_but_gate(policy)  # ppo_gate trains the semantic planner's head
    assert trained and all(p.requires_grad for p in policy.model.sem_planner.decision_head.parameters())
    assert not any(p.requires_grad for p in policy.model.planner.parameters())


def _one_path_run(folder, tmp_path, train_kind: str):
    """A 2-step separate_semantic run, then a 30-step ``train=train_kind`` run from it (lr 2e-3, no
    validation): ``(cfg, weights before, weights after, summary, log rows)``."""
    model = replace(load_model_config("tiny"), separate_semantic=True)
    start = tmp_path / "start"
    train(_cfg(folder, start, steps=2, model=model, rho=[]), progress=False)
    out = tmp_path / train_kind
    cfg = _cfg(folder, out, steps=30, log_every=5, checkpoint_every=30, model=model, train=train_kind)
    cfg.val.every = 0
    cfg.optim.warmup_steps = 3
    cfg.optim.lr_planner = cfg.optim.lr_queries = cfg.optim.lr_world_action = 2e-3
    cfg = replace(cfg, init=str(start / "checkpoint"), rho=[[0.0, 0.5]])
    summary = train(cfg, progress=False)
    before, after = (load_file(str(run / "checkpoint" / "model.safetensors")) for run in (start, out))
    rows = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    return cfg, before, after, summary, rows


def test_train_semantic_moves_the_semantic_path_only_and_its_loss_falls(folder, tmp_path):
    cfg, before, after, summary, rows = _one_path_run(folder, tmp_path, "semantic")
    assert (
        summary["parameters"]["trainable"]
        == summary["parameters"]["sem_encoder"] + summary["parameters"]["sem_planner"]
    )
    moved = {k for k in after if not torch.equal(after[k], before[k])}
    assert moved and all(k.startswith(("sem_encoder.", "sem_planner.")) for k in moved)
    assert any(k.startswith("sem_planner.decision_head.") for k in moved)
    assert "action" not in rows[0] and rows[-1]["rho"] == 0.0 and "ss_share" not in rows[-1]
    first, last = rows[0], rows[-1]
    assert last["generation"] < first["generation"] and last["decision"] < first["decision"]
    with pytest.raises(ValueError, match="train=semantic needs a model with separate_semantic=true"):
        train(_cfg(folder, tmp_path / "shared", steps=2, train="semantic"), progress=False)
    with pytest.raises(ValueError, match="unknown train 'world'; valid: all, semantic, action"):
        train(_cfg(folder, tmp_path / "bad", steps=2, train="world"), progress=False)
    with pytest.raises(ValueError, match="task_weights_semantic=false leaves the weights unused"):
        train(replace(cfg, task_weights={"drawer": 2.0}, task_weights_semantic=False), progress=False)
    with pytest.raises(ValueError, match="train: checkpoint 'semantic' vs now 'all'"):
        train(replace(cfg, train="all", resume=True), progress=False)


def test_train_action_leaves_the_semantic_path_and_samples_from_it(folder, tmp_path):
    _, before, after, summary, rows = _one_path_run(folder, tmp_path, "action")
    p = summary["parameters"]
    assert p["trainable"] == p["encoder"] + p["planner"] + p["mot"]  # the teacher stays frozen
    moved = {k for k in after if not torch.equal(after[k], before[k])}
    assert moved and not any(k.startswith(("sem_encoder.", "sem_planner.", "teacher.")) for k in moved)
    assert any(k.startswith("mot.") for k in moved) and any(k.startswith("planner.") for k in moved)
    assert "decision" not in rows[0] and all(r["ss_share"] > 0 for r in rows)
    assert rows[-1]["action"] < rows[0]["action"]
    with pytest.raises(ValueError, match="train=action needs a model with separate_semantic=true"):
        train(_cfg(folder, tmp_path / "shared", steps=2, train="action"), progress=False)


def test_loss_falls_over_a_short_run(folder, tmp_path):
    cfg = _cfg(folder, tmp_path / "fall", steps=40, log_every=5, checkpoint_every=40, rho=[])
    cfg.val.every = 0
    cfg.optim.warmup_steps = 4
    cfg.optim.lr_planner = cfg.optim.lr_queries = cfg.optim.lr_world_action = 2e-3
    train(cfg, progress=False)
    rows = [json.loads(line) for line in (tmp_path / "fall" / "history.jsonl").read_text().splitlines()]
    first, last = rows[0], rows[-1]
    assert last["action"] < first["action"]
    assert last["generation"] < first["generation"]


def test_resume_after_sigkill_reaches_the_parameters_of_an_uninterrupted_run(folder, tmp_path):
    kw = dict(steps=24, checkpoint_every=4, log_every=4, rho=[[0.0, 0.5]], ss_mode="teacher_forced")
    ref = tmp_path / "ref"
    train(_cfg(folder, ref, **kw), progress=False)
    killed = tmp_path / "killed"
    args = [f"data=[{folder}]", "model=tiny", "steps=24", "batch_size=8", "checkpoint_every=4"]
    args += ["log_every=4", "rho=[[0.0,0.5]]", "ss_mode=teacher_forced", "threads=1", f"out={killed}"]
    args += ["val.every=4", "val.frames=8", "val.decision_points=16", "val.generations=2", "val.batch_size=8"]
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, "-m", "cogwam_rl.cli", "--no-progress", "pretrain", *args]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 120
    while not (killed / "checkpoints" / "step_4" / "trainer.json").is_file():
        assert proc.poll() is None, proc.stderr.read().decode()
        assert time.time() < deadline, "the run never wrote a checkpoint"
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    steps_done = max(int(p.name.split("_")[1]) for p in (killed / "checkpoints").glob("step_*"))
    assert steps_done < 24, "the run finished before it was killed"
    summary = train(_cfg(folder, killed, resume=True, **kw), progress=False)
    assert summary["resumed_from"] >= 4
    a = load_file(str(ref / "checkpoint" / "model.safetensors"))
    b = load_file(str(killed / "checkpoint" / "model.safetensors"))
    assert a.keys() == b.keys()
    assert all(torch.equal(a[k], b[k]) for k in a)
    rows = [json.loads(line)["step"] for line in (killed / "history.jsonl").read_text().splitlines()]
    assert rows == sorted(set(rows)) and rows[-1] == 24  # nothing logged twice after the resume
    with pytest.raises(ValueError, match="batch_size"):  # resuming with another config is refused
        train(_cfg(folder, killed, resume=True, **{**kw, "steps": 24}, batch_size=4), progress=False)


def test_a_run_saved_before_a_model_field_existed_resumes_one_with_it_set_does_not(folder, tmp_path):
    _check_resumable = importlib.import_module("cogwam_rl.algos.bc.train")._check_resumable
    cfg = _cfg(folder, tmp_path / "r")
    saved = json.loads(json.dumps(asdict(cfg)))
    del saved["model"]["relative_slots"]  # as stored before the option existed: its default
    _check_resumable(saved, cfg, tmp_path)
    saved["model"]["relative_slots"] = True
    with pytest.raises(ValueError, match="model"):
        _check_resumable(saved, cfg, tmp_path)
    saved["model"]["relative_slots"] = False
    del saved["task_weights"]  # before task weights: uniform draws, which {} is
    _check_resumable(saved, cfg, tmp_path)
    saved["task_weights"] = {"sequence_press": 2.0}
    with pytest.raises(ValueError, match="task_weights"):
        _check_resumable(saved, cfg, tmp_path)


# -- checkpoints and data ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def checkpoint(folder, tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ckpt_run")
    train(_cfg(folder, out, steps=2, checkpoint_every=2, rho=[]), progress=False)
    return out / "checkpoint"


def test_init_starts_a_run_from_a_checkpoints_weights_with_a_fresh_schedule(folder, checkpoint, tmp_path):
    from cogwam_rl.algos.bc.train import build_model, init_weights

    ds = DemoDataset(folder, "train")
    cfg = _cfg(folder, tmp_path / "unused")
    model = build_model(cfg, ds)
    saved = load_file(str(checkpoint / "model.safetensors"))
    assert not all(torch.equal(model.state_dict()[k], saved[k]) for k in saved)  # a fresh init differs
    assert init_weights(model, str(checkpoint.parent), ds.tokenizer) == checkpoint  # a run folder resolves
    assert all(torch.equal(model.state_dict()[k], saved[k]) for k in saved)
    out = tmp_path / "phase2"
    summary = train(_cfg(folder, out, steps=4, rho=[], init=str(checkpoint)), progress=False)
    assert summary["resumed_from"] == 0 and summary["steps"] == 4  # its own step count
    meta = json.loads((out / "checkpoint" / "policy.json").read_text())
    assert meta["extra"]["init"] == str(checkpoint) and meta["extra"]["step"] == 4
    train(_cfg(folder, tmp_path / "fresh", steps=4, rho=[]), progress=False)
    rows, fresh = (
        [json.loads(line) for line in (run / "history.jsonl").read_text().splitlines()]
        for run in (out, tmp_path / "fresh")
    )
    assert [r["lr"] for r in rows] == [r["lr"] for r in fresh]  # the schedule starts afresh
    assert rows[0]["action"] != fresh[0]["action"]  # from other weights
    with pytest.raises(ValueError, match="init: checkpoint"):  # resuming it with another init is refused
        train(_cfg(folder, out, steps=4, rho=[], init="", resume=True), progress=False)


@pytest.mark.parametrize(
    "change, match",
    [("model", r"model.d_model: checkpoint 64 vs now 32"), ("vocab", "vocabulary differs")],
)
def test_init_from_a_mismatched_checkpoint_names_what_differs(folder, checkpoint, tmp_path, change, match):
    from cogwam_rl.algos.bc.train import build_model, init_weights

    ds = DemoDataset(folder, "train")
    model_cfg = load_model_config("tiny")
    if change == "model":
        model_cfg = replace(model_cfg, d_model=32)
    model = build_model(_cfg(folder, tmp_path, model=model_cfg), ds)
    tokenizer = ds.tokenizer
    if change == "vocab":
        tokenizer = type("Other", (), {"hash": "0" * 64})()
    with pytest.raises(ValueError, match=match):
        init_weights(model, str(checkpoint), tokenizer)


@pytest.mark.parametrize(
    "damage, error, match",
    [
        ("truncate_weights", ValueError, "model.safetensors is corrupt"),
        ("garble_meta", ValueError, "policy.json is corrupt"),
        ("drop_tokenizer", FileNotFoundError, "tokenizer.json is missing"),
        ("other_format", ValueError, "unknown checkpoint format"),
        ("wrong_shape", ValueError, "does not fit"),
    ],
)
def test_a_corrupt_checkpoint_gives_an_error_that_names_the_problem(
    checkpoint, tmp_path, damage, error, match
):
    import shutil

    bad = tmp_path / "bad"
    shutil.copytree(checkpoint, bad)
    if damage == "truncate_weights":
        data = (bad / "model.safetensors").read_bytes()
        (bad / "model.safetensors").write_bytes(data[: len(data) // 2])
    elif damage == "garble_meta":
        (bad / "policy.json").write_text('{"format": "cogwam-rl/check')
    elif damage == "drop_tokenizer":
        (bad / "tokenizer.json").unlink()
    elif damage == "other_format":
        meta = json.loads((bad / "policy.json").read_text())
        meta["format"] = "something-else"
        (bad / "policy.json").write_text(json.dumps(meta))
    elif damage == "wrong_shape":
        meta = json.loads((bad / "policy.json").read_text())
        meta["model"]["d_model"] = 32
        (bad / "policy.json").write_text(json.dumps(meta))
    with pytest.raises(error, match=match):
        load_policy(bad)
    with pytest.raises(FileNotFoundError, match="no checkpoint"):
        load_checkpoint(tmp_path / "nothing-here")


def test_validate_reports_each_task_and_split_like_the_training_validation(folder, checkpoint, tmp_path):
    from cogwam_rl.algos.bc import ValidationConfig, validate
    from cogwam_rl.algos.bc.validate_checkpoint import ValidateConfig, format_validation, validate_checkpoint

    budget = dict(frames=8, samples=2, decision_points=16, generations=4, batch_size=8, seed=3)
    out = tmp_path / "val"
    result = validate_checkpoint(ValidateConfig(checkpoint=str(checkpoint), out=str(out), **budget), False)
    assert result["data"] == [str(folder)]  # the checkpoint's own training data by default
    pairs = [(r["task"], r["split"]) for r in result["rows"]]
    assert pairs == [("sequence_press", "train"), ("sequence_press", "val")]
    model = load_policy(checkpoint).model
    vcfg = ValidationConfig(**{k: v for k, v in budget.items() if k != "seed"})
    for row in result["rows"]:
        data = DemoDataset(folder, row["split"], allow_update_share=True)
        assert row["frames"] == len(data) and row["update_points"] == len(data.pools["update"])
        expected = validate(model, data, vcfg, seed=3)
        assert {k: row[k] for k in expected} == expected
    assert json.loads((out / "validation.json").read_text())["rows"] == result["rows"]
    table = (out / "validation.md").read_text()
    assert table.strip() == format_validation(result) and table.count("| sequence_press |") == 2


def test_validate_command_prints_the_table(checkpoint, capsys):
    from cogwam_rl.cli import main

    args = ["splits=[val]", "frames=4", "samples=2", "decision_points=8", "generations=2", "batch_size=8"]
    assert main(["--no-progress", "validate", f"checkpoint={checkpoint}", *args]) == 0
    out = capsys.readouterr().out
    assert "| sequence_press | val |" in out and "| sequence_press | train |" not in out
    assert main(["validate", "--print-config", "splits=[val]"]) == 0
    assert "splits:\n- val" in capsys.readouterr().out


@pytest.mark.parametrize(
    "override, error, match",
    [
        ({"tasks": ["drawer"]}, ValueError, "no episodes of 'drawer'"),
        ({"data": ["no/such/data"]}, FileNotFoundError, "no dataset at no/such/data"),
        ({"splits": ["test"]}, ValueError, "splits must be"),
        ({"checkpoint": ""}, ValueError, "checkpoint= is required"),
    ],
)
def test_validate_errors_name_what_is_wrong(checkpoint, override, error, match):
    from cogwam_rl.algos.bc.validate_checkpoint import ValidateConfig, validate_checkpoint

    cfg = replace(ValidateConfig(checkpoint=str(checkpoint), generations=2, frames=4), **override)
    with pytest.raises(error, match=match):
        validate_checkpoint(cfg, progress=False)


def test_validate_refuses_data_with_another_vocabulary(folder):
    from cogwam_rl.algos.bc.validate_checkpoint import _dataset

    with pytest.raises(ValueError, match="another vocabulary"):
        _dataset([folder], "val", "sequence_press", vocab_hash="0" * 64)


def test_data_from_several_folders_is_concatenated(folder, tmp_path):
    other = tmp_path / "other"
    make_demos(DemosConfig(tasks=["handover"], episodes=2, workers=1, out=str(other)), progress=False)
    a, b = DemoDataset(folder, "train"), DemoDataset(other, "train")
    both = DemoDataset.concat([a, b])
    assert len(both) == len(a) + len(b) and both.tasks == ["handover", "sequence_press"]
    assert len(both.pools["update"]) == len(a.pools["update"]) + len(b.pools["update"])
    batch = both.physical_batch(64, generator=torch.Generator().manual_seed(0))
    assert (~batch.get("action_is_pad")).any()
    only = DemoDataset(folder, "train", tasks=["sequence_press"])
    assert len(only) == len(a)
    with pytest.raises(ValueError, match="no episodes of"):
        DemoDataset(folder, "train", tasks=["drawer"])


def test_pretrain_config_composes_model_group_presets_and_field_overrides():
    from cogwam_rl.config import ConfigError, compose

    cfg = compose("pretrain", ["model=tiny", "model.semantic=false", "steps=7"], PretrainConfig)
    assert cfg.model.name == "tiny" and cfg.model.semantic is False and cfg.steps == 7
    assert cfg.task_weights == {}
    weighted = compose("pretrain", ["task_weights={fill_box:2,drawer:0.5}"], PretrainConfig)
    assert weighted.task_weights == {"fill_box": 2.0, "drawer": 0.5}
    preset = compose("pretrain", ["experiment=suite_small_action_only"], PretrainConfig)
    assert preset.name == "suite_small_action_only" and preset.model.name == "small"
    assert preset.model.semantic is False and preset.model.world is False
    with pytest.raises(ConfigError, match="model.semantc"):
        compose("pretrain", ["model.semantc=false"], PretrainConfig)


# -- bench train ---------------------------------------------------------------------------------------
def test_bench_train_measures_each_implementation_and_rho(folder, tmp_path):
    from cogwam_rl.algos.bench_train import BenchTrainConfig, bench_train, format_table

    out = tmp_path / "bench_train.json"
    cfg = BenchTrainConfig(
        data=[str(folder)], batch_size=8, blocks=2, steps_per_block=1, warmup=1, rhos=[0.0, 1.0], out=str(out)
    )
    result = bench_train(cfg, progress=False)
    assert json.loads(out.read_text())["rho"].keys() == {"0.0", "1.0"}
    for row in result["rho"].values():
        assert row["explicit"]["speedup_vs_explicit"] == pytest.approx(1.0)
        assert row["sdpa"]["steps_per_s"] > 0 and len(row["sdpa"]["block_ms"]) == 2
    assert "sdpa speed-up" in format_table(result)
    with pytest.raises(ValueError, match="impls"):
        bench_train(replace(cfg, impls=["flash"]), progress=False)
    with pytest.raises(ValueError, match="rhos"):
        bench_train(replace(cfg, rhos=[1.5]), progress=False)
