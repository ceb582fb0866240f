"""``cogwam-rl teacher``: pretrain the frozen visual teacher on the framework's own rendered frames.

The paper's world stream predicts future features of a frozen DINOv3; no such weights can be downloaded
here, so a small conv encoder is pretrained as an autoencoder on frames the scripted experts produce,
then frozen (``cogwam_rl.teacher``). Pass the written file as ``model.teacher_path`` for pixel policies.
A local DINOv2-style checkpoint can be loaded instead with ``cogwam_rl.teacher.load_dino_checkpoint``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import torch
from tqdm import tqdm

from cogwam_rl.atomic import write_json_atomic
from cogwam_rl.envs import list_tasks, make, make_expert
from cogwam_rl.seeds import seed_for
from cogwam_rl.teacher import pretrain_pixel_teacher, save_teacher


@dataclass
class TeacherConfig:
    """Attributes:
    tasks: tasks whose frames are rendered (default: all).
    episodes: expert episodes per task.
    every: keep every n-th control step's frames (all cameras).
    image_size / teacher_dim / patch: the teacher's input size, token width and patch.
    steps / batch_size / lr: autoencoder training.
    out: the ``.safetensors`` file (a ``.json`` sidecar is written beside it).
    """

    tasks: list[str] = field(default_factory=list)
    episodes: int = 4
    every: int = 5
    image_size: int = 64
    teacher_dim: int = 16
    patch: int = 8
    steps: int = 300
    batch_size: int = 32
    lr: float = 1e-3
    out: str = "results/teacher/pixel_teacher.safetensors"


def render_frames(cfg: TeacherConfig, progress: bool = True) -> torch.Tensor:
    """``[N, 3, H, W]`` uint8 frames of expert episodes (demonstration seeds), every camera."""
    frames = []
    for task in tqdm(cfg.tasks or list_tasks(), desc="render", disable=not progress):
        env = make(task, obs_mode="pixels", image_size=cfg.image_size)
        for i in range(cfg.episodes):
            obs, info = env.reset(seed=seed_for("demos", 900_000 + i))
            expert, done, t = make_expert(env), False, 0
            while not done:
                if t % cfg.every == 0:
                    frames += [img.transpose(2, 0, 1) for key, img in obs.items() if key.startswith("image_")]
                obs, _, term, trunc, info = env.step(expert.act(obs, info))
                done, t = term or trunc, t + 1
        env.close()
    return torch.from_numpy(np.stack(frames))


def train_teacher(cfg: TeacherConfig, progress: bool = True) -> dict:
    frames = render_frames(cfg, progress)
    teacher, history = pretrain_pixel_teacher(
        frames,
        teacher_dim=cfg.teacher_dim,
        patch=cfg.patch,
        steps=cfg.steps,
        batch_size=cfg.batch_size,
        lr=cfg.lr,
        progress=progress,
    )
    save_teacher(teacher, cfg.out)
    summary = {"frames": len(frames), "first_loss": history["first_loss"], "last_loss": history["last_loss"]}
    write_json_atomic(
        str(cfg.out).replace(".safetensors", ".history.json"), {**summary, "loss": history["loss"]}
    )
    return summary
