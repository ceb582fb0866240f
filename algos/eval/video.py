"""Episode media: a head-camera video with the gate decision, the active subtask and the memory overlaid per
frame, and a timeline PNG (decision ticks over control time, true stage boundaries, stage labels).

The video replays the episode's recorded actions from its seed in an env with rendering (the task envs are
deterministic given seed and actions, so the replay is the evaluated episode, whatever batch it ran in);
:func:`replay_frames` reports whether the replay reproduced the record (length and success). MP4 through
``imageio`` + ``imageio-ffmpeg`` when importable, else an animated GIF through Pillow.
"""

from __future__ import annotations

import io
import os
import tempfile
import textwrap
from pathlib import Path

import numpy as np

from cogwam_rl.atomic import write_bytes_atomic
from cogwam_rl.envs import make
from cogwam_rl.envs.base import CONTROL_HZ

PANEL_LINES = 6
LINE_PX = 12


def _font():
    from PIL import ImageFont

    return ImageFont.load_default()


def overlay(frame: np.ndarray, t: int, decision: int, subtask: str, memory: str, fresh: bool) -> np.ndarray:
    """The frame ``[S, S, 3]`` above a text panel: control step, KEEP/UPDATE of the chunk being executed
    (highlighted on the first frames after an UPDATE), subtask, last memory lines. Height rounded up to a
    multiple of 16 (video codecs' macro blocks)."""
    from PIL import Image, ImageDraw

    h, w = frame.shape[:2]
    panel = PANEL_LINES * LINE_PX + 6
    total = -(-(h + panel) // 16) * 16
    img = Image.new("RGB", (w, total), (20, 20, 20))
    img.paste(Image.fromarray(frame), (0, 0))
    draw, font = ImageDraw.Draw(img), _font()
    chars = max(8, w // 6)
    label = "UPDATE" if decision else "KEEP"
    colour = (255, 80, 60) if decision else (160, 200, 160)
    if decision and fresh:
        draw.rectangle([0, 0, w - 1, h - 1], outline=colour, width=3)
    y = h + 3
    draw.text((3, y), f"t={t} ({t / CONTROL_HZ:.1f} s)", fill=(230, 230, 230), font=font)
    draw.text((w - 6 * len(label) - 4, y), label, fill=colour, font=font)
    lines = textwrap.wrap(f"subtask: {subtask or 'n/a'}", chars)[:2]
    mem = textwrap.wrap(f"memory: {memory or 'n/a'}", chars)
    lines += mem[-(PANEL_LINES - 1 - len(lines)) :]
    for k, line in enumerate(lines):
        draw.text(
            (3, y + LINE_PX * (k + 1)), line, fill=(200, 200, 255) if k < 1 else (220, 220, 220), font=font
        )
    return np.asarray(img)


def replay_frames(record: dict, trace: dict, *, size: int = 192, max_steps: int = 0) -> tuple[list, bool]:
    """Re-runs the episode from its seed with the recorded actions, rendering the head camera after reset and
    after every control step: ``(frames with overlays, faithful)``."""
    kw = {"max_episode_steps": max_steps} if max_steps else {}
    env = make(record["task"], variant=record["variant"], render_mode="rgb_array", render_size=size, **kw)
    ticks = [int(t) for t in trace["tick"]]
    decisions = record["decisions"]
    try:
        _, info = env.reset(seed=int(record["seed"]))
        frames, j = [], 0
        actions = trace["actions"]
        for k in range(len(actions) + 1):
            while j + 1 < len(ticks) and ticks[j + 1] <= k:
                j += 1
            if k > 0:
                info = env.step(actions[k - 1])[4]
            d = int(decisions[j]) if decisions else 0
            fresh = k - ticks[j] < 4 if ticks else False
            sub, mem = (str(trace["subtask"][j]), str(trace["memory"][j])) if ticks else ("", "")
            frames.append(overlay(env.render(), int(info["t"]), d, sub, mem, fresh))
        faithful = int(info["t"]) == int(record["length"]) and bool(info["success"]) == bool(
            record["success"]
        )
        return frames, faithful
    finally:
        env.close()


def write_video(frames: list[np.ndarray], stem: str | Path, *, fps: int = CONTROL_HZ) -> Path:
    """``<stem>.mp4`` (imageio-ffmpeg) or ``<stem>.gif`` (Pillow) when imageio is missing."""
    stem = Path(stem)
    try:
        import imageio.v2 as imageio
        import imageio_ffmpeg  # noqa: F401 - the backend imageio's FFMPEG format needs
    except ImportError:
        return _write_gif(frames, stem.with_suffix(".gif"), fps)
    path = stem.with_suffix(".mp4")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".mp4", dir=path.parent)
    os.close(fd)
    try:
        with imageio.get_writer(tmp, fps=fps, codec="libx264", quality=7, macro_block_size=16) as writer:
            for frame in frames:
                writer.append_data(frame)
        data = Path(tmp).read_bytes()
    finally:
        Path(tmp).unlink(missing_ok=True)
    return write_bytes_atomic(path, data)


def _write_gif(frames: list[np.ndarray], path: Path, fps: int) -> Path:
    from PIL import Image

    images = [Image.fromarray(f) for f in frames]
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=1000 // fps, loop=0)
    return write_bytes_atomic(path, buf.getvalue())


def timeline_png(record: dict, path: str | Path) -> Path:
    """Decision ticks (UPDATE red, KEEP grey) and semantic correctness per tick over control time, true stage
    boundaries as vertical lines, the true subtask of each stage as labels."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ticks, decisions = record["ticks"], record["decisions"]
    length = max(int(record["length"]), 1)
    fig, ax = plt.subplots(figsize=(10, 2.6), dpi=100)
    try:
        upd = [t for t, d in zip(ticks, decisions, strict=True) if d]
        keep = [t for t, d in zip(ticks, decisions, strict=True) if not d]
        ax.scatter(keep, [1] * len(keep), marker="|", s=120, c="0.6", label="KEEP")
        ax.scatter(upd, [1] * len(upd), marker="|", s=300, c="tab:red", linewidths=2, label="UPDATE")
        if record.get("semantic") and record.get("sem_ok"):
            ok = record["sem_ok"]
            ax.scatter(
                [t for t, o in zip(ticks, ok, strict=True) if o],
                [0] * sum(ok),
                marker="o",
                s=14,
                c="tab:green",
                label="subtask right",
            )
            ax.scatter(
                [t for t, o in zip(ticks, ok, strict=True) if not o],
                [0] * (len(ok) - sum(ok)),
                marker="x",
                s=14,
                c="k",
                label="subtask wrong",
            )
        edges = [0, *record["boundaries"], length]
        for b in record["boundaries"]:
            ax.axvline(b, color="tab:blue", ls="--", lw=1)
        for k, text in enumerate(record.get("stage_texts", [])[: len(edges) - 1]):
            mid = (edges[k] + edges[k + 1]) / 2
            ax.text(mid, 1.55 + 0.35 * (k % 2), textwrap.shorten(text, 34), ha="center", fontsize=7)
        ax.set_xlim(-2, length + 2)
        ax.set_ylim(-0.6, 2.3)
        ax.set_yticks([0, 1], ["semantic", "gate"])
        ax.set_xlabel(f"control step ({1000 // CONTROL_HZ} ms each)")
        status = "success" if record["success"] else ("unstable" if record["unstable"] else "fail")
        ax.set_title(
            f"{record['task']}/{record['variant']} seed {record['seed']}, gate {record['gate']}: {status}, "
            f"SSR {100 * record['ssr']:.0f}%, {len(upd)} UPDATE / {len(ticks)} decisions",
            fontsize=9,
        )
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=7, frameon=False)
        fig.tight_layout()
        buf = io.BytesIO()
        fig.savefig(buf, format="png")
    finally:
        plt.close(fig)
    return write_bytes_atomic(path, buf.getvalue())
