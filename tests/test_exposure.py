"""DAgger exposure correction (``algos/exposure``): relabels against the env's truth, the expert's chunk
from a restored state, the beta / rho schedules, the replay mix ratio, and a tiny end-to-end run."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector

from cogwam_rl import keys
from cogwam_rl.algos.exposure import (
    ExposureAlgo,
    ExposureConfig,
    MixedReplay,
    StageLabels,
    beta_at,
    collection_stats,
    finetune,
    offline_demos,
    onpolicy_samples,
    rho_for,
    training_views,
)
from cogwam_rl.envs import make, make_expert
from cogwam_rl.envs.demos import DemosConfig, make_demos
from cogwam_rl.envs.torchrl_env import make_torchrl_env, set_beta
from cogwam_rl.labels import decision_labels, parse_generation, relabel
from cogwam_rl.policy import load_policy, make_policy, save_policy

TASK = "sequence_press"
SHORT = 60


def test_relabel_equals_decision_labels_on_a_scripted_trajectory():
    env = make(TASK)
    expert = make_expert(env)
    _, info = env.reset(seed=11)
    subtasks, memories = [info["subtask"]], [list(info["completed"])]
    done = False
    while not done:
        _, _, term, trunc, info = env.step(expert.act())
        subtasks.append(info["subtask"])
        memories.append(list(info["completed"]))
        done = term or trunc
    labels, valid = decision_labels(subtasks, memories, offset=10)
    checked = 0
    for t in range(10, len(subtasks), 10):
        d, text = relabel(memories[t - 10], subtasks[t - 10], memories[t], subtasks[t])
        assert d == labels[t] and valid[t]
        increment, subtask = parse_generation(text)
        assert subtask == subtasks[t] and memories[t - 10] + increment == memories[t]
        checked += 1
    assert checked >= 5 and labels[10::10].sum() >= 2  # several stage changes were seen


def test_expert_chunk_is_what_the_expert_does_from_the_restored_state():
    env = make_torchrl_env(TASK, expert_relabel=True, text=False)
    plain = make_torchrl_env(TASK, text=False)
    td, ref = env.reset(seed=4), plain.reset(seed=4)
    rng = np.random.default_rng(0)
    for _ in range(3):  # off the expert's path: random chunks
        chunk = torch.as_tensor(rng.uniform(-0.5, 0.5, (25, 12)), dtype=torch.float32)
        td.set(keys.ACTION, chunk)
        ref.set(keys.ACTION, chunk)
        td, ref = env.step(td)["next"], plain.step(ref)["next"]
        # relabelling leaves the episode's future unchanged
        torch.testing.assert_close(td.get(keys.STATE), ref.get(keys.STATE), rtol=0, atol=0)
    snapshot = env.base_env.gym_env.get_state()
    fresh = make(TASK)
    fresh.reset(seed=4)
    fresh.set_state(snapshot)
    expert = make_expert(fresh)
    actions = []
    for _ in range(25):
        a = expert.act()
        actions.append(a)
        _, _, term, trunc, _ = fresh.step(a)
        if term or trunc:
            break
    got = td.get(keys.EXPERT_CHUNK)[: len(actions)].numpy()
    np.testing.assert_array_equal(got, np.stack(actions))
    assert not td.get(keys.EXPERT_PAD)[: len(actions)].any()


def test_beta_one_executes_the_expert_chunk():
    env = make_torchrl_env(TASK, expert_relabel=True, text=False)
    twin = make_torchrl_env(TASK, text=False)
    td, ref = env.reset(seed=2), twin.reset(seed=2)
    set_beta(env, 1.0)
    td.set(keys.ACTION, torch.zeros(25, 12))
    ref.set(keys.ACTION, td.get(keys.EXPERT_CHUNK))
    out, ref_out = env.step(td)["next"], twin.step(ref)["next"]
    assert bool(out.get(keys.EXPERT_EXECUTED))
    torch.testing.assert_close(out.get(keys.STATE), ref_out.get(keys.STATE), rtol=0, atol=0)
    with pytest.raises(ValueError, match="beta"):
        set_beta(env, 1.5)
    with pytest.raises(ValueError, match="expert_relabel"):
        set_beta(twin, 0.5)


def test_beta_and_rho_schedules_follow_their_formulas():
    kw = dict(start=0.8, end=0.1, decay=0.5)
    assert [beta_at("fixed", k, 5, **kw) for k in range(3)] == [0.8, 0.8, 0.8]
    assert [beta_at("linear", k, 5, **kw) for k in range(5)] == pytest.approx([0.8, 0.625, 0.45, 0.275, 0.1])
    assert [beta_at("exp", k, 5, **kw) for k in range(4)] == pytest.approx([0.8, 0.4, 0.2, 0.1])
    assert beta_at("adaptive", 0, 5, **kw) == 0.8
    assert beta_at("adaptive", 1, 5, ssr=50.0, **kw) == pytest.approx(0.4)
    assert beta_at("adaptive", 1, 5, ssr=100.0, **kw) == pytest.approx(0.1)
    rk = dict(value=0.3, lo=0.1, hi=0.9)
    assert rho_for("fixed", 3, 10, **rk) == 0.3
    assert [rho_for("paper", k, 10, **rk) for k in (0, 6, 8, 10)] == pytest.approx([0.0, 0.0, 0.2, 0.5])
    assert rho_for("adaptive", 0, 10, **rk) == 0.9
    assert rho_for("adaptive", 1, 10, sem_acc=70.0, **rk) == pytest.approx(0.3)
    assert rho_for("adaptive", 1, 10, sem_acc=99.0, **rk) == pytest.approx(0.1)
    with pytest.raises(ValueError, match="beta schedule"):
        beta_at("cosine", 0, 5, **kw)


def _rows(n: int, onpolicy: bool) -> TensorDict:
    return TensorDict({"onpolicy": torch.full((n,), onpolicy), "x": torch.arange(n)}, [n])


def test_replay_mix_ratio_holds():
    mix = MixedReplay(_rows(100, False), capacity=50, ratio=0.25)
    assert not mix.sample(40).get("onpolicy").any()  # nothing on-policy yet: all offline
    mix.extend(_rows(30, True))
    for _ in range(5):
        assert int(mix.sample(40).get("onpolicy").sum()) == 10
    with pytest.raises(ValueError, match="ratio"):
        MixedReplay(_rows(4, False), capacity=4, ratio=1.5)


def _ticks(stages, decisions, n_decisions) -> TensorDict:
    """A ``[1 env, T]`` batch: the true stage count, the gate's decision and the decision index per tick."""
    t = len(stages)
    done = torch.zeros(1, t, 4, dtype=torch.bool)
    for i, n in enumerate(stages):
        done[0, i, :n] = True
    td = TensorDict({}, [1, t])
    td.set(keys.STAGE_DONE, done)
    td.set(keys.GATE_DECISION, torch.tensor([decisions]))
    td.set(keys.N_DECISIONS, torch.tensor([n_decisions]))
    return td


