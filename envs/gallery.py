"""``cogwam-rl gallery``: every task's cameras rendered to PNG, at reset and mid-episode."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cogwam_rl.atomic import save_png_atomic

from . import list_tasks, make, make_expert
from .scene import CAMERAS


@dataclass
class GalleryConfig:
    """Attributes:
    tasks: tasks to render (default: all).
    variant: task variant.
    size: image side in pixels.
    seed: episode seed.
    mid_steps: expert steps before the mid-episode frame (0 = only the reset frame).
    out: output folder.
    """

    tasks: list[str] = field(default_factory=list)
    variant: str = "std"
    size: int = 256
    seed: int = 0
    mid_steps: int = 45
    out: str = "docs/gallery"


def render_task(task: str, cfg: GalleryConfig) -> dict[str, np.ndarray]:
    """Camera images of one episode: ``{"<camera>@reset": img, "<camera>@t<N>": img, ...}``."""
    env = make(task, variant=cfg.variant, render_size=cfg.size, image_size=cfg.size)
    try:
        obs, info = env.reset(seed=cfg.seed)
        frames = {f"{cam}@reset": img for cam, img in env.render_cameras(cfg.size).items()}
        if cfg.mid_steps > 0:
            expert = make_expert(env)
            for _ in range(cfg.mid_steps):
                obs, _, term, trunc, info = env.step(expert.act(obs, info))
                if term or trunc:
                    break
            frames.update({f"{cam}@t{info['t']}": img for cam, img in env.render_cameras(cfg.size).items()})
        return frames
    finally:
        env.close()


def montage(frames: dict[str, np.ndarray], pad: int = 4) -> np.ndarray:
    """Rows = moments (reset, mid-episode), columns = cameras."""
    moments = sorted({k.split("@")[1] for k in frames}, key=lambda m: (m != "reset", m))
    rows = []
    for moment in moments:
        imgs = [frames[f"{cam}@{moment}"] for cam in CAMERAS]
        h = imgs[0].shape[0]
        sep = np.full((h, pad, 3), 255, np.uint8)
        row = [imgs[0]]
        for img in imgs[1:]:
            row += [sep, img]
        rows.append(np.concatenate(row, axis=1))
    sep = np.full((pad, rows[0].shape[1], 3), 255, np.uint8)
    out = [rows[0]]
    for row in rows[1:]:
        out += [sep, row]
    return np.concatenate(out, axis=0)


def render_gallery(cfg: GalleryConfig) -> list[Path]:
    """Writes ``<out>/<task>_<camera>.png`` (reset frame) and ``<out>/<task>.png`` (montage)."""
    written = []
    for task in cfg.tasks or list_tasks():
        frames = render_task(task, cfg)
        for key, img in frames.items():
            cam, moment = key.split("@")
            if moment == "reset":
                written.append(save_png_atomic(Path(cfg.out) / f"{task}_{cam}.png", img))
        written.append(save_png_atomic(Path(cfg.out) / f"{task}.png", montage(frames)))
    return written
