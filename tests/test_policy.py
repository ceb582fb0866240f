"""The assembled CogWAM policy on the real envs at tiny size: KEEP/UPDATE semantics, parsing, overflow,
determinism, and every gate inside TorchRL collectors."""

from __future__ import annotations

import json

import pytest
import torch
from torchrl.collectors import Collector

import cogwam_rl.envs as E
from cogwam_rl import keys
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.labels import generation_target, memory_text
from cogwam_rl.policy import load_policy, make_policy, save_policy
from cogwam_rl.semantic_state import decode_state

GATES = ["sync", "async:3", "event", "oracle", "oracle_state", "never"]


@pytest.fixture(scope="module")
def env():
    return make_torchrl_env("sequence_press")


def _fake_generation(policy, texts_by_row):
    """Replace the planner's decoding by fixed texts (an untrained model generates noise)."""
    tok = policy.tokenizer

    def generate(cache, rows=None, max_new_tokens=None):
        idx = (
            torch.nonzero(rows).squeeze(-1).tolist()
            if rows is not None and rows.dtype == torch.bool
            else rows
        )
        enc = [tok.encode(texts_by_row[i]) + [tok.eos_id] for i in idx]
        width = max(len(e) for e in enc)
        ids = torch.full((len(enc), width), tok.pad_id)
        for j, e in enumerate(enc):
            ids[j, : len(e) - 1] = torch.tensor(e[:-1])
        return ids, torch.tensor([len(e) for e in enc])

    policy.model.semantic_planner.generate = generate


def _collect(env, policy, steps: int):
    """One batch of ``steps`` replanning steps per env from a TorchRL Collector."""
    frames = env.batch_size.numel() * steps
    collector = Collector(
        env, policy, frames_per_batch=frames, total_frames=frames, auto_register_policy_transforms=True
    )
    try:
        return next(iter(collector))
    finally:
        collector.shutdown()


def _tick(env, policy, td):
    td = policy(td)
    return td, env.step(td)


def test_keep_decodes_nothing_and_leaves_the_state(env):
    policy = make_policy(env, "tiny", gate="never")
    td = env.reset()
    before = {k: td.get(k).clone() for k in keys.SEM_STATE_KEYS}
    td, out = _tick(env, policy, td)
    assert td[keys.GATE_DECISION].item() == keys.KEEP
    assert ("next", *keys.SEM_MEMORY) not in td.keys(True, True) or torch.equal(
        out["next", *keys.SEM_MEMORY], before[keys.SEM_MEMORY]
    )
    for k in keys.SEM_STATE_KEYS:
        assert torch.equal(out["next", *k], before[k])
    assert out["next", *keys.N_TOKENS].item() == 0 and out["next", *keys.N_REGEN].item() == 0
    assert out["next", *keys.N_DECISIONS].item() == 1 and out["next", *keys.N_CALLS].item() == 1
    assert td[("timing", "generate_ms")].item() == 0.0


def test_update_appends_exactly_the_parsed_increment(env):
    policy = make_policy(env, "tiny", gate="sync")
    text = generation_target(["observe the order: red, blue, green"], "left arm: press the red button")
    _fake_generation(policy, {0: text})
    td = env.reset()
    td, out = _tick(env, policy, td)
    ((memory, subtask),) = decode_state(out["next"], policy.tokenizer)
    assert memory == "observe the order: red, blue, green." and subtask == "left arm: press the red button"
    assert out["next", *keys.N_REGEN].item() == 1 and out["next", *keys.N_CALLS].item() == 2
    assert out["next", *keys.N_TOKENS].item() == len(policy.tokenizer.encode(text)) + 1
    # the next UPDATE appends to what is there
    text2 = generation_target(["left arm: press the red button"], "right arm: press the blue button")
    _fake_generation(policy, {0: text2})
    td2, out2 = _tick(env, policy, out["next"].clone())
    ((memory2, subtask2),) = decode_state(out2["next"], policy.tokenizer)
    assert memory2 == "observe the order: red, blue, green. left arm: press the red button."
    assert subtask2 == "right arm: press the blue button"


def test_parse_failure_keeps_the_state_and_counts(env):
    policy = make_policy(env, "tiny", gate="sync")
    _fake_generation(policy, {0: "press the red button"})  # no markers
    td = env.reset()
    before = td.get(keys.SEM_MEMORY).clone()
    td, out = _tick(env, policy, td)
    assert torch.equal(out["next", *keys.SEM_MEMORY], before)
    assert out["next", *keys.N_PARSE_FAIL].item() == 1 and out["next", *keys.N_REGEN].item() == 1


