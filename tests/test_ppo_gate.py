"""Gate PPO (``algos/ppo_gate``): exact log-prob re-evaluation, the trained parameter set, the reward's
costs, the budgeted variant's multiplier and resuming, on tiny models and short episodes."""

from __future__ import annotations

import json

import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector

from cogwam_rl import keys
from cogwam_rl.algos.eval.metrics import needless_updates, transition_delays
from cogwam_rl.algos.ppo_gate import (
    LagrangeCost,
    PPOGateAlgo,
    PPOGateConfig,
    fill_next_features,
    finetune,
    kl_to_reference,
    make_gate_actor,
    temper_decision_head,
)
from cogwam_rl.envs.rewards import noop_steps, oracle_errors
from cogwam_rl.envs.torchrl_env import make_torchrl_env, policy_env_kwargs
from cogwam_rl.gates import ActorGate
from cogwam_rl.policy import load_policy, make_policy, save_policy
from cogwam_rl.semantic_state import decode_state

TASKS = ["sequence_press", "drawer"]
SHORT = 40  # control steps per episode: 4 decisions


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    env = make_torchrl_env(TASKS[0])
    policy = make_policy(env, "tiny", gate="event")
    path = tmp_path_factory.mktemp("pre") / "run"
    save_policy(policy, path / "checkpoint")
    return path


def _cfg(checkpoint, tmp_path, resume=False, **algo) -> PPOGateConfig:
    base = dict(iterations=2, num_envs=2, frames_per_batch=8, epochs=2, minibatch=4, checkpoint_every=1)
    return PPOGateConfig(
        checkpoint=str(checkpoint),
        tasks=TASKS,
        max_steps=SHORT,
        out=str(tmp_path / "ft"),
        threads=1,
        logger="csv",
        resume=resume,
        algo=PPOGateAlgo(**(base | algo)),
    )


def _collect(policy, env, frames):
    collector = Collector(
        env,
        policy,
        frames_per_batch=frames,
        total_frames=frames,
        split_trajs=False,
        auto_register_policy_transforms=False,
    )
    try:
        return next(iter(collector))
    finally:
        collector.shutdown()


def test_log_prob_recomputed_from_stored_features_equals_the_recorded_one(checkpoint):
    policy = load_policy(checkpoint)
    actor = make_gate_actor(policy)
    policy.set_gate(ActorGate(actor))
    env = make_torchrl_env(TASKS, num_envs=2, max_episode_steps=SHORT, tokenizer=policy.tokenizer)
    data = _collect(policy, env, 12)
    stored = data.select(keys.GATE_FEATURES, keys.GATE_DECISION, keys.GATE_LOG_PROB).reshape(-1)
    dist = actor.get_dist(stored.select(keys.GATE_FEATURES).clone())
    recomputed = dist.log_prob(stored.get(keys.GATE_DECISION))
    torch.testing.assert_close(recomputed, stored.get(keys.GATE_LOG_PROB), rtol=0, atol=1e-6)
    # the features are what the planner computes for the stored observation
    first = data[:, 0].clone()
    again = policy.decide(first).gate_input.features
    torch.testing.assert_close(again, first.get(keys.GATE_FEATURES), rtol=0, atol=1e-5)


def test_next_features_are_the_next_decisions_features(checkpoint):
    policy = load_policy(checkpoint)
    policy.set_gate(ActorGate(make_gate_actor(policy)))
    env = make_torchrl_env(TASKS, num_envs=2, max_episode_steps=SHORT, tokenizer=policy.tokenizer)
    data = _collect(policy, env, 12)  # 6 steps per env: crosses a reset after 4
    fill_next_features(policy, data)
    nxt, root = data.get(("next", *keys.GATE_FEATURES)), data.get(keys.GATE_FEATURES)
    done = data.get(("next", keys.DONE)).squeeze(-1)
    assert done.any()
    inside = ~done.clone()
    inside[:, -1] = False
    torch.testing.assert_close(nxt[:, :-1][inside[:, :-1]], root[:, 1:][inside[:, :-1]])
    # at a done step the next features are of the final observation, not of the reset one
    row, col = torch.nonzero(done)[0].tolist()
    final = data[row, col]["next"].clone().unsqueeze(0)
    torch.testing.assert_close(nxt[row, col], policy.decide(final).gate_input.features[0], atol=1e-5, rtol=0)


