"""``cogwam-rl bench env``: physics, env-step, pixel and expert throughput per task.

Measured per task, in one process, so the numbers compare as ratios on a noisy shared machine:

- ``mj_step/s``: raw physics steps of the task's model on a recorded expert episode: the episode's
  joint targets (``data.ctrl``) are replayed and only ``mj_step`` is timed, so the contacts are those of
  real work. ``mj_step/s at rest`` (arms holding, objects resting) is reported beside it.
- ``state steps/s``: env steps with state observations, replaying the same expert actions; target
  >= 0.6 x (mj_step/s / substeps), i.e. the env's own Python work (IK, observation, stages, info) costs
  at most 2/3 of the physics it drives. Raw and env replays alternate episode by episode and the
  ratio is the median over rounds, so background load on a shared machine hits both alike.
- ``pixel steps/s``: the same replay with 3-view ``image_size`` pixel observations; target >= 150.
- ``resets/s``: ``reset()`` calls (timed apart from the steps).
- ``expert episodes/s``: full expert episodes (reset, expert, env).
"""

from __future__ import annotations

import platform
import time
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from cogwam_rl.atomic import write_json_atomic

from . import list_tasks, make, make_expert

STATE_RATIO_TARGET = 0.6
PIXEL_TARGET = 150.0


@dataclass
class BenchEnvConfig:
    """Attributes:
    tasks: tasks to measure (default: all).
    raw_steps: physics steps timed for the at-rest raw rate.
    rounds: interleaved rounds (one expert episode of raw physics, then of env steps) for the ratio.
    pixel_steps: env steps timed with pixel observations.
    expert_episodes: expert episodes timed.
    image_size: camera image side for the pixel measurement.
    seed: first episode seed.
    out: JSON file ('' = do not write).
    """

    tasks: list[str] = field(default_factory=list)
    raw_steps: int = 20000
    rounds: int = 30
    pixel_steps: int = 600
    expert_episodes: int = 10
    image_size: int = 64
    seed: int = 0
    out: str = "results/bench_env.json"


def _expert_episode(task: str, seed: int) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Actions of one expert episode and the joint targets (``data.ctrl``) they produced."""
    env = make(task)
    obs, info = env.reset(seed=seed)
    expert = make_expert(env)
    actions, ctrls, done = [], [], False
    while not done:
        a = expert.act(obs, info)
        actions.append(a)
        obs, _, term, trunc, info = env.step(a)
        ctrls.append(env.data.ctrl.copy())
        done = term or trunc
    env.close()
    return actions, ctrls


def _raw_episode_time(env, ctrls: list[np.ndarray], seed: int) -> float:
    """Seconds of ``mj_step`` alone replaying one episode's recorded joint targets."""
    m, d, n = env.model, env.data, env.n_substeps
    env.reset(seed=seed)
    elapsed = 0.0
    for ctrl in ctrls:
        d.ctrl[:] = ctrl
        start = time.perf_counter()
        mujoco.mj_step(m, d, nstep=n)
        elapsed += time.perf_counter() - start
    return elapsed


def _env_episode_time(env, actions: list[np.ndarray], seed: int) -> tuple[float, int, float]:
    """``(seconds in step(), steps, seconds in reset())`` replaying one episode's actions."""
    start = time.perf_counter()
    env.reset(seed=seed)
    reset_time = time.perf_counter() - start
    step_time, steps = 0.0, 0
    for a in actions:
        start = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        step_time += time.perf_counter() - start
        steps += 1
        if term or trunc:
            break
    return step_time, steps, reset_time