def test_stage_labels_are_the_oracle_gates_decisions_from_the_policys_history():
    labeler = StageLabels()
    # the stage count at each tick, the policy's decisions (its first is the forced UPDATE)
    labels, valid = labeler(_ticks([0, 0, 1, 1, 1, 2], [1, 1, 0, 1, 0, 0], [0, 1, 2, 3, 4, 5]))
    # tick 1: an UPDATE at count 0 -> count unchanged: KEEP; tick 2: 0 -> 1 UPDATE (the policy kept);
    # tick 3: still 1 != 0 (the last UPDATE's): UPDATE; tick 4: 1 == 1 after the tick-3 UPDATE: KEEP
    assert labels.tolist() == [[1, 0, 1, 1, 0, 1]]
    assert valid.tolist() == [[False] + [True] * 5]  # the first: no UPDATE before it (never a target)
    # carried into the next batch: the last UPDATE (tick 3) saw count 1; an episode reset restarts it
    labels, valid = labeler(_ticks([2, 0, 0], [0, 1, 0], [6, 0, 1]))
    assert labels.tolist() == [[1, 1, 0]] and valid.all()
    fresh, valid = StageLabels()(_ticks([1, 1], [0, 0], [3, 4]))  # after a resume: no UPDATE seen yet
    assert not valid.any()
    with pytest.raises(ValueError, match=r"stage labels need an \[envs, time\] collector batch"):
        StageLabels()(_ticks([0], [1], [0])[0])


@pytest.fixture(scope="module")
def pretrained(tmp_path_factory):
    policy = make_policy(make_torchrl_env(TASK), "tiny", gate="oracle_state")
    path = tmp_path_factory.mktemp("pre") / "run"
    save_policy(policy, path / "checkpoint")
    return path