def test_regeneration_and_staleness_costs_change_the_reward_as_configured():
    env_kwargs = dict(max_episode_steps=SHORT)
    plain = make_torchrl_env(TASKS[0], **env_kwargs)
    costly = make_torchrl_env(TASKS[0], regen_cost=0.3, stale_cost=0.2, **env_kwargs)
    for decision, stale in ((keys.UPDATE, False), (keys.KEEP, True), (keys.KEEP, False)):
        rewards = []
        for env in (plain, costly):
            td = env.reset(seed=5)
            td.set(keys.ACTION, torch.zeros(env.policy_spec.horizon, 12))
            td.set(keys.GATE_DECISION, torch.tensor(decision))
            if not stale:  # the carried subtask is the true one
                td.set(keys.SEM_SUBTASK, td.get(keys.TRUE_SUBTASK))
                td.set(keys.SEM_SUBTASK_LEN, td.get(keys.TRUE_SUBTASK_LEN))
            rewards.append(float(env.step(td)["next", "reward"]))
        expected = 0.3 * (decision == keys.UPDATE) + 0.2 * stale
        assert rewards[0] - rewards[1] == pytest.approx(expected)


def test_noop_cost_charges_only_later_updates_that_write_the_state_back_unchanged():
    plain = make_torchrl_env(TASKS[0], max_episode_steps=SHORT)
    costly = make_torchrl_env(TASKS[0], noop_cost=0.4, max_episode_steps=SHORT)
    # (decision, decisions so far, written state = carried state) -> charged
    cases = {
        (keys.UPDATE, 2, True): True,
        (keys.UPDATE, 2, False): False,  # the UPDATE changed the memory
        (keys.UPDATE, 0, True): False,  # the forced first UPDATE
        (keys.KEEP, 2, True): False,  # a KEEP always carries the state
        (keys.KEEP, 2, None): False,  # no row updated: the policy wrote no state, the env carries it
    }
    for (decision, n_decisions, same), charged in cases.items():
        rewards = []
        for env in (plain, costly):
            td = env.reset(seed=5)
            td.set(keys.ACTION, torch.zeros(env.policy_spec.horizon, 12))
            td.set(keys.GATE_DECISION, torch.tensor(decision))
            td.set(keys.N_DECISIONS, torch.full_like(td.get(keys.N_DECISIONS), n_decisions))
            for key in keys.SEM_STATE_KEYS if same is not None else ():
                td.set(("next", *key), td.get(key).clone())
            if same is False:
                memory = td.get(("next", *keys.SEM_MEMORY))
                memory[0] = memory[0] + 1
            assert bool(noop_steps(td)) == charged
            rewards.append(float(env.step(td)["next", "reward"]))
        assert rewards[0] - rewards[1] == pytest.approx(0.4 * charged)


def test_noop_steps_match_the_decoded_states_of_a_real_rollout(checkpoint):
    """``noop_steps`` on the policy's own output agrees with comparing the decoded texts (what the
    evaluation's ``noop_updates`` compares), step by step."""
    policy = load_policy(checkpoint, gate="sync", seed=0)
    env = make_torchrl_env(TASKS, num_envs=2, noop_cost=1.0, **policy_env_kwargs(policy, max_steps=SHORT))
    plain = make_torchrl_env(TASKS, num_envs=2, **policy_env_kwargs(policy, max_steps=SHORT))
    td = env.reset(seed=11)
    plain.reset(seed=11)
    later = 0
    for _ in range(3):
        td = policy(td)
        carried, written = decode_state(td, policy.tokenizer), decode_state(td.get("next"), policy.tokenizer)
        expected = [old == new for old, new in zip(carried, written, strict=True)]
        later_update = (td.get(keys.GATE_DECISION) == keys.UPDATE) & (td.get(keys.N_DECISIONS) > 0)
        noop = noop_steps(td)
        assert noop.tolist() == [e and bool(u) for e, u in zip(expected, later_update, strict=True)]
        out, ref = env.step(td.clone()), plain.step(td.clone())
        torch.testing.assert_close(ref["next", "reward"] - out["next", "reward"], noop.float().unsqueeze(-1))
        later += int(later_update.sum())
        td = env.step_mdp(out)
    assert later == 4  # sync: every decision after the first is an UPDATE


