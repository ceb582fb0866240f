"""``make quickstart``: the main job. Until the training issues land it renders the task gallery and
rolls out the scripted experts; later issues extend it to pretraining and fine-tuning."""

from __future__ import annotations

from dataclasses import dataclass, field

from cogwam_rl.envs.expert_eval import ExpertCheckConfig, check_experts, format_table
from cogwam_rl.envs.gallery import GalleryConfig, render_gallery


@dataclass
class QuickstartConfig:
    gallery: GalleryConfig = field(default_factory=lambda: GalleryConfig(out="runs/quickstart/gallery"))
    experts: ExpertCheckConfig = field(
        default_factory=lambda: ExpertCheckConfig(
            episodes=10, perturbed=5, random_episodes=5, out="runs/quickstart/experts.json"
        )
    )


def run(cfg: QuickstartConfig, progress: bool = True) -> dict:
    """Renders the gallery and runs the expert checks; returns the expert summary."""
    written = render_gallery(cfg.gallery)
    print(f"gallery: {len(written)} images in {cfg.gallery.out}")
    summary = check_experts(cfg.experts, progress=progress)
    print(format_table(summary))
    if cfg.experts.out:
        print(f"expert results: {cfg.experts.out}")
    return summary
