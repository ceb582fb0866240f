"""``cogwam-rl demos``: scripted-expert demonstrations with semantic labels, in TorchRL's TED layout.

Episodes are rolled out in worker processes, only successful ones are kept, and every shard of
``shard_episodes`` episodes is written with a ``LazyMemmapStorage`` into a temporary folder that is
renamed when complete, then recorded in ``metadata.json`` (written atomically). An interrupted run resumes
from the recorded shards. Per frame (paper App. C, official data contract): ``("text", "subtask")`` the
subtask in progress and ``("text", "complete")`` the finished events as ``memory_text`` token ids,
piecewise constant over right-open spans, flipping on the frame where the stage latched.

Layout of one shard (``[N]`` frames, TED): root = the frame's observation, ``action``, stage keys, text
ids, ``episode`` / ``frame`` / ``("collector", "traj_ids")``; ``next`` = the next observation, reward,
done flags, stage keys and text ids. Loading: :class:`cogwam_rl.dataset.DemoDataset`
(``TensorDict.load_memmap``, never unpickling).
"""

from __future__ import annotations

import json
import logging
import multiprocessing as mp
import shutil
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch
from tensordict import TensorDict
from torchrl.data import LazyMemmapStorage
from tqdm import tqdm

from cogwam_rl import keys
from cogwam_rl.atomic import write_json_atomic
from cogwam_rl.dataset import LAYOUT_VERSION, canonical_shards, compute_stats
from cogwam_rl.labels import memory_text
from cogwam_rl.seeds import seed_for
from cogwam_rl.tokenizer import Tokenizer

from . import check_task_versions, list_tasks, make, make_expert, task_variants, task_versions
from .control import ACTION_PER_ARM
from .layout import ARMS
from .scene import CAMERAS

GRIP_INDEX = ACTION_PER_ARM - 1  # the gripper command within an arm's action block


@dataclass
class DemosConfig:
    """Attributes:
    tasks: tasks (default: all).
    variants: task variants.
    episodes: seeds attempted per task and variant (failed episodes are dropped and counted).
    workers: worker processes.
    noise_std: expert action noise (DART-style); the clean action is what is recorded.
    rest_jitter: idle arms rest at a random offset from home, redrawn at every stage change (metres; see
        :class:`~cogwam_rl.envs.experts.Expert`), so that an idle arm's pose does not show the next subtask.
    close_perturb: rate per control step of a :class:`ClosePerturbation` (0 = none): an open gripper low
        over the table is shut in the executed action for a few steps while the recorded label stays the
        expert's, so the data show the recovery from a grasp closed on nothing.
    obs_mode: ``state`` or ``state+pixels``.
    image_size: camera image side when pixels are recorded.
    val_fraction: share of episodes in the validation split (every k-th episode).
    shard_episodes: episodes per shard (the unit of resumption).
    replan_interval: decision-point spacing used for the UPDATE share in the metadata.
    out: dataset folder.
    """

    tasks: list[str] = field(default_factory=list)
    variants: list[str] = field(default_factory=lambda: ["std"])
    episodes: int = 50
    workers: int = 2
    noise_std: float = 0.0
    rest_jitter: float = 0.0
    close_perturb: float = 0.0
    obs_mode: str = "state"
    image_size: int = 64
    val_fraction: float = 0.1
    shard_episodes: int = 10
    replan_interval: int = 10
    out: str = "data/demos"


# -- rollout (runs in the workers) -----------------------------------------------------------------
_ENVS: dict[tuple, object] = {}


def _env(task: str, variant: str, obs_mode: str, image_size: int):
    key = (task, variant, obs_mode, image_size)
    if key not in _ENVS:
        _ENVS[key] = make(task, variant=variant, obs_mode=obs_mode, image_size=image_size)
    return _ENVS[key]


