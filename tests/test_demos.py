"""Demonstrations: TED layout, labels consistent with ``labels.py``, samplers, guard and resumption."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import torch

from cogwam_rl import keys
from cogwam_rl.dataset import BatchSpec, DemoDataset
from cogwam_rl.envs.demos import DemosConfig, make_demos
from cogwam_rl.labels import decision_labels, parse_memory_text

TASKS = ["sequence_press", "handover"]


@pytest.fixture(scope="module")
def dataset_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("demos")
    cfg = DemosConfig(TASKS, episodes=4, shard_episodes=2, workers=1, val_fraction=0.25, out=str(out))
    make_demos(cfg, progress=False)
    return out


def test_metadata_and_ted_layout(dataset_dir):
    meta = json.loads((dataset_dir / "metadata.json").read_text())
    assert meta["complete"] and set(meta["summary"]) == {"sequence_press", "handover"}
    for task, summary in meta["summary"].items():
        assert summary["episodes"] == 4 and summary["frames"] > 100 and 0 < summary["update_share"] < 1, task
    assert len(meta["stats"]["state_mean"]) == 304 and len(meta["stats"]["action_std"]) == 12
    seeds = [ep["seed"] for s in meta["shards"] for ep in s["episodes"]]
    assert len(set(seeds)) == len(seeds) and all(1_000_000 <= s < 2_000_000 for s in seeds)
    ds = DemoDataset(dataset_dir, "all")
    td = ds.td
    assert ("next", *keys.STATE) in td.keys(True, True) and ("next", "reward") in td.keys(True, True)
    # TED: next observation of frame t is the observation of frame t + 1 inside an episode
    same_ep = td["episode"][1:] == td["episode"][:-1]
    assert torch.equal(td["next", *keys.STATE][:-1][same_ep], td[keys.STATE][1:][same_ep])
    assert td["next", "done"].sum() == 8  # one terminal frame per episode


def test_frame_labels_match_labels_module(dataset_dir):
    ds = DemoDataset(dataset_dir, "all")
    td, tok = ds.td, ds.tokenizer
    first = torch.nonzero(td["frame"] == 0).squeeze(-1).tolist() + [len(td)]
    for a, b in zip(first[:-1], first[1:], strict=True):
        subtasks = [
            tok.decode(td["text", "subtask"][i, : td["text", "subtask_len"][i]].tolist()) for i in range(a, b)
        ]
        memories = [
            parse_memory_text(tok.decode(td["text", "complete"][i, : td["text", "complete_len"][i]].tolist()))
            for i in range(a, b)
        ]
        labels, valid = decision_labels(subtasks, memories, offset=10)
        np.testing.assert_array_equal(labels, ds.labels[a:b].numpy())
        np.testing.assert_array_equal(valid, ds.valid[a:b].numpy())


def test_semantic_pools_come_out_one_to_one_to_one(dataset_dir):
    ds = DemoDataset(dataset_dir, "train")
    gen = torch.Generator().manual_seed(0)
    batch = ds.semantic_batch(BatchSpec(semantic_counts=(4, 4, 4)), generator=gen)
    assert torch.bincount(batch["target", "pool"], minlength=3).tolist() == [4, 4, 4]
    assert (batch["target", "decision"][:4] == 1).all() and (batch["target", "decision"][4:] == 0).all()
    assert batch["target", "valid"][4:].all()
    text = ds.tokenizer.decode(
        batch["target", "generation"][0, : batch["target", "generation_len"][0]].tolist()
    )
    assert text.startswith("Memory Add:") and "Current Subtask:" in text


def test_task_weights_draw_frames_by_task_and_without_weights_keep_the_uniform_stream(dataset_dir):
    ds = DemoDataset(dataset_dir, "train")
    n_h = int((ds.frame_tasks == "handover").sum())
    n_s = len(ds) - n_h
    # no weights: the uniform draw of frames, the same random stream as before task weights existed
    uniform = ds.physical_batch(8, generator=torch.Generator().manual_seed(5))["index"]
    assert torch.equal(uniform, torch.randint(len(ds), (8,), generator=torch.Generator().manual_seed(5)))
    assert ds.task_shares() == pytest.approx({"handover": n_h / len(ds), "sequence_press": n_s / len(ds)})
    # handover's frames three times as likely: expected share 3 n_h / (3 n_h + n_s), and drawn at it
    shares = ds.set_task_weights({"handover": 3.0})
    expected = 3 * n_h / (3 * n_h + n_s)
    assert shares == pytest.approx({"handover": expected, "sequence_press": 1 - expected})
    idx = ds.physical_batch(4000, generator=torch.Generator().manual_seed(0))["index"]
    drawn = float(np.mean(ds.frame_tasks[idx.numpy()] == "handover"))
    assert abs(drawn - expected) < 0.03, (drawn, expected)
    # weight 0: none of the task's frames in either stream
    ds.set_task_weights({"sequence_press": 0.0})
    gen = torch.Generator().manual_seed(1)
    assert set(ds.frame_tasks[ds.physical_batch(256, generator=gen)["index"].numpy()]) == {"handover"}
    sem = ds.semantic_batch(BatchSpec(semantic_counts=(16, 16, 16)), generator=gen)
    assert sem.batch_size[0] == 48  # every pool still has frames to draw
    chosen = torch.cat([ds._draw(ds.pools[p], 64, gen) for p in ds.pools])
    assert set(ds.frame_tasks[chosen.numpy()]) == {"handover"}
    # semantic=False: the physical batch weighted, the semantic pools drawn as without weights
    ds.set_task_weights({"sequence_press": 0.0}, semantic=False)
    assert set(ds.frame_tasks[ds.physical_batch(256, generator=gen)["index"].numpy()]) == {"handover"}
    pool = ds.pools["update"]
    kept = ds._draw(pool, 64, torch.Generator().manual_seed(2), semantic=True)
    assert "sequence_press" in set(ds.frame_tasks[kept.numpy()])
    ds.set_task_weights({})
    assert torch.equal(kept, ds._draw(pool, 64, torch.Generator().manual_seed(2), semantic=True))
    # {} (set just above) restores the uniform stream
    again = ds.physical_batch(8, generator=torch.Generator().manual_seed(5))["index"]
    assert torch.equal(again, uniform)
    for bad, match in (
        ({"drawer": 2.0}, "not in the data"),
        ({"handover": -1.0}, ">= 0"),
        ({"handover": float("nan")}, ">= 0"),
        ({"handover": 0.0, "sequence_press": 0.0}, "no frame to draw"),
    ):
        with pytest.raises(ValueError, match=match):
            ds.set_task_weights(bad)


def test_physical_batch_masks_chunks_at_episode_end(dataset_dir):
    ds = DemoDataset(dataset_dir, "train")
    batch = ds.physical_batch(64, BatchSpec(horizon=25), generator=torch.Generator().manual_seed(1))
    pad = batch["action_is_pad"]
    assert batch[keys.ACTION].shape == (64, 25, 12) and pad.any() and (~pad[:, 0]).all()
    assert (batch[keys.ACTION][pad] == 0).all()


def test_physical_at_gives_the_logged_chunk_of_each_frame(dataset_dir):
    ds = DemoDataset(dataset_dir, "val")
    idx = torch.tensor([0, 1, len(ds) - 1])
    batch = ds.physical_at(idx, BatchSpec(horizon=4))
    assert torch.equal(batch["index"], idx)
    assert torch.equal(batch[keys.ACTION][0], ds.td["action"][0:4])  # frames 0-3 of the first episode
    assert torch.equal(batch[keys.ACTION][1, :3], ds.td["action"][1:4])
    # the last frame of the split ends its episode: one real step, the rest padded with zeros
    assert batch["action_is_pad"][2].tolist() == [False, True, True, True]
    assert (batch[keys.ACTION][2, 1:] == 0).all()
    for bad in (torch.tensor([len(ds)]), torch.tensor([-1]), torch.zeros(2, 2, dtype=torch.int64)):
        with pytest.raises(ValueError, match="idx must be 1-D frame indices"):
            ds.physical_at(bad)


def test_update_share_guard(dataset_dir):
    with pytest.raises(ValueError, match=r"UPDATE share of valid decision points is 0\.\d+"):
        DemoDataset(dataset_dir, update_share_band=(0.0, 0.01))
    DemoDataset(dataset_dir, update_share_band=(0.0, 0.01), allow_update_share=True)


def test_frame_order_does_not_depend_on_the_order_workers_finished(dataset_dir, tmp_path):
    meta = json.loads((dataset_dir / "metadata.json").read_text())
    names = [s["name"] for s in meta["shards"]]
    assert names == sorted(names)  # written in name order
    out = tmp_path / "reordered"
    shutil.copytree(dataset_dir, out)
    meta["shards"] = meta["shards"][::-1]  # as parallel workers may record them
    (out / "metadata.json").write_text(json.dumps(meta))
    a, b = DemoDataset(dataset_dir, "train"), DemoDataset(out, "train")
    assert torch.equal(a.td["episode"], b.td["episode"]) and torch.equal(a.td["action"], b.td["action"])
    torch.manual_seed(0)
    first = a.physical_batch(8)
    torch.manual_seed(0)
    assert torch.equal(first[keys.ACTION], b.physical_batch(8)[keys.ACTION])


def test_resume_after_interruption(dataset_dir, tmp_path):
    out = tmp_path / "resume"
    shutil.copytree(dataset_dir, out)
    meta = json.loads((out / "metadata.json").read_text())
    lost = meta["shards"].pop()  # the last shard was never recorded ...
    meta["complete"] = False
    (out / "metadata.json").write_text(json.dumps(meta))
    shutil.rmtree(out / "shards" / lost["name"])
    (out / "shards" / f".tmp-{lost['name']}").mkdir()  # ... and left a half-written folder
    cfg = DemosConfig(TASKS, episodes=4, shard_episodes=2, workers=1, val_fraction=0.25, out=str(out))
    resumed = make_demos(cfg, progress=False)
    assert resumed["complete"] and len(resumed["shards"]) == 4
    assert resumed["summary"] == json.loads((dataset_dir / "metadata.json").read_text())["summary"]
    with pytest.raises(ValueError, match="another config"):
        make_demos(DemosConfig(TASKS, episodes=5, workers=1, out=str(out)), progress=False)


def test_generation_mask_trains_every_update_and_a_share_of_keeps():
    from cogwam_rl.dataset import generation_mask

    decision = torch.tensor([1] * 100 + [0] * 2000)
    mask = generation_mask(decision, 0.25, generator=torch.Generator().manual_seed(0))
    assert mask[:100].all()
    assert 0.22 < mask[100:].float().mean().item() < 0.28
    assert not generation_mask(decision, 0.0)[100:].any()
    with pytest.raises(ValueError, match="gen_on_keep"):
        generation_mask(decision, 1.5)


def test_pixel_demonstrations(tmp_path):
    cfg = DemosConfig(
        tasks=["handover"],
        episodes=1,
        workers=1,
        obs_mode="state+pixels",
        image_size=32,
        out=str(tmp_path / "pix"),
    )
    make_demos(cfg, progress=False)
    batch = DemoDataset(tmp_path / "pix", "all").physical_batch(4)
    img = batch[keys.image_key("wrist_left")]
    assert img.shape == (4, 3, 32, 32) and img.dtype == torch.uint8 and img.float().std() > 1


def test_demos_recorded_with_an_older_task_version_are_refused(tmp_path):
    from cogwam_rl.envs import check_task_versions, task_versions
    from cogwam_rl.envs.demos import check_demo_versions

    assert task_versions(["sequence_press", "handover"]) == {"sequence_press": 2, "handover": 1}
    folder = tmp_path / "old"
    folder.mkdir()
    # a dataset from before versions: every task counts as v1, so sequence_press (v2) is stale
    (folder / "metadata.json").write_text(json.dumps({"config": {"tasks": ["sequence_press", "handover"]}}))
    with pytest.raises(ValueError, match=r"sequence_press v1 \(now v2\)"):
        check_demo_versions(folder)
    check_demo_versions(folder, ["handover"])  # the handover part is still current
    check_task_versions(task_versions(), None, "x")


def test_later_fields_enter_the_resume_fingerprint_only_when_set(dataset_dir, tmp_path):
    """Datasets made before ``rest_jitter`` and ``close_perturb`` existed resume at their defaults; another
    value is refused, and so is a value out of range."""
    fingerprint = json.loads((dataset_dir / "metadata.json").read_text())["config"]
    assert "rest_jitter" not in fingerprint and "close_perturb" not in fingerprint
    out = tmp_path / "jitter"
    shutil.copytree(dataset_dir, out)
    cfg = dict(episodes=4, shard_episodes=2, workers=1, val_fraction=0.25, out=str(out))
    with pytest.raises(ValueError, match="another config"):
        make_demos(DemosConfig(TASKS, rest_jitter=0.05, **cfg), progress=False)
    with pytest.raises(ValueError, match="another config"):
        make_demos(DemosConfig(TASKS, close_perturb=0.05, **cfg), progress=False)
    with pytest.raises(ValueError, match="rest_jitter"):
        make_demos(DemosConfig(TASKS, rest_jitter=-1.0, **cfg), progress=False)
    with pytest.raises(ValueError, match="close_perturb"):
        make_demos(DemosConfig(TASKS, close_perturb=1.5, **cfg), progress=False)
    assert make_demos(DemosConfig(TASKS, **cfg), progress=False)["complete"]


def test_close_perturbation_shuts_an_open_low_gripper_for_a_bounded_span():
    """``ClosePerturbation`` at rate 1: the first step with an open gripper below ``max_z`` forces that
    arm's executed gripper command shut for 8 to 20 steps, leaves every other entry and the caller's
    array alone, then lets go; at rate 0 it returns the action itself."""
    from cogwam_rl.envs import make, make_expert
    from cogwam_rl.envs.demos import GRIP_INDEX, ClosePerturbation
    from cogwam_rl.envs.layout import ARMS

    env = make("fill_box")
    env.reset(seed=3)
    expert = make_expert(env, seed=3)
    identity = ClosePerturbation(0.0, np.random.default_rng(0))
    perturb = ClosePerturbation(1.0, np.random.default_rng(0), max_z=0.12)
    arms, data = env.unwrapped.arms, env.unwrapped.data
    span, shut = 0, None
    for _ in range(300):
        action = expert.act()
        before = action.copy()
        eligible = [
            i for i, a in enumerate(ARMS) if arms[a].opening(data) > 0.06 and arms[a].ee_pos(data)[2] < 0.12
        ]
        assert identity(env, action) is action
        executed = perturb(env, action)
        np.testing.assert_array_equal(action, before)
        if shut is None:
            if perturb.arm is None:  # nothing eligible: nothing changes
                assert not eligible and executed is action
                env.step(executed)
                continue
            shut = perturb.arm
            assert shut in eligible
        k = shut * 6 + GRIP_INDEX
        assert executed[k] == -1.0
        np.testing.assert_array_equal(np.delete(executed, k), np.delete(action, k))
        span += 1
        if perturb.arm is None:
            break
        env.step(executed)
    assert 8 <= span <= 20, span
    with pytest.raises(ValueError, match="close_perturb"):
        ClosePerturbation(2.0, np.random.default_rng(0))


def test_close_perturb_demos_show_the_recovery_from_an_empty_grasp():
    """With ``close_perturb`` the recorded episode holds frames with a shut gripper whose label opens it
    (the expert's recovery), and the expert still completes; without it there are none."""
    from cogwam_rl.envs.demos import rollout_episode
    from cogwam_rl.envs.layout import split_state
    from cogwam_rl.envs.torchrl_env import default_tokenizer

    tok = default_tokenizer()
    shares = {}
    for rate in (0.0, 0.1):
        cfg = DemosConfig(["fill_box"], noise_std=0.1, close_perturb=rate)
        ep = rollout_episode("fill_box", "std", 1001, cfg, tok)
        assert ep is not None, rate  # the expert recovers and succeeds
        gripper = split_state(ep["state"][:-1])["gripper"]
        label_open = ep["action"][:, [5, 11]] > 0
        shares[rate] = float(((gripper < 0.01) & label_open).any(-1).mean())
    assert shares[0.0] == 0.0 and shares[0.1] > 0.02, shares