def _tick(decision, n_decisions, stage, stages=4) -> TensorDict:
    done = torch.zeros(len(stage), stages, dtype=torch.bool)
    for i, n in enumerate(stage):
        done[i, :n] = True
    return TensorDict(
        {
            keys.GATE_DECISION: torch.tensor(decision),
            keys.N_DECISIONS: torch.tensor(n_decisions),
            keys.STAGE_DONE: done,
        },
        batch_size=[len(stage)],
    )


def test_oracle_errors_known_answer():
    U, K = keys.UPDATE, keys.KEEP
    stage = [0, 0, 1, 1, 1, 2, 2]  # boundaries at ticks 2 and 5
    decision = [U, U, K, U, U, K, U]
    carried, needless, late = None, [], []
    for t, (d, n) in enumerate(zip(decision, stage, strict=True)):
        errors = oracle_errors(_tick([d], [t], [n]), carried)
        carried = errors.stage_at_update
        needless.append(bool(errors.needless))
        late.append(bool(errors.late))
    # tick 0 forced; 1 nothing changed; 3 answers the boundary at 2; 4 nothing since 3; 6 answers 5
    assert needless == [False, True, False, False, True, False, False]
    assert late == [False, False, True, False, False, True, False]  # the KEEPs at 2 and 5
    assert sum(needless) == needless_updates([2, 5], [0, 1, 3, 4, 6])
    assert sum(late) == sum(transition_delays([2, 5], [0, 1, 3, 4, 6])[0])  # 1 tick each
    with pytest.raises(KeyError, match="needless_cost / late_cost need"):
        oracle_errors(_tick([U], [1], [0]).exclude(keys.GATE_DECISION), None)


def test_oracle_errors_agree_with_the_evaluations_counts_across_episodes():
    """Random episodes back to back in a batch of envs: per episode, the needless flags sum to the
    evaluation's ``needless_updates`` on the episode's boundaries and UPDATE ticks, and a KEEP is late
    exactly where a boundary lies after the last UPDATE."""
    gen = torch.Generator().manual_seed(0)
    envs, ticks = 6, 40
    stage, n_dec = [0] * envs, [0] * envs
    episodes = [[{"stages": [], "updates": [], "flags": 0, "late": []}] for _ in range(envs)]
    carried = None
    for _ in range(ticks):
        decision = []
        for i in range(envs):
            ep = episodes[i][-1]
            if n_dec[i] and torch.rand(1, generator=gen) < 0.15:  # the episode ended: a reset
                stage[i], n_dec[i] = 0, 0
                episodes[i].append(ep := {"stages": [], "updates": [], "flags": 0, "late": []})
            elif n_dec[i] and torch.rand(1, generator=gen) < 0.3:
                stage[i] = min(4, stage[i] + 1)
            d = keys.UPDATE if n_dec[i] == 0 or torch.rand(1, generator=gen) < 0.5 else keys.KEEP
            ep["stages"].append(stage[i])
            if d == keys.UPDATE:
                ep["updates"].append(len(ep["stages"]) - 1)
            decision.append(d)
        errors = oracle_errors(_tick(decision, list(n_dec), list(stage)), carried)
        carried = errors.stage_at_update
        for i in range(envs):
            episodes[i][-1]["flags"] += int(errors.needless[i])
            episodes[i][-1]["late"].append(bool(errors.late[i]))
            n_dec[i] += 1
    checked = late_ticks = 0
    for ep in (e for env in episodes for e in env):
        s = ep["stages"]
        boundaries = [t for t in range(1, len(s)) if s[t] != s[t - 1]]
        assert ep["flags"] == needless_updates(boundaries, ep["updates"])
        for t, late in enumerate(ep["late"]):
            last = max(u for u in ep["updates"] if u <= t)
            waiting = any(last < b <= t for b in boundaries)
            assert late == (t not in ep["updates"] and waiting), (ep, t)
        checked += ep["flags"]
        late_ticks += sum(ep["late"])
    assert checked > 10 and late_ticks > 10  # the comparison saw both kinds


