"""Closed-loop evaluation: known answers for the metrics and the paired bootstrap, and the real rollouts,
cache, outputs, media and command line on a tiny untrained policy with short episodes."""

from __future__ import annotations

import json
import sys
import warnings

import numpy as np
import pytest
import torch

from cogwam_rl.algos.eval import (
    EvalConfig,
    compare,
    compare_table,
    evaluate,
    evaluate_policy,
    format_table,
    group_metrics,
    needless_update_ticks,
    needless_updates,
    paired_difference,
    run_episodes,
    summarize,
    transition_delays,
    write_media,
)
from cogwam_rl.algos.eval import evaluation as evaluation_module
from cogwam_rl.algos.eval.cache import EpisodeCache, device_tag
from cogwam_rl.cli import main
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.policy import load_policy, make_policy, save_policy
from cogwam_rl.seeds import seed_for

TASK = "sequence_press"
SEEDS = [seed_for("evaluation", i) for i in range(3)]
SHORT = 30  # control steps: 3 replanning steps; sequence_press's first stage completes at step 10


def _record(seed=0, **kw) -> dict:
    """A synthetic episode record (the fields ``rollout`` writes)."""
    r = {
        "task": TASK,
        "variant": "std",
        "seed": seed,
        "gate": "event",
        "semantic": True,
        "success": False,
        "ssr": 0.0,
        "score": 0.0,
        "unstable": False,
        "length": 100,
        "steps": 10,
        "calls": 12,
        "regen": 2,
        "tokens": 40,
        "parse_fail": 0,
        "decide_ms": 1.0,
        "generate_ms": 2.0,
        "act_ms": 3.0,
        "boundaries": [],
        "updates": [0],
        "sem_correct": 5,
        "sem_steps": 10,
    }
    return r | kw


def _untimed(record: dict) -> dict:
    return {k: v for k, v in record.items() if k not in ("decide_ms", "generate_ms", "act_ms")}


# -- metrics: known answers -----------------------------------------------------------------------
def test_success_rate_excludes_unstable_episodes():
    records = [
        _record(0, success=True, ssr=1.0, score=100.0),
        _record(1, ssr=0.5, score=40.0),
        _record(2, success=True, ssr=1.0, score=100.0, unstable=True),
        _record(3, ssr=0.0, score=10.0),
    ]
    m = group_metrics(records)
    assert m["episodes"] == 4 and m["unstable"] == 1
    assert m["sr"] == pytest.approx(100 / 3) and m["ssr"] == pytest.approx(50.0)
    assert m["score"] == pytest.approx(50.0)
    assert m["regen_per_episode"] == 2.0 and m["calls_per_episode"] == 12.0
    assert m["tokens_per_step"] == pytest.approx(4.0) and m["sem_acc"] == pytest.approx(50.0)
    assert m["latency_ms"] == pytest.approx(6.0)


def test_latency_is_weighted_by_replanning_steps():
    m = group_metrics([_record(0, steps=1, decide_ms=10.0), _record(1, steps=3, decide_ms=2.0)])
    assert m["decide_ms"] == pytest.approx((10.0 + 3 * 2.0) / 4)


def test_transition_delay_on_a_synthetic_tick_list():
    delays, missed = transition_delays([10, 40, 70], [0, 20, 40, 90])
    assert delays == [10, 0, 20] and missed == 0
    assert transition_delays([50, 60], [0, 20, 50]) == ([0], 1)  # no UPDATE after the boundary at 60
    m = group_metrics([_record(0, boundaries=[10, 40, 70], updates=[0, 20, 40, 90])])
    assert m["delay_steps"] == pytest.approx(10.0) and m["delay_ms"] == pytest.approx(400.0)
    assert m["transitions"] == 3 and m["missed_transitions"] == 0