class ClosePerturbation:
    """Recovery demonstrations for a missed grasp, DART-style: at rate ``rate`` per control step, an arm
    whose gripper is open (opening above ``min_opening``) with its end effector below ``max_z`` gets its
    executed gripper command forced shut for ``steps`` (a uniform draw) control steps; the caller records
    the expert's clean action, so the labels show the gripper reopening and the approach going on.

    Why: the clean expert never closes on nothing (0 of 20 noisy ``fill_box`` episodes show a gripper
    shut without an item), while a closed-loop policy whose grasp misses by a few centimetres sits with a
    shut, empty gripper for the rest of the episode, a state absent from its training data.
    """

    def __init__(
        self,
        rate: float,
        rng: np.random.Generator,
        max_z: float = 0.16,
        min_opening: float = 0.06,
        steps: tuple[int, int] = (8, 20),
    ) -> None:
        if not 0.0 <= rate <= 1.0:
            raise ValueError(f"close_perturb must be in [0, 1] (a rate per control step), got {rate}")
        self.rate, self.rng, self.max_z, self.min_opening = float(rate), rng, max_z, min_opening
        self.steps = steps
        self.arm: int | None = None  # index into ARMS of the arm held shut
        self.left = 0

    def __call__(self, env, action: np.ndarray) -> np.ndarray:
        """The action to execute (``action`` itself when nothing is perturbed)."""
        if self.rate <= 0.0:
            return action
        if self.arm is None:
            env = env.unwrapped
            eligible = [
                i
                for i, arm in enumerate(ARMS)
                if env.arms[arm].opening(env.data) > self.min_opening
                and env.arms[arm].ee_pos(env.data)[2] < self.max_z
            ]
            if not eligible or self.rng.random() >= self.rate:
                return action
            self.arm = int(self.rng.choice(eligible))
            self.left = int(self.rng.integers(self.steps[0], self.steps[1] + 1))
        action = action.copy()
        action[self.arm * ACTION_PER_ARM + GRIP_INDEX] = -1.0
        self.left -= 1
        if self.left <= 0:
            self.arm = None
        return action


def rollout_episode(
    task: str, variant: str, seed: int, cfg: DemosConfig, tokenizer: Tokenizer
) -> dict | None:
    """One expert episode as per-frame numpy arrays (``T + 1`` observations, ``T`` actions), or None
    if the expert failed."""
    env = _env(task, variant, cfg.obs_mode, cfg.image_size)
    obs, info = env.reset(seed=seed)
    expert = make_expert(env, noise_std=0.0, seed=seed, rest_jitter=cfg.rest_jitter)
    rng = np.random.default_rng([seed, 5])
    perturb = ClosePerturbation(cfg.close_perturb, np.random.default_rng([seed, 11]))
    observations, infos, actions, rewards = [obs], [info], [], []
    terminated = truncated = False
    while not (terminated or truncated):
        action = expert.act(obs, info)
        executed = action
        if cfg.noise_std > 0:  # DART: execute a noisy action, record the expert's clean one
            executed = np.clip(action + rng.normal(0, cfg.noise_std, action.shape), -1, 1).astype(np.float32)
        executed = perturb(env, executed)
        obs, reward, terminated, truncated, info = env.step(executed)
        observations.append(obs)
        infos.append(info)
        actions.append(action)
        rewards.append(reward)
    if not info["success"]:
        return None
    out = {"action": np.stack(actions), "reward": np.asarray(rewards, np.float32)}
    out["state"] = np.stack([o["state"] for o in observations])
    for cam in CAMERAS if "pixels" in cfg.obs_mode else ():
        out[f"image_{cam}"] = np.stack([o[f"image_{cam}"].transpose(2, 0, 1) for o in observations])
    s = keys.MAX_STAGES
    n = infos[0]["num_stages"]
    done = np.zeros((len(infos), s), bool)
    done[:, :n] = np.stack([i["stages_done"] for i in infos])
    out["stage_done"] = done
    out["stage_index"] = np.array([i["stage_index"] for i in infos], np.int64)
    out["stage_success"] = np.array([i["success"] for i in infos])
    out["num_stages"] = n
    sub = [tokenizer.encode_padded(i["subtask"], keys.SUBTASK_LEN) for i in infos]
    mem = [tokenizer.encode_padded(memory_text(i["completed"]), keys.MEMORY_LEN) for i in infos]
    out["subtask_ids"], out["subtask_len"] = np.stack([x[0] for x in sub]), np.array([x[1] for x in sub])
    out["complete_ids"], out["complete_len"] = np.stack([x[0] for x in mem]), np.array([x[1] for x in mem])
    ins, ins_len = tokenizer.encode_padded(infos[0]["instruction"], keys.INSTRUCTION_LEN)
    out["instruction_ids"] = np.repeat(ins[None], len(infos), axis=0)
    out["instruction_len"] = np.full(len(infos), ins_len, dtype=np.int64)
    out["terminated"], out["truncated"] = bool(terminated), bool(truncated)
    out["seed"] = seed
    return out