def test_onpolicy_samples_hold_the_truth_and_the_expert_chunk(pretrained):
    policy = load_policy(pretrained)  # oracle_state: the carried state is the truth, updated on changes
    env = make_torchrl_env(
        TASK,
        num_envs=2,
        expert_relabel=True,
        beta=1.0,
        max_episode_steps=200,
        tokenizer=policy.tokenizer,
        text=False,
    )
    collector = Collector(
        env,
        policy,
        frames_per_batch=40,
        total_frames=40,
        split_trajs=False,
        auto_register_policy_transforms=False,
    )
    data = next(iter(collector))
    collector.shutdown()
    samples = onpolicy_samples(data, policy.tokenizer)
    flat = data.reshape(-1)
    torch.testing.assert_close(samples.get(keys.ACTION), flat.get(keys.EXPERT_CHUNK))
    torch.testing.assert_close(samples.get(("cond", "true", "subtask")), flat.get(keys.TRUE_SUBTASK))
    valid = samples.get(("target", "valid"))
    # the oracle carries the truth of the previous tick: relabelled UPDATE == the true stage changed
    torch.testing.assert_close(
        samples.get(("target", "decision"))[valid], flat.get(keys.STAGE_CHANGED)[valid].long()
    )
    assert flat.get(keys.STAGE_CHANGED)[valid].any() and not valid.all()
    # the oracle_state gate takes the oracle gate's decisions: the stage labels are its own decisions
    oracle = StageLabels()(data)
    staged = onpolicy_samples(data, policy.tokenizer, oracle)
    later = staged.get(("target", "valid"))
    torch.testing.assert_close(staged.get(("target", "decision"))[later], flat.get(keys.GATE_DECISION)[later])
    stats = collection_stats(data, oracle)
    assert stats["oracle_agree"] == 100.0 and stats["late_share"] == stats["needless_share"] == 0.0
    phys, sem, exposed = training_views(samples, rho=1.0)
    torch.testing.assert_close(phys.get(keys.SEM_SUBTASK), samples.get(("cond", "predicted", "subtask")))
    torch.testing.assert_close(sem.get(keys.SEM_SUBTASK), samples.get(("prev", "subtask")))
    assert exposed.all()
    phys0, _, exposed0 = training_views(samples, rho=0.0)
    assert not exposed0.any()
    torch.testing.assert_close(phys0.get(keys.SEM_SUBTASK), samples.get(("cond", "true", "subtask")))