def test_needless_updates_on_a_synthetic_tick_list():
    # 0: forced first; 20: first at/after the boundary at 10; 30 and 60: nobody asked; 80: first after 70
    assert needless_updates([10, 70], [0, 20, 30, 60, 80]) == 2
    assert needless_updates([10, 15], [0, 20]) == 0  # two boundaries in one interval need one UPDATE
    assert needless_updates([], [0]) == 0 and needless_updates([50], [0, 10]) == 1  # 10 comes before it
    assert needless_update_ticks([10, 70], [0, 20, 30, 60, 80]) == [30, 60]
    assert needless_update_ticks([50], [10, 0, 10]) == [10]  # sorted, each tick once
    records = [
        _record(0, success=True, boundaries=[10], updates=[0, 10]),
        _record(1, boundaries=[10], updates=[0, 10, 20, 30, 40]),
        _record(2, boundaries=[10], updates=[0, 10, 20], unstable=True),
    ]
    m = group_metrics(records)
    assert m["needless_per_episode"] == pytest.approx(4 / 3)
    assert m["needless_success_per_episode"] == 0.0 and m["needless_failed_per_episode"] == 3.0
    table = format_table({"gate": "event", "metrics": {"groups": {"t/std": m}, "overall": m}})
    note = (
        "needless UPDATEs / ep (no transition asked for them): 1.33 (successful episodes 0.00, failed 3.00)"
    )
    assert note in table


def test_noop_updates_are_counted_per_outcome_and_absent_from_older_records():
    records = [
        _record(0, success=True, updates=[0, 10], noop_updates=[]),
        _record(1, updates=[0, 10, 20, 30], noop_updates=[20, 30]),
        _record(2, updates=[0, 10], noop_updates=[10], unstable=True),
    ]
    m = group_metrics(records)
    assert m["noop_per_episode"] == pytest.approx(1.0)  # (0 + 2 + 1) / 3, the unstable one included
    assert m["noop_success_per_episode"] == 0.0 and m["noop_failed_per_episode"] == 2.0
    table = format_table({"gate": "event", "metrics": {"groups": {"t/std": m}, "overall": m}})
    assert (
        "UPDATEs that wrote the state back unchanged / ep: 1.00 (successful episodes 0.00, failed 2.00)"
        in table
    )
    older = group_metrics([*records, _record(3, updates=[0])])  # cached before the field existed
    assert older["noop_per_episode"] is None and "wrote the state back" not in format_table(
        {"gate": "event", "metrics": {"groups": {"t/std": older}, "overall": older}}
    )


def test_oracle_timing_has_zero_delay_by_construction():
    boundaries = [10, 50, 120]
    m = group_metrics([_record(0, boundaries=boundaries, updates=[0, *boundaries])])
    assert m["delay_steps"] == 0.0 and m["delay_ms"] == 0.0 and m["needless_per_episode"] == 0.0


def test_model_without_semantic_state_reports_na():
    rec = _record(0, semantic=False, calls=0, regen=0, tokens=0, updates=[], boundaries=[10])
    m = group_metrics([rec])
    assert m["sem_acc"] is None and m["delay_steps"] is None and m["regen_per_episode"] is None
    assert m["needless_per_episode"] is None and m["needless_failed_per_episode"] is None
    table = format_table({"gate": "event", "metrics": {"groups": {"t/std": m}, "overall": m}})
    assert table.count("n/a") >= 4


# -- paired statistics ----------------------------------------------------------------------------
def test_constant_difference_gives_a_zero_width_interval():
    b = [_record(s, score=float(s)) for s in range(20)]
    a = [_record(s, score=float(s) + 5.0) for s in range(20)]
    d = paired_difference(a, b, metric="score", n_boot=500)
    assert d["mean"] == d["lo"] == d["hi"] == pytest.approx(5.0) and d["n"] == 20


def test_paired_bootstrap_matches_a_direct_computation():
    rng = np.random.default_rng(1)
    sa, sb = rng.random(15) < 0.6, rng.random(15) < 0.4
    a = [_record(s, success=bool(sa[s])) for s in range(15)]
    b = [_record(s, success=bool(sb[s])) for s in reversed(range(15))]  # order does not matter
    d = paired_difference({"episodes": a}, b, n_boot=2000, seed=3, ci=0.9)
    diff = 100.0 * (sa.astype(float) - sb.astype(float))
    means = diff[np.random.default_rng(3).integers(0, 15, (2000, 15))].mean(1)
    assert d["mean"] == pytest.approx(diff.mean())
    assert (d["lo"], d["hi"]) == pytest.approx(tuple(np.quantile(means, [0.05, 0.95])))