def test_memory_overflow_drops_the_oldest_items(env):
    policy = make_policy(env, "tiny", gate="sync")
    tok = policy.tokenizer
    item = "observe the order: red, blue, yellow, green"  # 11 tokens + "." each
    items = [item] * 7
    m_ids, m_len = tok.encode_padded(memory_text(items), keys.MEMORY_LEN)
    td = env.reset()
    td.set(keys.SEM_MEMORY, torch.as_tensor(m_ids))
    td.set(keys.SEM_MEMORY_LEN, torch.tensor(m_len))
    td.set(keys.N_DECISIONS, torch.tensor(3))
    _fake_generation(policy, {0: generation_target([item, item], "left arm: press the red button")})
    td, out = _tick(env, policy, td)
    ((memory, _),) = decode_state(out["next"], tok)
    kept = memory.count("observe the order")
    assert len(tok.encode(memory)) <= keys.MEMORY_LEN and kept == 8  # 9 items do not fit: one dropped
    assert out["next", *keys.N_TRUNCATED].item() == 1


def test_same_seed_same_actions(env):
    a = make_policy(env, "tiny", gate="async:2", seed=3)
    b = make_policy(env, "tiny", gate="async:2", seed=3)
    td = env.reset()
    out_a, out_b = a(td.clone()), b(td.clone())
    assert torch.equal(out_a[keys.ACTION], out_b[keys.ACTION])
    assert out_a[keys.ACTION].shape == (25, 12) and out_a[keys.ACTION].abs().max() <= 1


def test_checkpoint_round_trip(env, tmp_path):
    policy = make_policy(env, "tiny", gate="async:3", seed=1)
    save_policy(policy, tmp_path / "ckpt")
    again = load_policy(tmp_path / "ckpt", seed=1)
    assert again.gate.spec == "async:3" and again.tokenizer == policy.tokenizer
    td = env.reset()
    assert torch.equal(policy(td.clone())[keys.ACTION], again(td.clone())[keys.ACTION])
    assert not any(p.name.endswith((".pt", ".pkl")) for p in (tmp_path / "ckpt").iterdir())


def test_a_separate_semantic_path_decides_and_generates_with_its_own_planner(env, tmp_path):
    policy = make_policy(env, "tiny", gate="sync", seed=1, separate_semantic=True)
    net = policy.model
    assert net.semantic_planner is net.sem_planner and net.semantic_planner is not net.planner
    prefixes = {k.split(".")[0] for k in net.state_dict()}
    assert {"encoder", "planner", "sem_encoder", "sem_planner", "mot"} <= prefixes
    td = env.reset().unsqueeze(0)
    logits = policy.decide(td.clone()).gate_input.logits
    with torch.no_grad():
        net.planner.decision_head.linear.bias.add_(torch.tensor([1.0, -1.0]))  # not read
    torch.testing.assert_close(policy.decide(td.clone()).gate_input.logits, logits)
    with torch.no_grad():
        net.sem_planner.decision_head.linear.bias.add_(torch.tensor([1.0, -1.0]))
    assert not torch.allclose(policy.decide(td.clone()).gate_input.logits, logits)
    # UPDATE: the semantic planner's text becomes the state; KEEP: the action path reads S_{t-}
    text = generation_target(["observe the order: red, blue, green"], "left arm: press the red button")
    _fake_generation(policy, {0: text})
    _, out = _tick(env, policy, env.reset())
    ((memory, subtask),) = decode_state(out["next"], policy.tokenizer)
    assert memory == "observe the order: red, blue, green." and subtask == "left arm: press the red button"
    policy.set_gate("never")
    kept, _ = _tick(env, policy, out["next"].clone())
    assert kept[keys.ACTION].shape == (25, 12) and kept[keys.GATE_DECISION].item() == keys.KEEP
    save_policy(policy, tmp_path / "sep")
    again = load_policy(tmp_path / "sep", gate="never", seed=1)  # KEEP: the patched generation is not run
    policy.generator.manual_seed(1)
    assert again.cfg.separate_semantic
    assert torch.equal(policy(td.clone())[keys.ACTION], again(td.clone())[keys.ACTION])
    with pytest.raises(ValueError, match="separate_semantic=True needs semantic=True"):
        make_policy(env, "tiny", semantic=False, separate_semantic=True)


