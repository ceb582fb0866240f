"""SB3 gate learners: ``GateEnv`` passes SB3's ``check_env``; PPO / A2C / DQN train a few steps; the exported
safetensors network decides as SB3's own policy does; ``sb3:<path>`` loads it in ``load_policy``."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from stable_baselines3.common.env_checker import check_env

from cogwam_rl import keys
from cogwam_rl.algos.sb3_gate import SB3GateAlgo, SB3GateConfig, export_gate, finetune
from cogwam_rl.envs import GateEnv
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.gate_net import GateNet, load_gate_net, save_gate_net
from cogwam_rl.gates import GateInput, parse_gate
from cogwam_rl.policy import load_policy, make_policy, save_policy

TASK = "sequence_press"
SHORT = 40


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    policy = make_policy(make_torchrl_env(TASK), "tiny", gate="event")
    path = tmp_path_factory.mktemp("pre") / "run"
    save_policy(policy, path / "checkpoint")
    return path


def test_gate_env_passes_check_env_and_forces_the_first_update(checkpoint):
    env = GateEnv(TASK, checkpoint, max_steps=SHORT, regen_cost=0.1, seed=1)
    check_env(env)
    obs, info = env.reset(seed=2)
    assert obs.shape == (env.policy.cfg.d_model,) and obs.dtype == np.float32 and info["forced"]
    _, r0, *_, info0 = env.step(0)  # KEEP asked, but the first decision is an UPDATE
    assert info0["forced"] and info0["update"] and info0["regen"] == 1
    steps, done = 1, False
    while not done:
        _, _, term, trunc, info = env.step(0)
        steps, done = steps + 1, term or trunc
    assert steps == SHORT // 10 and info["regen"] == 1  # KEEP after the forced one: no regeneration
    with pytest.raises(ValueError, match="KEEP"):
        env.reset(seed=2)
        env.step(3)
    env.close()


def test_gate_env_matches_the_policy_rollout(checkpoint):
    """Stepping GateEnv with the event gate's own choices reproduces the policy's rollout."""
    env = GateEnv(TASK, checkpoint, max_steps=SHORT)
    obs, _ = env.reset(seed=7)
    policy = load_policy(checkpoint)
    head = policy.model.planner.decision_head
    ssr = []
    done = False
    while not done:
        logits = head(torch.as_tensor(obs)).detach()
        obs, _, term, trunc, info = env.step(int(torch.softmax(logits, -1)[1] >= 0.5))
        ssr.append(info["ssr"])
        done = term or trunc
    tenv = make_torchrl_env(TASK, max_episode_steps=SHORT, tokenizer=policy.tokenizer, text=False)
    policy.generator.manual_seed(7)
    td = tenv.reset(seed=7)
    rollout = tenv.rollout(10, policy, tensordict=td, auto_reset=False)
    assert len(rollout) == len(ssr)
    assert rollout["next", *keys.STAGE_SSR].tolist() == pytest.approx(ssr)


def test_gate_env_charges_noop_cost_on_updates_that_change_nothing(checkpoint):
    """Always UPDATE: the reward is lower by ``noop_cost`` exactly where a later UPDATE wrote the carried
    state back unchanged."""
    plain = GateEnv(TASK, checkpoint, max_steps=SHORT, regen_cost=0.0)
    costly = GateEnv(TASK, checkpoint, max_steps=SHORT, regen_cost=0.0, noop_cost=0.7)
    plain.reset(seed=3)
    costly.reset(seed=3)
    done, charged = False, 0
    while not done:
        before = costly._td.select(*keys.SEM_STATE_KEYS, keys.N_DECISIONS).clone()
        _, r_plain, *_ = plain.step(1)
        _, r_costly, term, trunc, _ = costly.step(1)
        after = costly._td
        same = all(torch.equal(before.get(k), after.get(k)) for k in keys.SEM_STATE_KEYS)
        noop = int(before.get(keys.N_DECISIONS)) > 0 and same
        assert r_plain - r_costly == pytest.approx(0.7 * noop)
        charged, done = charged + noop, term or trunc
    assert charged > 0  # the untrained planner writes its state back unchanged: the cost is exercised


def test_gate_env_charges_needless_cost_on_updates_no_stage_change_asked_for(checkpoint):
    """Always UPDATE: the reward is lower by ``needless_cost`` on every later UPDATE except the first one
    after the true stage count changed (the evaluation's ``needless_updates``)."""
    plain = GateEnv(TASK, checkpoint, max_steps=SHORT, regen_cost=0.0)
    costly = GateEnv(TASK, checkpoint, max_steps=SHORT, regen_cost=0.0, needless_cost=0.5)
    plain.reset(seed=3)
    costly.reset(seed=3)
    done, stages, diffs = False, [], []
    while not done:
        stages.append(int(costly._td.get(keys.STAGE_DONE).sum()))
        _, r_plain, *_ = plain.step(1)
        _, r_costly, term, trunc, _ = costly.step(1)
        diffs.append(r_plain - r_costly)
        done = term or trunc
    boundaries = [t for t in range(1, len(stages)) if stages[t] != stages[t - 1]]
    assert boundaries  # sequence_press observes the order at control step 10
    assert diffs == pytest.approx([0.5 * (t > 0 and t not in boundaries) for t in range(len(stages))])
    with pytest.raises(ValueError, match=r"algo.needless_cost=-0.5: must be >= 0"):
        bad = SB3GateAlgo(needless_cost=-0.5)
        finetune(SB3GateConfig(checkpoint=str(checkpoint), tasks=[TASK], algo=bad))


def test_gate_net_round_trip_and_clear_errors(tmp_path):
    net = GateNet([8, 5, 2], "relu")
    save_gate_net(tmp_path / "g", net, source="test")
    loaded, meta = load_gate_net(tmp_path / "g")
    x = torch.randn(4, 8)
    torch.testing.assert_close(loaded(x), net(x))
    assert meta["sizes"] == [8, 5, 2] and len(meta["sha256"]) == 64
    (tmp_path / "g" / "gate.safetensors").write_bytes(b"garbage")
    with pytest.raises(ValueError, match="gate.safetensors"):
        load_gate_net(tmp_path / "g")
    with pytest.raises(FileNotFoundError, match="gate.json"):
        load_gate_net(tmp_path / "nothing")
    with pytest.raises(ValueError, match="sizes"):
        GateNet([8, 3])


@pytest.mark.parametrize("learner", ["PPO", "A2C", "DQN"])
def test_sb3_learners_train_and_export_what_sb3_decides(checkpoint, tmp_path, learner):
    algo = SB3GateAlgo(learner=learner, total_timesteps=32, n_steps=8, batch_size=8, net_arch=[16])
    cfg = SB3GateConfig(
        checkpoint=str(checkpoint),
        tasks=[TASK],
        max_steps=SHORT,
        out=str(tmp_path / "sb3"),
        threads=1,
        algo=algo,
    )
    result = finetune(cfg, progress=False)
    gate = parse_gate(f"sb3:{result['gate']}")
    feats = torch.randn(16, load_policy(checkpoint).cfg.d_model)
    inp = GateInput(n_decisions=torch.ones(16, dtype=torch.int64), logits=torch.zeros(16, 2), features=feats)
    ours = gate(inp)
    # SB3's own deterministic decision, from the in-memory model the exporter read
    import stable_baselines3 as sb3

    model = getattr(sb3, learner)(
        "MlpPolicy",
        GateEnv(TASK, checkpoint, max_steps=SHORT),
        device="cpu",
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    net, _ = export_gate(model, learner)
    theirs, _ = model.predict(feats.numpy(), deterministic=True)
    assert (net(feats).argmax(-1).numpy() == theirs).all()
    assert ours.shape == (16,)
    # the run's checkpoint carries the gate: load_policy uses it
    policy = load_policy(tmp_path / "sb3")
    assert policy.gate.spec.startswith("sb3:") and policy.gate.cache_key.startswith("sb3:")
    assert (tmp_path / "sb3" / "history.jsonl").is_file()


def test_bad_learner_is_named(checkpoint, tmp_path):
    with pytest.raises(ValueError, match="learner"):
        finetune(SB3GateConfig(checkpoint=str(checkpoint), algo=SB3GateAlgo(learner="SAC")), progress=False)