def test_bootstrap_interval_of_one_arm_matches_a_direct_computation_and_refuses_empty_input():
    from cogwam_rl.algos.eval.metrics import bootstrap_interval

    won = 100.0 * (np.random.default_rng(2).random(30) < 0.5)
    means = won[np.random.default_rng(7).integers(0, 30, (3000, 30))].mean(1)
    assert bootstrap_interval(won, n_boot=3000, seed=7) == pytest.approx(
        tuple(np.quantile(means, [0.025, 0.975]))
    )
    assert bootstrap_interval(np.full(10, 40.0), n_boot=200) == (40.0, 40.0)
    with pytest.raises(ValueError, match="non-empty 1-D"):
        bootstrap_interval(np.array([]))


def test_pairs_with_an_unstable_side_are_dropped():
    a = [_record(s, success=True, unstable=s == 0) for s in range(4)]
    b = [_record(s, unstable=s == 1) for s in range(4)]
    d = paired_difference(a, b, n_boot=100)
    assert d["n"] == 2 and d["dropped"] == 2 and d["mean"] == 100.0


def test_mismatched_seeds_raise():
    with pytest.raises(ValueError, match=r"same episodes .* 1 only in a"):
        paired_difference([_record(0), _record(1)], [_record(0), _record(2)])


def test_compare_and_compare_table():
    def result(successes):
        eps = [_record(s, success=bool(x), ssr=float(x)) for s, x in enumerate(successes)]
        return {"gate": "g", "episodes": eps, "metrics": summarize(eps)}

    sync, event = result([0, 0, 1, 0]), result([1, 0, 1, 1])
    c = compare(event, sync, n_boot=200)
    assert c["overall"]["mean"] == pytest.approx(50.0) and list(c["groups"]) == [f"{TASK}/std"]
    table = compare_table({"sync": sync, "event": event}, baseline="sync", n_boot=200)
    assert "| sync | 25.0 | baseline |" in table and "| event | 75.0 | +50.0 [" in table
    with pytest.raises(ValueError, match="baseline 'oracle'"):
        compare_table({"sync": sync}, baseline="oracle")


# -- real rollouts ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    env = make_torchrl_env(TASK)
    policy = make_policy(env, "tiny", gate="event")
    path = tmp_path_factory.mktemp("run") / "run"
    save_policy(policy, path / "checkpoint", extra={"tasks": [TASK]})
    return path


def _cfg(checkpoint, tmp_path, **kw) -> EvalConfig:
    base = dict(
        checkpoint=str(checkpoint),
        episodes=2,
        max_steps=SHORT,
        workers=1,
        out=str(tmp_path / "out"),
        cache=str(tmp_path / "cache"),
    )
    return EvalConfig(**(base | kw))