@pytest.fixture(scope="module")
def demos(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demos")
    make_demos(
        DemosConfig(tasks=[TASK], episodes=3, workers=1, val_fraction=0.34, out=str(out)), progress=False
    )
    return out


def _tiny_run(checkpoint: Path, demos: Path, out: Path, **algo) -> ExposureConfig:
    """A run of a few replanning steps of two envs on ``demos`` (``algo``: ExposureAlgo overrides)."""
    small = dict(iterations=1, num_envs=2, frames_per_batch=8, updates=2, batch_size=4, offline_samples=16)
    small |= dict(buffer_size=64, data=[str(demos)])
    return ExposureConfig(
        checkpoint=str(checkpoint),
        tasks=[TASK],
        max_steps=SHORT,
        out=str(out),
        threads=1,
        algo=ExposureAlgo(**(small | algo)),
    )


def test_exposure_run_writes_a_loadable_checkpoint_and_logs(pretrained, demos, tmp_path):
    cfg = _tiny_run(pretrained, demos, tmp_path / "x", iterations=2, beta=0.5, checkpoint_every=1)
    algo = cfg.algo
    before = load_policy(pretrained).model.state_dict()
    result = finetune(cfg, progress=False)
    out = tmp_path / "x"
    policy = load_policy(out)
    assert policy.gate.spec == "event"
    changed = [k for k, v in policy.model.state_dict().items() if not torch.equal(v, before[k])]
    assert changed and not any(k.startswith("teacher.") for k in changed)
    rows = [json.loads(line) for line in (out / "history.jsonl").read_text().splitlines()]
    assert [r["iteration"] for r in rows] == [1, 2]
    assert rows[0]["beta"] == 0.5 and rows[1]["beta"] == pytest.approx(0.0)  # linear 0.5 -> 0 over 2
    assert rows[1]["onpolicy_share"] == pytest.approx(0.5)
    for key in ("rho", "sem_acc", "expert_executed", "action", "decision"):
        assert key in rows[-1]
    assert (out / "plots" / "exposure.png").is_file() and len(result["history"]) == 2
    # resume: one more iteration continues from the saved one, with the on-policy buffer
    resumed = finetune(
        ExposureConfig(
            **{**cfg.__dict__, "resume": True, "algo": ExposureAlgo(**{**algo.__dict__, "iterations": 3})}
        ),
        progress=False,
    )
    assert [r["iteration"] for r in resumed["history"]] == [1, 2, 3]
    assert resumed["history"][2]["onpolicy_buffer"] == 24


def test_semantic_only_exposure_trains_the_semantic_path_alone(demos, tmp_path):
    path = tmp_path / "pre"
    env = make_torchrl_env(TASK)
    save_policy(make_policy(env, "tiny", gate="event", separate_semantic=True), path / "checkpoint")

    def cfg(checkpoint, **over):
        return _tiny_run(checkpoint, demos, tmp_path / "x", **({"beta": 0.0, "train": "semantic"} | over))

    before = load_policy(path).model.state_dict()
    finetune(cfg(path), progress=False)
    after = load_policy(tmp_path / "x").model.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    assert any(k.startswith("sem_planner.decision_head.") for k in changed), changed
    assert changed and all(k.startswith(("sem_encoder.", "sem_planner.")) for k in changed), changed
    shared = tmp_path / "shared"
    save_policy(make_policy(env, "tiny", gate="event"), shared / "checkpoint")
    with pytest.raises(ValueError, match="algo.train=semantic needs a model with separate_semantic=true"):
        finetune(cfg(shared), progress=False)
    with pytest.raises(ValueError, match=r"unknown algo.train 'action'; valid: all, semantic, decision"):
        finetune(cfg(path, train="action"), progress=False)
    with pytest.raises(ValueError, match=r"unknown algo.decision_labels 'sync'; valid: state, stage"):
        finetune(cfg(path, decision_labels="sync"), progress=False)


def test_decision_only_exposure_trains_the_decision_head_alone_on_stage_labels(demos, tmp_path):
    path = tmp_path / "pre"
    save_policy(make_policy(make_torchrl_env(TASK), "tiny", gate="event"), path / "checkpoint")
    cfg = _tiny_run(
        path, demos, tmp_path / "x", updates=3, beta=0.0, lr=1e-2, train="decision", decision_labels="stage"
    )
    before = load_policy(path).model.state_dict()
    result = finetune(cfg, progress=False)
    after = load_policy(tmp_path / "x").model.state_dict()
    changed = {k for k in before if not torch.equal(before[k], after[k])}
    assert changed and all(k.startswith("planner.decision_head.") for k in changed), changed
    row = result["history"][-1]
    assert 0.0 <= row["oracle_agree"] <= 100.0 and row["decision"] == row["total"]


def test_demo_tasks_rehearse_tasks_the_rollouts_do_not_visit(pretrained, tmp_path):
    data = tmp_path / "demos"
    two = DemosConfig(tasks=[TASK, "drawer"], episodes=2, workers=1, val_fraction=0.5, out=str(data))
    make_demos(two, progress=False)
    default = _tiny_run(pretrained, data, tmp_path / "y")
    assert offline_demos(default, progress=False).tasks == [TASK]  # the rolled-out tasks only
    cfg = _tiny_run(pretrained, data, tmp_path / "x", demo_tasks=["drawer", TASK])
    demos = offline_demos(cfg, progress=False)
    assert demos.tasks == ["drawer", TASK] and set(demos.frame_tasks.tolist()) == {"drawer", TASK}
    finetune(cfg, progress=False)
    info = json.loads((tmp_path / "x" / "checkpoint" / "policy.json").read_text())["extra"]["finetune"]
    assert info["tasks"] == [TASK] and info["demo_tasks"] == ["drawer", TASK]
    with pytest.raises(ValueError, match=r"unknown algo.demo_tasks \['press'\]; valid tasks: "):
        finetune(_tiny_run(pretrained, data, tmp_path / "z", demo_tasks=["press"]), progress=False)


@pytest.mark.parametrize(
    "algo, key", [("ppo_gate", "kl_coef"), ("sb3", "learner"), ("exposure", "beta_schedule")]
)
def test_finetune_command_line_composes_each_algo(algo, key, capsys):
    from cogwam_rl.cli import main

    assert main(["finetune", "--print-config", f"algo={algo}", "checkpoint=x"]) == 0
    text = capsys.readouterr().out
    assert f"name: {algo}" in text and key in text
    assert main(["finetune", "algo=nope", "checkpoint=x"]) == 2
