"""Model configuration shared by every component of the CogWAM policy (``configs/model/*.yaml``).

Sizes: ``tiny`` (tests, under 1M parameters), ``small`` (CPU runs), ``base`` (GPU; the paper's
proportions scaled down: the world stream narrower than the action stream, same depth). Ablations
(paper Sec. 4): ``semantic=False`` (no Semantic State anywhere), ``world=False`` (no world stream: the
"Action MoT"), ``shared_query=True`` (one query set for both streams).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class ModelConfig:
    """Attributes:
    name: preset name.
    d_model: planner width (the VLM's role); also the width of the visual tokens Z_t.
    n_layers / n_heads / ffn_mult: planner transformer depth, heads, feed-forward multiplier.
    world_width / action_width: widths of the two MoT streams (world narrower than action).
    mot_layers / mot_heads / mot_head_dim: MoT depth and the shared attention's heads x head dim.
    n_world_queries: WORLD queries (paper: 16); ACTION queries = ``horizon``.
    horizon / action_dim: action chunk shape the action stream generates.
    teacher_dim: width of each future-latent token (the frozen teacher's output).
    image_patch: patch size of the image stem (pixels per side).
    max_new_tokens: generation budget on UPDATE (paper: 96).
    fm_shift / fm_train_timesteps / fm_inference_steps: flow matching (paper: 5, 1000, 20 Euler steps).
    semantic / world / shared_query: ablation switches.
    relative_slots: every visible object's slot token also sees its position relative to each arm's
        end-effector, at two scales (see :class:`~cogwam_rl.encoders.StateEncoder`). Off in the presets, so
        checkpoints from before the option load and hash as they did.
    separate_semantic: the semantic path (decision slot, generation) runs in a visual encoder and planner
        of its own (``CogWAMModel.semantic_encoder`` / ``semantic_planner``), trained by ``L_sem`` only;
        ``encoder`` / ``planner`` read the Semantic State as tokens for the WORLD / ACTION queries and
        train by the world and action losses only, so the semantic objective pulls nothing the action
        stream reads. Off in the presets (the paper shares one planner).
    sem_relative_slots: with ``separate_semantic`` and ``relative_slots``, False gives the semantic path's
        encoder zeros in place of the relative slot features, so that the gate and the state it writes
        cannot read where each gripper is from each object (an ablation; on ``sequence_press`` the planner
        still names the arm that moved first, from the arm tokens). The parameter shapes and initial draws
        stay those of the True twin. True (the default) = as before.
    decision_threshold: UPDATE when sigmoid-like P(UPDATE) >= threshold (the ``event`` gate).
    dropout: dropout everywhere (0 at these sizes).
    gen_on_keep: share of KEEP decision points whose generation target (``Memory Add: none.`` and the
        unchanged subtask) also trains the generation head, so that ``sync`` / ``async`` regenerations
        are in distribution (paper Q3); see :func:`cogwam_rl.dataset.generation_mask`.
    teacher_path: pixel observations only: a frozen teacher from ``cogwam-rl teacher`` (``.safetensors``);
        empty = a fixed random encoder, the documented fallback. State observations always use the
        fixed projection of the future state.
    """

    name: str = "tiny"
    d_model: int = 64
    n_layers: int = 2
    n_heads: int = 4
    ffn_mult: int = 2
    world_width: int = 32
    action_width: int = 64
    mot_layers: int = 2
    mot_heads: int = 4
    mot_head_dim: int = 16
    n_world_queries: int = 16
    horizon: int = 25
    action_dim: int = 12
    teacher_dim: int = 16
    image_patch: int = 8
    max_new_tokens: int = 96
    fm_shift: float = 5.0
    fm_train_timesteps: int = 1000
    fm_inference_steps: int = 20
    semantic: bool = True
    world: bool = True
    shared_query: bool = False
    relative_slots: bool = False
    separate_semantic: bool = False
    sem_relative_slots: bool = True
    decision_threshold: float = 0.5
    dropout: float = 0.0
    teacher_path: str = ""
    gen_on_keep: float = 0.25