def test_evaluate_writes_records_outputs_and_reuses_the_cache(checkpoint, tmp_path, monkeypatch):
    rolled = []

    def counting(policy, task, variant, seeds, **kw):
        rolled.extend(seeds)
        return run_episodes(policy, task, variant, seeds, **kw)

    monkeypatch.setattr(evaluation_module, "run_episodes", counting)
    result = evaluate(_cfg(checkpoint, tmp_path), progress=False)
    assert result["tasks"] == [TASK]  # the checkpoint's recorded tasks
    assert rolled == SEEDS[:2] and result["timing"]["episodes_run"] == 2
    rec = result["episodes"][0]
    assert rec["seed"] == SEEDS[0] and rec["length"] == SHORT and rec["steps"] == 3
    assert rec["ticks"] == [0, 10, 20] and rec["decisions"][0] == 1 and rec["updates"][0] == 0
    assert rec["boundaries"] == [10] and len(rec["stage_texts"]) == 2  # "observe the order" ends at 10
    assert rec["calls"] == rec["steps"] + rec["regen"]  # a decision per step, a generation per UPDATE
    assert rec["sem_steps"] == 3 and 0 <= rec["sem_correct"] <= 3 and rec["regen"] >= 1
    assert rec["decide_ms"] > 0 and rec["act_ms"] > 0 and isinstance(rec["unstable"], bool)
    out = tmp_path / "out"
    data = json.loads((out / "metrics.json").read_text())
    assert data["config"]["episodes"] == 2 and len(data["episodes"]) == 2 and "traces" not in data
    assert data["metrics"]["groups"][f"{TASK}/std"]["episodes"] == 2
    assert (out / "episodes.csv").read_text().count("\n") == 3
    assert "| sequence_press |" in (out / "metrics.md").read_text()
    assert (out / "timelines" / f"{TASK}_std_{SEEDS[0]}.png").stat().st_size > 1000

    again = evaluate(_cfg(checkpoint, tmp_path, episodes=3), progress=False)
    assert rolled == SEEDS[:3]  # only the new seed ran
    assert again["timing"]["episodes_cached"] == 2 and again["episodes"][:2] == result["episodes"]


def test_evaluate_warns_when_the_checkpoint_was_trained_on_an_older_task_version(tmp_path):
    from cogwam_rl.envs import task_versions

    policy = make_policy(make_torchrl_env(TASK), "tiny", gate="event")
    current = task_versions([TASK])
    old = {TASK: current[TASK] - 1}
    for name, versions in (("old", old), ("current", current)):
        save_policy(
            policy, tmp_path / name / "checkpoint", extra={"tasks": [TASK], "task_versions": versions}
        )
    cfg = dict(episodes=1, max_steps=10)
    with pytest.warns(
        UserWarning, match=rf"trained on {TASK} v{old[TASK]}; this code's {TASK} is v{current[TASK]}"
    ):
        evaluate(_cfg(tmp_path / "old", tmp_path, **cfg), progress=False)
    with warnings.catch_warnings():
        warnings.filterwarnings("error", message=".*trained on")
        evaluate(_cfg(tmp_path / "current", tmp_path, **cfg), progress=False)


def test_a_task_outside_the_checkpoints_vocabulary_fails_before_any_rollout(tmp_path, monkeypatch):
    from cogwam_rl.envs import suite_texts
    from cogwam_rl.tokenizer import Tokenizer

    env = make_torchrl_env(TASK, tokenizer=Tokenizer.build(suite_texts([TASK])))
    save_policy(make_policy(env, "tiny"), tmp_path / "run" / "checkpoint", extra={"tasks": [TASK]})
    monkeypatch.setattr(evaluation_module, "evaluate_policy", lambda *a, **k: pytest.fail("rolled out"))
    with pytest.raises(ValueError, match="cannot encode task 'fill_box'"):
        evaluate(_cfg(tmp_path / "run", tmp_path, tasks=["fill_box"]), progress=False)


def test_noise_scale_is_recorded_and_keys_its_own_cache(checkpoint, tmp_path):
    base = evaluate(_cfg(checkpoint, tmp_path, episodes=1), progress=False)
    det = evaluate(_cfg(checkpoint, tmp_path, episodes=1, noise_scale=0.0), progress=False)
    assert det["timing"]["episodes_run"] == 1  # not served from the noise_scale=1 records
    assert det["episodes"][0]["seed"] == base["episodes"][0]["seed"]
    assert "sampler noise x0" in (tmp_path / "out" / "metrics.md").read_text()
    again = evaluate(_cfg(checkpoint, tmp_path, episodes=1, noise_scale=0.0), progress=False)
    assert again["timing"]["episodes_cached"] == 1 and again["episodes"] == det["episodes"]