def _run_job(job: tuple) -> tuple[str, list[dict | None]]:
    name, task, variant, seeds, cfg, tokenizer = job
    return name, [rollout_episode(task, variant, s, cfg, tokenizer) for s in seeds]


# -- writing ---------------------------------------------------------------------------------------
def _episode_tensordict(ep: dict, episode_id: int) -> TensorDict:
    """TED layout of one episode: ``T`` frames, root = frame t, next = frame t + 1."""
    t = len(ep["action"])

    def frames(sl: slice) -> dict:
        d = {
            keys.STATE: torch.from_numpy(ep["state"][sl]),
            keys.STAGE_DONE: torch.from_numpy(ep["stage_done"][sl]),
            keys.STAGE_INDEX: torch.from_numpy(ep["stage_index"][sl]),
            keys.STAGE_SUCCESS: torch.from_numpy(ep["stage_success"][sl]),
            ("text", "subtask"): torch.from_numpy(ep["subtask_ids"][sl]),
            ("text", "subtask_len"): torch.from_numpy(ep["subtask_len"][sl]),
            ("text", "complete"): torch.from_numpy(ep["complete_ids"][sl]),
            ("text", "complete_len"): torch.from_numpy(ep["complete_len"][sl]),
            keys.INSTRUCTION: torch.from_numpy(ep["instruction_ids"][sl]),
            keys.INSTRUCTION_LEN_KEY: torch.from_numpy(ep["instruction_len"][sl]),
        }
        for cam in CAMERAS:
            if f"image_{cam}" in ep:
                d[keys.image_key(cam)] = torch.from_numpy(ep[f"image_{cam}"][sl])
        return d

    mask = torch.zeros(t, keys.MAX_STAGES, dtype=torch.bool)
    mask[:, : ep["num_stages"]] = True
    last = torch.zeros(t, 1, dtype=torch.bool)
    last[-1] = True
    root = frames(slice(0, t))
    root.update(
        {
            "action": torch.from_numpy(ep["action"]),
            keys.STAGE_MASK: mask,
            "episode": torch.full((t,), episode_id, dtype=torch.int64),
            "frame": torch.arange(t, dtype=torch.int64),
            ("collector", "traj_ids"): torch.full((t,), episode_id, dtype=torch.int64),
        }
    )
    nxt = frames(slice(1, t + 1))
    nxt.update(
        {
            keys.REWARD: torch.from_numpy(ep["reward"]).unsqueeze(-1),
            keys.DONE: last.clone(),
            keys.TERMINATED: last & ep["terminated"],
            keys.TRUNCATED: last & ep["truncated"],
            keys.STAGE_MASK: mask.clone(),
        }
    )
    td = TensorDict(root, batch_size=[t])
    td.set("next", TensorDict(nxt, batch_size=[t]))
    return td