def bench_task(task: str, cfg: BenchEnvConfig) -> dict:
    actions, ctrls = _expert_episode(task, cfg.seed)

    # raw physics at rest (arms holding, objects resting)
    env = make(task)
    env.reset(seed=cfg.seed)
    mujoco.mj_step(env.model, env.data, nstep=200)
    start = time.perf_counter()
    mujoco.mj_step(env.model, env.data, nstep=cfg.raw_steps)
    raw_rest = cfg.raw_steps / (time.perf_counter() - start)

    # raw physics and env steps on the expert's trajectory, interleaved round by round so that both
    # see the same machine load; the ratio is taken per round and the median reported
    raw_rates, state_rates, ratios, reset_rates = [], [], [], []
    for _ in range(cfg.rounds):
        raw_time = _raw_episode_time(env, ctrls, cfg.seed)
        step_time, steps, reset_time = _env_episode_time(env, actions, cfg.seed)
        raw_rates.append(len(ctrls) * env.n_substeps / raw_time)
        state_rates.append(steps / step_time)
        ratios.append(state_rates[-1] / (raw_rates[-1] / env.n_substeps))
        reset_rates.append(1.0 / reset_time)
    raw, state_rate = float(np.median(raw_rates)), float(np.median(state_rates))
    ratio, reset_rate = float(np.median(ratios)), float(np.median(reset_rates))
    env.close()

    pix = make(task, obs_mode="pixels", image_size=cfg.image_size)
    pix_time, pix_steps = 0.0, 0
    while pix_steps < cfg.pixel_steps:
        step_time, steps, _ = _env_episode_time(pix, actions, cfg.seed)
        pix_time, pix_steps = pix_time + step_time, pix_steps + steps
    pixel_rate = pix_steps / pix_time
    pix.close()

    env = make(task)
    start = time.perf_counter()
    for k in range(cfg.expert_episodes):
        obs, info = env.reset(seed=cfg.seed + k)
        expert = make_expert(env)
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(expert.act(obs, info))
            done = term or trunc
    expert_rate = cfg.expert_episodes / (time.perf_counter() - start)
    env.close()
    return {
        "mj_step_per_s": raw,
        "mj_step_per_s_at_rest": raw_rest,
        "n_substeps": env.n_substeps,
        "state_steps_per_s": state_rate,
        "state_ratio": ratio,
        "state_ratio_rounds": ratios,
        "state_ok": ratio >= STATE_RATIO_TARGET,
        "resets_per_s": reset_rate,
        "pixel_steps_per_s": pixel_rate,
        "pixel_target_per_s": PIXEL_TARGET,
        "pixel_ok": pixel_rate >= PIXEL_TARGET,
        "expert_episodes_per_s": expert_rate,
        "expert_episode_steps": len(actions),
    }


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def machine_info() -> dict:
    import os

    return {
        "platform": platform.platform(),
        "processor": _cpu_model(),
        "cpus": os.cpu_count(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "mujoco_gl": os.environ.get("MUJOCO_GL", ""),
    }


def bench_env(cfg: BenchEnvConfig) -> dict:
    result = {"config": asdict(cfg), "machine": machine_info(), "tasks": {}}
    for task in cfg.tasks or list_tasks():
        result["tasks"][task] = bench_task(task, cfg)
    if cfg.out:
        write_json_atomic(cfg.out, result)
    return result


def format_table(result: dict) -> str:
    lines = [
        f"Machine: {result['machine']['processor']}, {result['machine']['cpus']} CPUs, "
        f"MuJoCo {result['machine']['mujoco']}, MUJOCO_GL={result['machine']['mujoco_gl']}",
        "",
        "| task | mj_step/s (expert trajectory) | mj_step/s (at rest) | env steps/s (state) "
        "| ratio to mj_step/s / 20 (target 0.6) | env steps/s (3 x 64x64 pixels, target 150) "
        "| resets/s | expert episodes/s |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for task, r in result["tasks"].items():
        lines.append(
            f"| {task} | {r['mj_step_per_s']:,.0f} | {r['mj_step_per_s_at_rest']:,.0f} "
            f"| {r['state_steps_per_s']:,.0f} | {r['state_ratio']:.2f} "
            f"{'ok' if r['state_ok'] else 'MISS'} | {r['pixel_steps_per_s']:,.0f} "
            f"{'ok' if r['pixel_ok'] else 'MISS'} | {r['resets_per_s']:,.0f} "
            f"| {r['expert_episodes_per_s']:.2f} |"
        )
    return "\n".join(lines)