def test_a_gpu_keys_its_own_cache_and_the_cpu_keeps_the_earlier_keys(tmp_path):
    common = dict(model="m", gate="event", max_steps=0, workers=1)
    before = EpisodeCache(tmp_path, **common)  # as keyed before devices entered the key
    assert EpisodeCache(tmp_path, **common, device=device_tag(torch.device("cpu"))).key == before.key
    gpu = EpisodeCache(tmp_path, **common, device="cuda:NVIDIA H100 80GB HBM3")
    other = EpisodeCache(tmp_path, **common, device="cuda:NVIDIA A100-SXM4-40GB")
    assert len({before.key, gpu.key, other.key}) == 3


def test_the_cpu_thread_count_keys_its_own_cache_and_one_thread_keeps_the_earlier_keys(tmp_path):
    common = dict(model="m", gate="event", max_steps=0, workers=1)
    before = EpisodeCache(tmp_path, **common)  # as keyed before the thread count entered the key
    assert EpisodeCache(tmp_path, **common, threads=1).key == before.key
    two, four = EpisodeCache(tmp_path, **common, threads=2), EpisodeCache(tmp_path, **common, threads=4)
    assert len({before.key, two.key, four.key}) == 3
    gpu = dict(common, device="cuda:NVIDIA H100 80GB HBM3")  # a GPU's numerics do not follow CPU threads
    assert EpisodeCache(tmp_path, **gpu, threads=2).key == EpisodeCache(tmp_path, **gpu).key
    with pytest.raises(ValueError, match="threads must be >= 1"):
        EpisodeCache(tmp_path, **common, threads=0)


def test_evaluate_keys_the_cache_by_the_runs_thread_count(checkpoint, tmp_path):
    one = evaluate(_cfg(checkpoint, tmp_path, episodes=1, threads=1), progress=False)
    two = evaluate(_cfg(checkpoint, tmp_path, episodes=1, threads=2), progress=False)
    assert one["timing"]["episodes_run"] == 1 and two["timing"]["episodes_run"] == 1  # not served across
    assert one["cache"] != two["cache"]
    again = evaluate(_cfg(checkpoint, tmp_path, episodes=1, threads=2), progress=False)
    assert again["timing"]["episodes_cached"] == 1 and again["cache"] == two["cache"]


def test_expert_beta_1_lets_the_scripted_expert_act_and_keys_its_own_cache(checkpoint, tmp_path):
    """The untrained policy fails; with the expert executing every chunk the same seed succeeds, while the
    policy still decided and generated at every tick."""
    own = evaluate(_cfg(checkpoint, tmp_path, episodes=1, max_steps=0, gate="oracle"), progress=False)
    expert = evaluate(
        _cfg(checkpoint, tmp_path, episodes=1, max_steps=0, gate="oracle", expert_beta=1.0), progress=False
    )
    assert expert["timing"]["episodes_run"] == 1  # not served from the policy's own records
    a, b = own["episodes"][0], expert["episodes"][0]
    assert a["seed"] == b["seed"] and not a["success"] and b["success"]
    assert b["steps"] == len(b["decisions"]) > 1 and b["sem_steps"] == b["steps"] and b["regen"] >= 2
    assert "the scripted expert acting on 100% of the steps" in (tmp_path / "out" / "metrics.md").read_text()


def test_the_trace_of_an_expert_acted_episode_holds_the_executed_chunks_and_replays_faithfully(checkpoint):
    from cogwam_rl.algos.eval.video import replay_frames

    policy = load_policy(checkpoint, gate="oracle")
    result = evaluate_policy(policy, [TASK], ["std"], SEEDS[:1], expert_beta=1.0, trace_episodes=1)
    record = result["episodes"][0]
    trace = next(iter(result["traces"].values()))
    assert record["success"] and len(trace["actions"]) == record["length"]
    frames, faithful = replay_frames(record, trace, size=32)
    assert faithful and len(frames) == record["length"] + 1


def test_replan_interval_sets_the_ticks_and_keys_its_own_cache(checkpoint, tmp_path):
    every10 = evaluate(_cfg(checkpoint, tmp_path, episodes=1), progress=False)
    every5 = evaluate(_cfg(checkpoint, tmp_path, episodes=1, replan_interval=5), progress=False)
    assert every10["episodes"][0]["ticks"] == [0, 10, 20]
    assert every5["timing"]["episodes_run"] == 1 and every5["episodes"][0]["ticks"] == [0, 5, 10, 15, 20, 25]
    assert "replanning every 5 control steps" in (tmp_path / "out" / "metrics.md").read_text()
    same = evaluate(_cfg(checkpoint, tmp_path, episodes=1, replan_interval=10), progress=False)
    assert same["episodes"][0]["ticks"] == [0, 10, 20]  # the checkpoint's own interval, given explicitly