def _write_shard(folder: Path, name: str, episodes: list[tuple[int, dict]]) -> int:
    tmp, final = folder / f".tmp-{name}", folder / name
    shutil.rmtree(tmp, ignore_errors=True)
    td = torch.cat([_episode_tensordict(ep, eid) for eid, ep in episodes])
    storage = LazyMemmapStorage(len(td), scratch_dir=str(tmp))
    storage.set(torch.arange(len(td)), td)
    del storage
    shutil.rmtree(final, ignore_errors=True)
    tmp.rename(final)
    return len(td)


def _plan(cfg: DemosConfig) -> list[tuple[str, str, str, list[int], int]]:
    """``(shard name, task, variant, seeds, first episode index)`` for every shard of the run."""
    plan = []
    for task in cfg.tasks or list_tasks():
        for variant in cfg.variants:
            if variant not in task_variants(task):
                raise ValueError(f"task {task!r} has no variant {variant!r}; valid: {task_variants(task)}")
            for k, start in enumerate(range(0, cfg.episodes, cfg.shard_episodes)):
                count = min(cfg.shard_episodes, cfg.episodes - start)
                seeds = [seed_for("demos", _task_offset(task, variant) + start + i) for i in range(count)]
                plan.append((f"{task}-{variant}-{k:04d}", task, variant, seeds, start))
    return plan


def _task_offset(task: str, variant: str) -> int:
    """Disjoint seed blocks per (task, variant) inside the demonstration range."""
    index = sorted(list_tasks()).index(task) * 4 + ("std", "rand").index(variant)
    return index * 20_000


def make_demos(cfg: DemosConfig, progress: bool = True) -> dict:
    """Writes (or resumes) a dataset; returns its metadata."""
    if cfg.obs_mode not in ("state", "state+pixels"):
        raise ValueError(f"obs_mode must be 'state' or 'state+pixels', got {cfg.obs_mode!r}")
    if cfg.episodes < 1 or cfg.shard_episodes < 1 or cfg.workers < 1:
        raise ValueError("episodes, shard_episodes and workers must be >= 1")
    if not cfg.rest_jitter >= 0:
        raise ValueError(f"rest_jitter must be >= 0 (metres), got {cfg.rest_jitter}")
    ClosePerturbation(cfg.close_perturb, np.random.default_rng())  # checks the rate before any work
    logging.getLogger("torchrl").setLevel(logging.WARNING)  # one storage per shard: no INFO lines
    out = Path(cfg.out)
    shards_dir = out / "shards"
    shards_dir.mkdir(parents=True, exist_ok=True)
    for stale in shards_dir.glob(".tmp-*"):  # half-written shards of an interrupted run
        shutil.rmtree(stale, ignore_errors=True)
    meta_path, tok_path = out / "metadata.json", out / "tokenizer.json"
    from .torchrl_env import default_tokenizer

    tokenizer = default_tokenizer()
    meta = _load_or_start(meta_path, cfg, tokenizer)
    if not tok_path.exists():
        tokenizer.save(tok_path)
    tokenizer = Tokenizer.load(tok_path)  # resume with the dataset's own vocabulary
    done = {s["name"] for s in meta["shards"]}
    todo = [(n, t, v, seeds, start) for n, t, v, seeds, start in _plan(cfg) if n not in done]
    jobs = [(n, t, v, seeds, cfg, tokenizer) for n, t, v, seeds, _ in todo]
    starts = {n: start for n, *_, start in todo}
    info = {n: (t, v) for n, t, v, *_ in todo}
    bar = tqdm(total=sum(len(j[3]) for j in jobs), desc="demos", unit="ep", disable=not progress)
    ctx = mp.get_context("spawn")
    with ctx.Pool(min(cfg.workers, max(len(jobs), 1))) if cfg.workers > 1 and jobs else _Inline() as pool:
        for name, episodes in pool.imap_unordered(_run_job, jobs):
            task, variant = info[name]
            kept = [(i, ep) for i, ep in enumerate(episodes) if ep is not None]
            table, offset = [], 0
            ids = [(_episode_id(task, variant, starts[name] + i), ep) for i, ep in kept]
            frames = _write_shard(shards_dir, name, ids) if ids else 0
            for (i, ep), (eid, _) in zip(kept, ids, strict=True):
                length = len(ep["action"])
                split = "val" if _is_val(starts[name] + i, cfg.val_fraction) else "train"
                table.append(
                    {"episode": eid, "seed": ep["seed"], "start": offset, "length": length, "split": split}
                )
                offset += length
            meta["shards"].append(
                {
                    "name": name,
                    "task": task,
                    "variant": variant,
                    "frames": frames,
                    "attempted": len(episodes),
                    "episodes": table,
                }
            )
            write_json_atomic(meta_path, meta)
            bar.update(len(episodes))
    bar.close()
    canonical_shards(meta)  # the order of the names, not the order in which the workers finished
    meta["stats"], meta["summary"] = compute_stats(out, meta, cfg.replan_interval)
    meta["complete"] = True
    write_json_atomic(meta_path, meta)
    return meta