def test_sem_relative_slots_off_hides_the_relative_features_from_the_semantic_path_only(env, tmp_path):
    kw = dict(gate="event", seed=1, relative_slots=True, separate_semantic=True)
    policy = make_policy(env, "tiny", sem_relative_slots=False, **kw)
    twin = make_policy(env, "tiny", **kw)
    net = policy.model
    assert not net.sem_encoder.state_encoder.relative_input and net.encoder.state_encoder.relative_input
    twin_state = twin.model.state_dict()
    assert net.state_dict().keys() == twin_state.keys()
    for k, v in net.state_dict().items():  # the same parameters, drawn alike: only the input differs
        torch.testing.assert_close(v, twin_state[k])
    state = env.reset()[keys.STATE].unsqueeze(0)
    moved = state.clone()
    moved[:, 7:10] += 0.05  # the left end-effector only
    sem = [net.sem_encoder.state_encoder(s)[0][:, 2:] for s in (state, moved)]
    act = [net.encoder.state_encoder(s)[0][:, 2:] for s in (state, moved)]
    torch.testing.assert_close(sem[0], sem[1])
    assert not torch.allclose(act[0], act[1])
    save_policy(policy, tmp_path / "blind")
    again = load_policy(tmp_path / "blind", gate="event", seed=1)
    assert not again.cfg.sem_relative_slots and not again.model.sem_encoder.state_encoder.relative_input
    for bad in (dict(relative_slots=True), dict(separate_semantic=True)):
        with pytest.raises(ValueError, match="sem_relative_slots=False needs separate_semantic=True"):
            make_policy(env, "tiny", sem_relative_slots=False, **bad)


def test_relative_slots_round_trip_and_older_checkpoints_load_without_the_field(env, tmp_path):
    from cogwam_rl.algos.eval.cache import policy_fingerprint

    rel = make_policy(env, "tiny", gate="event", seed=1, relative_slots=True)
    save_policy(rel, tmp_path / "rel")
    again = load_policy(tmp_path / "rel", seed=1)
    assert again.cfg.relative_slots and again.model.encoder.state_encoder.slot_mlp[0].in_features == 35
    td = env.reset()
    assert torch.equal(rel(td.clone())[keys.ACTION], again(td.clone())[keys.ACTION])
    plain = make_policy(env, "tiny", gate="event", seed=1)
    save_policy(plain, tmp_path / "old")
    meta_path = tmp_path / "old" / "policy.json"
    meta = json.loads(meta_path.read_text())
    del meta["model"]["relative_slots"]  # as written before the option existed
    meta_path.write_text(json.dumps(meta))
    old = load_policy(tmp_path / "old", seed=1)
    assert not old.cfg.relative_slots
    assert torch.equal(plain(td.clone())[keys.ACTION], old(td.clone())[keys.ACTION])
    assert policy_fingerprint(old) == policy_fingerprint(plain) != policy_fingerprint(again)


def test_noise_scale_zero_is_deterministic_and_scales_the_start_noise(env, tmp_path, monkeypatch):
    import cogwam_rl.policy as P
    from cogwam_rl.algos.eval.cache import policy_fingerprint

    policy = make_policy(env, "tiny", gate="never", seed=1)
    save_policy(policy, tmp_path / "ckpt")
    td = env.reset()
    det = [load_policy(tmp_path / "ckpt", seed=s, noise_scale=0.0) for s in (1, 2)]
    a0, a1 = (p(td.clone())[keys.ACTION] for p in det)
    assert torch.equal(a0, a1)  # no noise: the seed no longer matters
    sampled = [load_policy(tmp_path / "ckpt", seed=s) for s in (1, 2)]
    assert not torch.equal(*(p(td.clone())[keys.ACTION] for p in sampled))
    starts = []  # the sampler's starting points: scale x the same seeded draw

    def recording(velocity, noise, **kw):
        starts.append(noise.clone())
        return real(velocity, noise, **kw)

    real = P.euler_sample
    monkeypatch.setattr(P, "euler_sample", recording)
    for scale in (1.0, 0.5, 0.0):
        load_policy(tmp_path / "ckpt", seed=1, noise_scale=scale)(td.clone())
    torch.testing.assert_close(starts[1], 0.5 * starts[0])
    assert (starts[2] == 0).all() and starts[0].abs().sum() > 0
    assert policy_fingerprint(sampled[0]) == policy_fingerprint(policy)
    assert policy_fingerprint(det[0]) != policy_fingerprint(policy)
    with pytest.raises(ValueError, match="noise_scale must be >= 0"):
        load_policy(tmp_path / "ckpt", noise_scale=-0.5)


def test_tiny_is_under_a_million_parameters(env):
    counts = make_policy(env, "tiny").model.num_parameters()
    assert counts["trainable"] < 1_000_000 and counts["planner"] > 0 and counts["mot"] > 0


def test_ablation_without_semantic_state_keeps_counters_at_zero(env):
    policy = make_policy(env, "tiny", gate="sync", semantic=False)
    td, out = _tick(env, policy, env.reset())
    assert td[keys.GATE_DECISION].item() == keys.KEEP and out["next", *keys.N_CALLS].item() == 0