def test_flow_steps_sets_the_samplers_steps_and_keys_its_own_cache(checkpoint, tmp_path, monkeypatch):
    import cogwam_rl.policy as policy_module

    steps_used = []
    real = policy_module.euler_sample

    def spy(velocity, noise, *, steps, shift):
        steps_used.append(steps)
        return real(velocity, noise, steps=steps, shift=shift)

    monkeypatch.setattr(policy_module, "euler_sample", spy)
    own = load_policy(checkpoint).cfg.fm_inference_steps
    evaluate(_cfg(checkpoint, tmp_path, episodes=1), progress=False)
    assert set(steps_used) == {own}
    steps_used.clear()
    few = evaluate(_cfg(checkpoint, tmp_path, episodes=1, flow_steps=2), progress=False)
    assert few["timing"]["episodes_run"] == 1 and set(steps_used) == {2}
    assert "2 flow-matching steps per chunk" in (tmp_path / "out" / "metrics.md").read_text()
    same = evaluate(_cfg(checkpoint, tmp_path, episodes=1, flow_steps=own), progress=False)
    assert same["timing"]["episodes_cached"] == 1  # the checkpoint's own count, given explicitly


def test_records_with_one_worker_depend_only_on_their_seed(checkpoint):
    policy = load_policy(checkpoint, gate="sync")
    both = {r["seed"]: (r, t) for r, t in run_episodes(policy, TASK, "std", SEEDS[:2], max_steps=SHORT)}
    alone = run_episodes(policy, TASK, "std", SEEDS[1:2], max_steps=SHORT)[0]
    assert _untimed(alone[0]) == _untimed(both[SEEDS[1]][0])
    assert np.array_equal(alone[1]["actions"], both[SEEDS[1]][1]["actions"])


def test_noop_updates_are_the_updates_that_left_the_traced_state_unchanged(checkpoint):
    policy = load_policy(checkpoint, gate="sync")  # an UPDATE at every tick
    for record, trace in run_episodes(policy, TASK, "std", SEEDS[:2], max_steps=SHORT):
        state = list(zip(trace["memory"].tolist(), trace["subtask"].tolist(), strict=True))
        ticks = trace["tick"].tolist()
        same = [ticks[i] for i in range(1, len(ticks)) if state[i] == state[i - 1]]
        assert record["updates"] == ticks and record["noop_updates"] == same
        assert set(record["noop_updates"]) <= set(record["updates"][1:])


def test_oracle_gate_updates_at_the_observed_boundary(checkpoint):
    policy = load_policy(checkpoint, gate="oracle")
    result = evaluate_policy(policy, [TASK], ["std"], SEEDS[:1], max_steps=SHORT)
    rec = result["episodes"][0]
    assert rec["boundaries"] == [10] and rec["updates"][:2] == [0, 10]
    assert result["metrics"]["overall"]["delay_steps"] == 0.0
    never = evaluate_policy(
        load_policy(checkpoint, gate="never"), [TASK], ["std"], SEEDS[:1], max_steps=SHORT
    )
    m = never["metrics"]["overall"]
    assert never["episodes"][0]["updates"] == [] and m["delay_steps"] is None and m["missed_transitions"] == 1


def test_policy_without_semantic_state_reports_na_in_closed_loop():
    policy = make_policy(make_torchrl_env(TASK), "tiny", semantic=False)
    result = evaluate_policy(policy, [TASK], ["std"], SEEDS[:1], max_steps=SHORT)
    rec, m = result["episodes"][0], result["metrics"]["overall"]
    assert rec["updates"] == [] and rec["calls"] == 0 and rec["sem_steps"] == 0
    assert m["sem_acc"] is None and m["delay_steps"] is None and m["sr"] == 0.0
    assert "n/a" in format_table(result)


