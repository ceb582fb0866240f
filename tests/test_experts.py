"""Scripted experts complete every stage, take over mid-task, and a random policy does not succeed."""

from __future__ import annotations

import numpy as np
import pytest

import cogwam_rl.envs as E
from cogwam_rl.envs.expert_eval import (
    ExpertCheckConfig,
    check_experts,
    format_table,
    run_expert_episode,
    run_random_episode,
)

TASKS = E.list_tasks()


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("variant", ["std", "rand"])
def test_expert_completes_every_stage(task, variant):
    for seed in (0, 1, 2):
        res = run_expert_episode(task, seed, variant=variant)
        assert res.success, res
        assert all(s > 0 for s in res.stage_done_step)
        assert res.stage_done_step == sorted(res.stage_done_step)


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("perturb", ["random", "mid_stage"])
def test_fresh_expert_takes_over_from_a_perturbed_state(task, perturb):
    results = [run_expert_episode(task, seed, perturb) for seed in (3, 4)]
    assert all(r.success for r in results), results


@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("variant", ["std", "rand"])
def test_random_policy_does_not_succeed(task, variant):
    for seed in (0, 1):
        assert not run_random_episode(task, seed, variant=variant).success


def test_expert_noise_is_seeded_and_bounded():
    env = E.make("handover")
    obs, info = env.reset(seed=0)
    a1 = E.make_expert(env, noise_std=0.3, seed=1).act(obs, info)
    a2 = E.make_expert(env, noise_std=0.3, seed=1).act(obs, info)
    assert (a1 == a2).all() and abs(a1).max() <= 1.0


def test_check_experts_summary(tmp_path):
    cfg = ExpertCheckConfig(
        tasks=["handover"], episodes=2, perturbed=1, random_episodes=1, out=str(tmp_path / "experts.json")
    )
    summary = check_experts(cfg, progress=False)
    entry = summary["tasks"]["handover/std"]
    assert entry["none"]["episodes"] == 2 and entry["perturbed"]["episodes"] == 2
    assert len(entry["stage_steps"]) == 4
    assert "handover/std" in format_table(summary) and (tmp_path / "experts.json").exists()


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
@pytest.mark.parametrize("variant", ["std", "rand"])
def test_success_tables_100_seeds(task, variant):
    """The suite's targets: >= 95% from reset (100 seeds), >= 80% from perturbed states (50 random starts
    + 50 half-done stages), a random policy on none of 20 seeds (``cogwam-rl experts`` reports them)."""
    cfg = ExpertCheckConfig(
        tasks=[task], variants=[variant], episodes=100, perturbed=50, random_episodes=20, out=""
    )
    entry = check_experts(cfg, progress=False)["tasks"][f"{task}/{variant}"]
    assert entry["none"]["success_rate"] >= 0.95, entry["none"]["failures"]
    assert entry["perturbed"]["success_rate"] >= 0.80
    assert entry["random_policy"]["successes"] == 0


def test_rest_jitter_redraws_idle_rest_poses_per_stage_and_the_expert_still_succeeds():
    """``rest_jitter``: an idle arm waits at HOME plus an offset in the documented box, drawn anew at every
    stage change; at 0 it waits exactly at HOME; every task's expert still completes."""
    from cogwam_rl.envs.layout import HOME

    j = 0.05
    for task in TASKS:
        env = E.make(task)
        obs, info = env.reset(seed=0)
        expert = E.make_expert(env, seed=0, rest_jitter=j)
        assert (E.make_expert(env, seed=0).rest_pose("left") == np.asarray(HOME["left"])).all()
        rests, near = {}, []
        done = False
        while not done:
            stage = info["stage_index"]
            for arm in ("left", "right"):
                rests.setdefault((stage, arm), expert.rest_pose(arm))
            obs, _, term, trunc, info = env.step(expert.act(obs, info))
            done = term or trunc
            if task == "sequence_press" and info["stage_index"] == stage:
                idle = "right" if info["subtask"].startswith("left") else "left"
                near.append(np.linalg.norm(expert.ee(idle) - rests[(stage, idle)]))
        assert info["success"], task
        offsets = {k: v - np.asarray(HOME[k[1]]) for k, v in rests.items()}
        for off in offsets.values():
            assert abs(off[0]) <= j and abs(off[1]) <= j and -2 * j <= off[2] <= j / 2
        left = [off for (_, arm), off in offsets.items() if arm == "left"]
        assert len({tuple(o) for o in left}) == len(left) > 1  # a new offset at every stage
        if task == "sequence_press":  # the idle arm really goes there: within 1.5 cm at some step
            assert min(near) < 0.015


def test_rest_jitter_must_be_non_negative():
    env = E.make("drawer")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="rest_jitter"):
        E.make_expert(env, rest_jitter=-0.01)