def test_needless_and_late_costs_on_a_real_env():
    """Zero actions on ``sequence_press``: the observe stage completes at control step 10, seen at tick 1.
    UPDATE, KEEP, UPDATE, UPDATE, KEEP, KEEP: the KEEP at tick 1 is late (the transition waits), the UPDATE
    at 2 answers it, the one at 3 is needless, the later KEEPs are what ``oracle`` does."""
    plain = make_torchrl_env(TASKS[0], max_episode_steps=60)
    costly = make_torchrl_env(TASKS[0], needless_cost=0.6, late_cost=0.25, max_episode_steps=60)
    decisions = [keys.UPDATE, keys.KEEP, keys.UPDATE, keys.UPDATE, keys.KEEP, keys.KEEP]
    tds = [env.reset(seed=5) for env in (plain, costly)]
    stages, diffs = [], []
    for t, decision in enumerate(decisions):
        rewards = []
        for i, env in enumerate((plain, costly)):
            td = tds[i]
            td.set(keys.ACTION, torch.zeros(env.policy_spec.horizon, 12))
            td.set(keys.GATE_DECISION, torch.tensor(decision))
            td.set(keys.N_DECISIONS, torch.full_like(td.get(keys.N_DECISIONS), t))
            out = env.step(td)
            rewards.append(float(out["next", "reward"]))
            tds[i] = env.step_mdp(out)
        stages.append(int(td.get(keys.STAGE_DONE).sum()))
        diffs.append(rewards[0] - rewards[1])
    assert stages == [0, 1, 1, 1, 1, 1]
    assert diffs == pytest.approx([0.0, 0.25, 0.0, 0.6, 0.0, 0.0])
    reward = costly.transform[-1]
    assert reward.needless_total == needless_updates([1], [0, 2, 3]) == 1 and reward.late_total == 1


def test_kl_to_reference_known_answers():
    logits = torch.tensor([[0.0, 0.0], [2.0, -1.0]])
    assert float(kl_to_reference(logits, logits)) == pytest.approx(0.0, abs=1e-7)
    p = torch.tensor([0.5, 0.5])
    q = torch.softmax(torch.tensor([1.0, 0.0]), -1)
    expected = float((p * (p.log() - q.log())).sum())
    assert float(kl_to_reference(torch.zeros(1, 2), torch.tensor([[1.0, 0.0]]))) == pytest.approx(expected)


def test_lagrange_multiplier_follows_dual_ascent():
    cost = LagrangeCost(budget=2.0, lr=0.1, start=0.05, maximum=0.5)
    assert cost.update(4.0) == pytest.approx(0.25)  # over budget: up by lr x 2
    assert cost.update(1.0) == pytest.approx(0.15)  # under: down by lr x 1
    assert cost.update(0.0) == pytest.approx(0.0)  # clipped at 0
    assert cost.update(100.0) == pytest.approx(0.5)  # clipped at the maximum
    with pytest.raises(ValueError, match="budget"):
        LagrangeCost(budget=0.0, lr=0.1, start=0.0, maximum=1.0)


def test_finetune_trains_only_the_gate_and_writes_a_loadable_checkpoint(checkpoint, tmp_path):
    before = load_policy(checkpoint).model.state_dict()
    result = finetune(_cfg(checkpoint, tmp_path, lr=1e-2), progress=False)
    out = tmp_path / "ft"
    after = load_policy(out).model.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    assert changed and all(k.startswith("planner.decision_head.") for k in changed), changed
    rows = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2] and len(result["history"]) == 2
    for key in ("update_share", "noop_share", "reward_mean", "loss_objective", "kl_ref", "regen_cost"):
        assert key in rows[-1]
    assert (out / "plots" / "finetune.png").is_file() and (out / "config.yaml").is_file()
    assert list((out / "logs").rglob("*.csv")), "the TorchRL CSV logger wrote nothing"
    assert load_policy(out).gate.spec == "event"


def test_finetune_of_a_separate_semantic_path_trains_only_its_decision_head(tmp_path):
    env = make_torchrl_env(TASKS[0])
    path = tmp_path / "pre"
    save_policy(make_policy(env, "tiny", gate="event", separate_semantic=True), path / "checkpoint")
    before = load_policy(path).model.state_dict()
    finetune(_cfg(path, tmp_path, iterations=1, lr=1e-2), progress=False)
    after = load_policy(tmp_path / "ft").model.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    assert changed and all(k.startswith("sem_planner.decision_head.") for k in changed), changed