def test_batched_workers_serve_every_episode(checkpoint):
    policy = load_policy(checkpoint, gate="event")
    result = evaluate_policy(policy, [TASK], ["std"], SEEDS, workers=2, max_steps=SHORT)
    assert [r["seed"] for r in result["episodes"]] == SEEDS
    assert [r["batch_rows"] for r in result["episodes"]] == [2.0, 2.0, 1.0]


@pytest.mark.slow
def test_parallel_env_workers_give_the_serial_records(checkpoint):
    policy = load_policy(checkpoint, gate="event")
    serial = evaluate_policy(policy, [TASK], ["std"], SEEDS, workers=2, max_steps=SHORT)
    parallel = evaluate_policy(policy, [TASK], ["std"], SEEDS, workers=2, parallel=True, max_steps=SHORT)
    for a, b in zip(serial["episodes"], parallel["episodes"], strict=True):
        assert _untimed(a) == _untimed(b)


def test_video_replays_the_episode(checkpoint, tmp_path, monkeypatch):
    policy = load_policy(checkpoint, gate="sync")
    result = evaluate_policy(policy, [TASK], ["std"], SEEDS[:1], max_steps=20, trace_episodes=1)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # an unfaithful replay warns
        paths = write_media(result, tmp_path, size=64, max_steps=20)
    assert sorted(p.suffix for p in paths) == [".mp4", ".png"] and all(p.stat().st_size > 0 for p in paths)
    monkeypatch.setitem(sys.modules, "imageio", None)  # imageio missing: Pillow's GIF
    paths = write_media(result, tmp_path / "gif", size=64, timelines=False, max_steps=20)
    assert [p.suffix for p in paths] == [".gif"]


def test_cli_evaluate_prints_the_table(checkpoint, tmp_path, capsys):
    args = ["--no-progress", "evaluate", f"checkpoint={checkpoint}", "tasks=[sequence_press]", "episodes=1"]
    args += [f"max_steps={SHORT}", f"out={tmp_path}", "cache=", "timelines=false", "gate=sync"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "| sequence_press |" in out and f"written: {tmp_path}" in out
    assert (tmp_path / "metrics.json").is_file()


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("tasks=[nope]", "unknown task 'nope'"),
        ("gate=sometimes", "unknown gate spec 'sometimes'"),
        ("episodes=0", "episodes must be >= 1"),
        ("checkpoint=/nonexistent/run", "no checkpoint at /nonexistent/run"),
        ("variants=[hard]", "has no variant 'hard'"),
        ("noise_scale=-1", "noise_scale must be >= 0"),
        ("expert_beta=1.5", "expert_beta must be in [0, 1]"),
        ("replan_interval=-1", "replan_interval must be >= 0"),
        ("replan_interval=26", "replan_interval=26 exceeds the chunk length 25"),
        ("flow_steps=-1", "flow_steps must be >= 0"),
    ],
)
def test_cli_evaluate_bad_input_names_the_problem(checkpoint, tmp_path, capsys, override, message):
    args = ["--no-progress", "evaluate", f"checkpoint={checkpoint}", f"out={tmp_path}", "cache=", override]
    assert main(args) == 2
    assert message in capsys.readouterr().err


def test_compare_command_tables_paired_differences(tmp_path):
    from cogwam_rl.algos.eval import summarize
    from cogwam_rl.algos.eval.compare_runs import CompareConfig, compare_evaluations
    from cogwam_rl.atomic import write_json_atomic

    def save(name, successes):
        records = [_record(seed=i, success=s) for i, s in enumerate(successes)]
        write_json_atomic(
            tmp_path / name / "metrics.json", {"episodes": records, "metrics": summarize(records)}
        )
        return str(tmp_path / name)

    a = save("event", [True, True, False, True])
    b = save("no_state", [False, True, False, False])
    out = tmp_path / "cmp.md"
    table, diffs = compare_evaluations(CompareConfig(evals=[b, a], baseline="no_state", out=str(out)))
    assert diffs["event"]["overall"]["mean"] == pytest.approx(50.0)  # 3/4 - 1/4, in points
    assert "baseline" in table and out.is_file() and out.with_suffix(".json").is_file()
    with pytest.raises(ValueError, match="at least two"):
        compare_evaluations(CompareConfig(evals=[a]))
    with pytest.raises(ValueError, match="no evaluation"):
        compare_evaluations(CompareConfig(evals=[a, str(tmp_path / "missing")]))