@pytest.mark.parametrize("task", E.list_tasks())
@pytest.mark.parametrize("gate", GATES)
def test_every_gate_in_a_collector_over_serial_env(task, gate):
    env = make_torchrl_env(task, num_envs=2, max_episode_steps=40)
    policy = make_policy(env, "tiny", gate=gate)
    data = _collect(env, policy, 5)
    assert data[keys.ACTION].shape == (2, 5, 25, 12)
    n_regen = data["next", *keys.N_REGEN]
    if gate == "never":
        assert (n_regen == 0).all()
    else:
        assert (data[keys.GATE_DECISION][data[keys.N_DECISIONS] == 0] == 1).all()
    if gate == "sync":
        assert (data[keys.GATE_DECISION] == 1).all()


def test_policy_in_a_collector_over_parallel_env():
    env = make_torchrl_env("handover", num_envs=2, parallel=True, max_episode_steps=30)
    policy = make_policy(env, "tiny", gate="event")
    data = _collect(env, policy, 4)
    assert data[keys.ACTION].shape == (2, 4, 25, 12)
    assert ((data[keys.N_DECISIONS] == 0) | (data[keys.N_DECISIONS] > 0)).all()


def test_policy_with_pixels():
    env = make_torchrl_env("handover", num_envs=2, obs_mode="state+pixels", image_size=32)
    policy = make_policy(env, "tiny", gate="async:2")
    data = _collect(env, policy, 3)
    assert data[keys.image_key("head")].shape == (2, 3, 3, 32, 32)
    assert policy.model.encoder is not None and data[keys.ACTION].shape == (2, 3, 25, 12)


def test_world_loss_reaches_world_queries_but_not_action_queries(env):
    """Paper Sec. 5.1.1 (query ordering): WORLD queries precede ACTION queries in the causal order, so the
    world loss cannot shape the ACTION queries."""
    from cogwam_rl.flow_matching import interpolate, sample_train_tau, velocity_target

    policy = make_policy(env, "tiny", gate="sync")
    model = policy.model
    model.train()
    td = env.reset().unsqueeze(0)
    z, z_mask = model.encoder(td[keys.STATE], None)
    ctx = model.planner.encode_context(z, z_mask, td[keys.INSTRUCTION], td[keys.INSTRUCTION_LEN_KEY])
    cache = model.planner.extend(
        ctx, td[keys.SEM_MEMORY], td[keys.SEM_MEMORY_LEN], td[keys.SEM_SUBTASK], td[keys.SEM_SUBTASK_LEN]
    )
    h_world, h_act = model.planner.queries(cache)
    target = model.teacher(td[keys.STATE])
    eps = torch.randn_like(target)
    tau = sample_train_tau(1)
    actions = torch.zeros(1, 25, 12)
    world_v, _ = model.mot(
        z,
        h_act,
        actions,
        tau,
        world_cond=h_world,
        world_tokens=interpolate(target, eps, tau),
        tau_w=tau,
        context_mask=z_mask,
    )
    loss = (world_v - velocity_target(target, eps)).pow(2).mean()
    loss.backward()
    assert model.planner.action_queries.grad is None or not model.planner.action_queries.grad.any()
    assert model.planner.world_queries.grad is not None and model.planner.world_queries.grad.abs().sum() > 0
    assert all(p.grad is None for p in model.teacher.parameters())  # frozen teacher


def test_teacher_command_and_pixel_policy_with_a_trained_teacher(tmp_path):
    from cogwam_rl.algos.teacher import TeacherConfig, train_teacher
    from cogwam_rl.teacher import is_frozen

    out = tmp_path / "teacher.safetensors"
    summary = train_teacher(
        TeacherConfig(tasks=["handover"], episodes=1, every=20, image_size=32, steps=5, out=str(out)),
        progress=False,
    )
    assert summary["frames"] > 0 and out.exists() and out.with_suffix(".json").exists()
    env = make_torchrl_env("handover", obs_mode="state+pixels", image_size=32)
    policy = make_policy(env, "tiny", teacher_path=str(out))
    assert is_frozen(policy.model.teacher)
    policy.model.train()
    assert not policy.model.teacher.training
    td = env.reset()
    target = policy.model.teacher(td[keys.image_key("head")].unsqueeze(0))
    assert target.shape == (1, 16, 16) and not target.requires_grad


@pytest.mark.parametrize("overrides", [{"world": False}, {"shared_query": True}])
def test_ablations_build_and_act(env, overrides):
    policy = make_policy(env, "tiny", gate="async:2", **overrides)
    td, out = _tick(env, policy, env.reset())
    assert td[keys.ACTION].shape == (25, 12) and out["next", *keys.N_DECISIONS].item() == 1
    if overrides.get("world") is False:
        assert policy.model.mot.num_parameters()["world"] == 0


def test_unknown_model_option_is_named(env):
    from cogwam_rl.config import ConfigError

    with pytest.raises(ConfigError, match="wordl"):
        make_policy(env, "tiny", wordl=False)
    with pytest.raises(ConfigError, match="known: base, small, tiny"):
        make_policy(env, "huge")