def test_finetune_with_needless_cost_logs_the_rewards_own_count(checkpoint, tmp_path):
    cfg = _cfg(checkpoint, tmp_path, iterations=2, needless_cost=0.5, late_cost=0.1)
    rows = finetune(cfg, progress=False)["history"]
    for r in rows:  # needless: a share of the later decisions that are UPDATEs; late: of those that are KEEPs
        assert 0.0 <= r["needless_share"] <= r["update_share"] + 1e-6, r  # update_share is a float32 mean
        assert 0.0 <= r["late_share"] <= 1.0 - r["update_share"] + 1e-6, r
    plain = finetune(_cfg(checkpoint, tmp_path / "plain", iterations=1), progress=False)["history"][0]
    assert "needless_share" not in plain and "late_share" not in plain


def test_budgeted_variant_moves_the_cost_by_the_measured_regenerations(checkpoint, tmp_path):
    cfg = _cfg(checkpoint, tmp_path, iterations=3, budget=1.0, lagrange_lr=0.5, regen_cost=0.05)
    rows = finetune(cfg, progress=False)["history"]
    cost = 0.05
    for row in rows:
        assert "regen_per_episode" in row  # 4-decision episodes end in every 4-step batch
        cost = min(2.0, max(0.0, cost + 0.5 * (row["regen_per_episode"] - 1.0)))
        assert row["regen_cost"] == pytest.approx(cost)


def test_resume_continues_from_the_last_checkpoint(checkpoint, tmp_path):
    first = finetune(_cfg(checkpoint, tmp_path, iterations=1), progress=False)["history"]
    after_one = load_policy(tmp_path / "ft").model.state_dict()
    resumed = finetune(_cfg(checkpoint, tmp_path, resume=True, iterations=2), progress=False)["history"]
    assert [r["iteration"] for r in resumed] == [1, 2]
    assert resumed[0] == first[0]  # the first iteration's row is kept, not re-run
    head = "planner.decision_head.linear.weight"
    assert not torch.equal(load_policy(tmp_path / "ft").model.state_dict()[head], after_one[head])
    with pytest.raises(ValueError, match="differs from the run's in algo.regen_cost "):
        finetune(_cfg(checkpoint, tmp_path, resume=True, iterations=3, regen_cost=0.5), progress=False)
    with pytest.raises(ValueError, match="differs from the run's in noise_scale "):
        cfg = _cfg(checkpoint, tmp_path, resume=True, iterations=3)
        cfg.noise_scale = 0.0
        finetune(cfg, progress=False)


def test_a_run_saved_before_an_algo_field_existed_still_resumes(checkpoint, tmp_path):
    finetune(_cfg(checkpoint, tmp_path, iterations=1), progress=False)
    meta_path = tmp_path / "ft" / "checkpoint" / "gate_trainer.json"
    meta = json.loads(meta_path.read_text())
    del meta["fixed"]["algo"]["noop_cost"]  # as written before noop_cost was added
    meta_path.write_text(json.dumps(meta))
    resumed = finetune(_cfg(checkpoint, tmp_path, resume=True, iterations=2), progress=False)["history"]
    assert [r["iteration"] for r in resumed] == [1, 2]
    meta = json.loads(meta_path.read_text())
    del meta["fixed"]["algo"]["noop_cost"]
    meta_path.write_text(json.dumps(meta))
    with pytest.raises(ValueError, match="algo.noop_cost"):  # but not at another value
        finetune(_cfg(checkpoint, tmp_path, resume=True, iterations=3, noop_cost=0.1), progress=False)


def test_bad_configs_name_the_option(checkpoint, tmp_path):
    with pytest.raises(ValueError, match="frames_per_batch"):
        finetune(_cfg(checkpoint, tmp_path, frames_per_batch=7), progress=False)
    with pytest.raises(ValueError, match="num_envs"):
        finetune(_cfg(checkpoint, tmp_path, num_envs=1, frames_per_batch=4), progress=False)
    with pytest.raises(ValueError, match="checkpoint"):
        finetune(PPOGateConfig(), progress=False)
    with pytest.raises(ValueError, match=r"algo.noop_cost=-0.1: must be >= 0"):
        finetune(_cfg(checkpoint, tmp_path, noop_cost=-0.1), progress=False)
    with pytest.raises(ValueError, match=r"algo.needless_cost=-1.0, algo.kl_coef=-0.5: must be >= 0"):
        finetune(_cfg(checkpoint, tmp_path, needless_cost=-1.0, kl_coef=-0.5), progress=False)
    bad = _cfg(checkpoint, tmp_path)
    bad.noise_scale = -1.0
    with pytest.raises(ValueError, match="noise_scale must be >= 0"):
        finetune(bad, progress=False)