def test_compare_per_task_table_gives_each_task_its_value_and_paired_difference(tmp_path):
    from cogwam_rl.algos.eval import summarize
    from cogwam_rl.algos.eval.compare_runs import CompareConfig, compare_evaluations
    from cogwam_rl.atomic import write_json_atomic

    def save(name, drawer, stack):
        records = [_record(seed=i, task="drawer", success=s) for i, s in enumerate(drawer)]
        records += [_record(seed=i, task="stack", success=s) for i, s in enumerate(stack)]
        write_json_atomic(
            tmp_path / name / "metrics.json", {"episodes": records, "metrics": summarize(records)}
        )
        return str(tmp_path / name)

    base = save("no_state", [True, False, False, False], [True, True, True, True])
    event = save("event", [True, True, True, False], [True, True, True, True])
    table, diffs = compare_evaluations(CompareConfig(evals=[base, event], n_boot=200))
    rows = {line.split(" | ")[0].strip("| "): line for line in table.splitlines() if line.startswith("| ")}
    assert "| run | drawer/std | stack/std |" in table
    assert rows["no_state"] == "| no_state | 25.0 | 100.0 |"
    assert rows["event"].startswith("| event | 75.0 (+50.0 [") and rows["event"].endswith(
        "| 100.0 (+0.0 [+0.0, +0.0]) |"
    )
    assert diffs["event"]["groups"]["drawer/std"]["mean"] == pytest.approx(50.0)
    plain, _ = compare_evaluations(CompareConfig(evals=[base, event], n_boot=200, per_task=False))
    assert "drawer/std" not in plain


def test_compare_solved_by_all_keeps_the_episodes_every_run_solved(tmp_path):
    from cogwam_rl.algos.eval import summarize
    from cogwam_rl.algos.eval.compare_runs import CompareConfig, compare_evaluations
    from cogwam_rl.atomic import write_json_atomic

    def save(name, outcomes, regens, unstable=()):
        records = [
            _record(seed=i, success=s, regen=g, unstable=i in unstable)
            for i, (s, g) in enumerate(zip(outcomes, regens, strict=True))
        ]
        write_json_atomic(
            tmp_path / name / "metrics.json", {"episodes": records, "metrics": summarize(records)}
        )
        return str(tmp_path / name)

    # seed 0 solved by both; seed 1 only by oracle; seed 2 by both but unstable in event; seed 3 by neither
    oracle = save("oracle", [True, True, True, False], [3, 3, 3, 2])
    event = save("event", [True, False, True, False], [4, 9, 5, 9], unstable=(2,))
    table, diffs = compare_evaluations(
        CompareConfig(evals=[oracle, event], metric="regen", solved_by_all=True)
    )
    assert diffs["event"]["overall"]["n"] == 1 and diffs["event"]["overall"]["mean"] == pytest.approx(1.0)
    assert "Only the 1 of 4 episodes that every run solved" in table
    _, everything = compare_evaluations(CompareConfig(evals=[oracle, event], metric="regen"))
    assert everything["event"]["overall"]["mean"] == pytest.approx(
        (1 + 6 + 7) / 3
    )  # unstable seed 2 left out
    never = save("never", [False] * 4, [1] * 4)
    with pytest.raises(ValueError, match="no episode is solved by every run"):
        compare_evaluations(CompareConfig(evals=[oracle, never], solved_by_all=True))
    other = save("other", [True], [1])
    with pytest.raises(ValueError, match="the same"):
        compare_evaluations(CompareConfig(evals=[oracle, other], solved_by_all=True))