class _Inline:
    """A stand-in for a process pool when ``workers == 1``."""

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    @staticmethod
    def imap_unordered(fn, jobs):
        return map(fn, jobs)


def _episode_id(task: str, variant: str, index: int) -> int:
    return _task_offset(task, variant) + index


def _is_val(index: int, fraction: float) -> bool:
    if fraction <= 0:
        return False
    period = max(1, round(1.0 / fraction))
    return index % period == period - 1


LATER_FIELDS = {"rest_jitter": 0.0, "close_perturb": 0.0}
"""Config fields added after datasets were made: left out of the resume fingerprint at their default."""


def _load_or_start(meta_path: Path, cfg: DemosConfig, tokenizer: Tokenizer) -> dict:
    fingerprint = {k: v for k, v in asdict(cfg).items() if k not in ("workers", "out")}
    for name, default in LATER_FIELDS.items():  # datasets made before a field existed still resume
        if fingerprint[name] == default:
            del fingerprint[name]
    if meta_path.exists():
        meta = json.loads(meta_path.read_text())
        if meta.get("layout_version") != LAYOUT_VERSION:
            raise ValueError(
                f"{meta_path} has layout {meta.get('layout_version')!r}, expected {LAYOUT_VERSION!r}"
            )
        if meta["config"] != fingerprint:
            raise ValueError(
                f"{meta_path.parent} holds a dataset made with another config ({meta['config']}); "
                "choose a new out= or repeat the same settings to resume"
            )
        check_task_versions(meta.get("task_versions"), cfg.tasks or list_tasks(), str(meta_path.parent))
        meta["complete"] = False
        return meta
    return {
        "layout_version": LAYOUT_VERSION,
        "config": fingerprint,
        "task_versions": task_versions(cfg.tasks or None),
        "vocab_version": tokenizer.version,
        "vocab_hash": tokenizer.hash,
        "complete": False,
        "shards": [],
    }


def check_demo_versions(folder: str | Path, tasks=None) -> None:
    """Raises ``ValueError`` if the dataset at ``folder`` recorded any of ``tasks`` (default: all of its
    tasks) with an older task version than the env's (see :func:`cogwam_rl.envs.task_versions`)."""
    meta_path = Path(folder) / "metadata.json"
    if not meta_path.is_file():
        return
    meta = json.loads(meta_path.read_text())
    recorded = meta.get("config", {}).get("tasks") or list_tasks()
    check_task_versions(
        meta.get("task_versions"), [t for t in recorded if not tasks or t in tasks], str(folder)
    )


def format_summary(meta: dict) -> str:
    """Markdown table of a dataset's per-task summary."""
    lines = [
        "| task | episodes kept / attempted | frames | valid decision points | UPDATE share |",
        "|---|---|---|---|---|",
    ]
    for task, s in meta["summary"].items():
        lines.append(
            f"| {task} | {s['episodes']} / {s['attempted']} | {s['frames']:,} | {s['decision_points']:,} "
            f"| {100 * s['update_share']:.1f}% |"
        )
    return "\n".join(lines)