def test_tempering_softens_the_head_and_keeps_the_event_decisions(checkpoint):
    policy = load_policy(checkpoint, gate="event")
    policy.cfg.decision_threshold = 0.2
    policy.set_gate("event")
    head = policy.model.semantic_planner.decision_head
    feats = torch.randn(256, policy.cfg.d_model) * 4
    with torch.no_grad():
        before = head(feats)
        temper_decision_head(policy, 2.0)
        after = head(feats)
    torch.testing.assert_close(after, before / 2.0)
    # known answer: odds(0.2) = 1/4, its square root 1/2, so the moved threshold is 1/3
    assert policy.cfg.decision_threshold == pytest.approx(1.0 / 3.0)
    assert policy.gate.default_threshold == pytest.approx(1.0 / 3.0)
    p_before, p_after = torch.softmax(before, -1)[:, 1], torch.softmax(after, -1)[:, 1]
    assert torch.equal(p_before >= 0.2, p_after >= policy.cfg.decision_threshold)

    def entropy(p):
        return -(p * p.log() + (1 - p) * (1 - p).log())

    assert bool((entropy(p_after) >= entropy(p_before) - 1e-6).all())
    assert float(entropy(p_after).mean()) > float(entropy(p_before).mean())
    with pytest.raises(ValueError, match=r"algo.temperature=0.0: must be a finite number > 0"):
        temper_decision_head(policy, 0.0)


def test_a_tempered_run_saves_the_softened_head_once_and_its_kl_reference_is_it(checkpoint, tmp_path):
    base = load_policy(checkpoint)
    base.cfg.decision_threshold = 0.2
    path = tmp_path / "pre"
    save_policy(base, path / "checkpoint")
    head = "planner.decision_head.linear.weight"
    cfg = dict(temperature=2.0, lr=0.0)  # a frozen head: what is saved is the tempering alone
    rows = finetune(_cfg(path, tmp_path, iterations=1, **cfg), progress=False)["history"]
    assert rows[0]["kl_ref"] == 0.0  # the reference is the softened head, not the pretrained one
    for run in (1, 2):  # the fresh run, then a resumed one: tempered once, not once per start
        saved = load_policy(tmp_path / "ft")
        torch.testing.assert_close(saved.model.state_dict()[head], base.model.state_dict()[head] / 2.0)
        assert saved.cfg.decision_threshold == pytest.approx(1.0 / 3.0)
        if run == 1:
            finetune(_cfg(path, tmp_path, resume=True, iterations=2, **cfg), progress=False)
    with pytest.raises(ValueError, match="algo.temperature"):
        finetune(_cfg(path, tmp_path, resume=True, iterations=3, lr=0.0), progress=False)
    with pytest.raises(ValueError, match=r"algo.temperature=-1.0: must be a finite number > 0"):
        finetune(_cfg(path, tmp_path / "bad", temperature=-1.0), progress=False)


def test_actor_gate_records_the_forced_first_update(checkpoint):
    policy = load_policy(checkpoint)
    actor = make_gate_actor(policy)
    gate = ActorGate(actor)
    feats = torch.randn(3, policy.cfg.d_model)
    from cogwam_rl.gates import GateInput

    update, extra = gate.step(GateInput(torch.tensor([0, 1, 2]), torch.zeros(3, 2), features=feats))
    assert bool(update[0])
    logp = torch.log_softmax(policy.model.planner.decision_head(feats), -1)
    expected = logp.gather(-1, update.long().unsqueeze(-1)).squeeze(-1)
    torch.testing.assert_close(extra[keys.GATE_LOG_PROB], expected.detach())
    td = TensorDict({keys.GATE_FEATURES: feats}, [3])
    assert actor(td).get(keys.GATE_DECISION).shape == (3,)
