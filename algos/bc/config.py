"""Configuration of ``cogwam-rl pretrain`` (``configs/pretrain.yaml``; the model group is
``configs/model/*.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from cogwam_rl.model_config import ModelConfig

from .objective import ObjectiveConfig
from .schedule import PAPER_RHO
from .validate import ValidationConfig


@dataclass
class OptimConfig:
    """AdamW as the paper (App. B): betas (0.9, 0.95), eps 1e-8, weight decay 1e-8, global-norm clipping
    1.0, cosine schedule with warmup and a floor; one learning rate per part.

    The paper fine-tunes a *pretrained* VLM backbone at 1e-5 and the fresh queries and action model at
    1e-4. Here every part starts from scratch and runs far fewer steps (thousands, not 50k), so the
    defaults are higher and equal for planner and queries; the ratio stays configurable.

    Attributes:
        lr_planner: visual encoder + planner trunk (the VLM's role) and its heads.
        lr_queries: the WORLD / ACTION (or shared) queries.
        lr_world_action: the world-action MoT.
        warmup_steps: linear warmup (paper: 2,000 of 50,000 = 4%); capped at a tenth of the run.
        lr_floor: the learning rate at the end of the cosine (paper: 5e-7), the same for every part.
    """

    lr_planner: float = 5e-4
    lr_queries: float = 5e-4
    lr_world_action: float = 5e-4
    betas: list[float] = field(default_factory=lambda: [0.9, 0.95])
    eps: float = 1e-8
    weight_decay: float = 1e-8
    warmup_steps: int = 200
    lr_floor: float = 5e-7
    clip_norm: float = 1.0


@dataclass
class PretrainConfig:
    """Attributes:
    name: run name; ``out`` defaults to ``runs/<name>``.
    data: dataset folders of ``cogwam-rl demos`` (concatenated); empty = generate demonstrations of
        ``tasks`` x ``variants`` with ``demo_episodes`` each into ``data/demos-<tasks>-<variants>-<n>``
        (resumable, reused when complete).
    tasks: train on these tasks (empty = every task of the data; all tasks when generating).
    task_weights: relative draw weight of each frame of a task in both batches, ``{task: weight}`` (a task
        not named: 1; ``{}``: uniform over frames, each task's share its share of the frames), e.g.
        ``task_weights={fill_box:2}`` draws fill_box's frames twice as often as the others'.
    task_weights_semantic: the task weights apply to the semantic batch too (default); ``false``: to the
        physical batch only (the action and world losses), the semantic batch drawing uniformly.
    variants / demo_episodes / demo_noise: what to generate when ``data`` is empty (``demo_noise``: DART
        noise on the executed action, the clean expert action is recorded).
    model: the model group (``model=small``, ``model.semantic=false``, ...).
    steps: optimisation steps.
    batch_size: physical batch (frames).
    semantic_counts: semantic batch, UPDATE / hard KEEP / random KEEP (paper: 2 / 2 / 2; 8 / 4 / 4 here).
    future_stride: frames to the world target (paper: 16).
    objective: the loss weights (``lambda_world``, ``lambda_sem``, ``gen_on_keep``). ``lambda_sem`` is 1.0
        here, not the paper's 0.005: the paper fine-tunes a VLM that can already read, these models learn
        reading the scene from scratch (``configs/pretrain.yaml`` gives the measurement).
    optim: optimiser and learning-rate schedule.
    rho: scheduled-sampling ramp, ``[[progress, rho], ...]`` (paper: 0 until 60%, 0.2 at 80%, 0.5 at 100%);
        ``[]`` turns it off.
    ss_mode: ``greedy`` (what inference produces) or ``teacher_forced`` (a cheaper approximation).
    val: validation on the held-out episodes.
    log_every / checkpoint_every: steps between log lines and resumable checkpoints.
    keep_checkpoints: ``checkpoints/step_<N>`` folders kept (oldest deleted first).
    logger: ``csv``, ``tensorboard`` or ``wandb`` (a TorchRL logger), or ``""`` for none.
    out: run folder (default ``runs/<name>``).
    resume: continue the run in ``out`` from its last complete checkpoint.
    init: a run or checkpoint folder whose model weights (normalisation statistics included) start this
        run, with a fresh optimiser, schedule and step count: a second training phase with another
        recipe (task weights, learning rates, rho). ``model`` must equal the checkpoint's and the data
        must have its vocabulary; ``""``: a fresh initialisation. A resumed run keeps its own weights.
    train: ``all`` (the joint objective) or ``semantic``: the semantic path only (``sem_encoder`` +
        ``sem_planner`` of a ``separate_semantic`` model) on the semantic batch and ``lambda_sem L_sem``,
        with no physical batch and no scheduled sampling; the action stream keeps the weights it starts
        with (``init=``, or a fresh draw) and its optimiser state holds nothing. A step costs about a fifth
        of a joint one (``tiny``, 2 CPU threads: 0.047 against 0.246 s); ``cogwam-rl graft`` then puts the
        planner beside any run's action stream.
        ``action``: the rest only (the physical batch, ``L_action + lambda_world L_world``), the semantic
        path frozen (``separate_semantic``): scheduled sampling conditions on its predictions as it is
        (0.215 s a step at rho 0 against the joint 0.246 s, no semantic batch).
    seed: initialisation, batch and noise seed.
    threads: torch threads (0 = torch's default).
    device: where the model trains (``cpu``, ``cuda``, ``cuda:<i>``, ``mps``); the batches and every random
        draw are made on the CPU as on any device (:mod:`cogwam_rl.device`), and a run may resume on
        another device.
    """

    name: str = "pretrain"
    data: list[str] = field(default_factory=list)
    tasks: list[str] = field(default_factory=list)
    task_weights: dict[str, float] = field(default_factory=dict)
    task_weights_semantic: bool = True
    variants: list[str] = field(default_factory=lambda: ["std"])
    demo_episodes: int = 100
    demo_noise: float = 0.1
    model: ModelConfig = field(default_factory=ModelConfig)
    steps: int = 2000
    batch_size: int = 32
    semantic_counts: list[int] = field(default_factory=lambda: [8, 4, 4])
    future_stride: int = 16
    objective: ObjectiveConfig = field(default_factory=lambda: ObjectiveConfig(lambda_sem=1.0))
    optim: OptimConfig = field(default_factory=OptimConfig)
    rho: list[list[float]] = field(default_factory=lambda: [list(p) for p in PAPER_RHO])
    ss_mode: str = "greedy"
    val: ValidationConfig = field(default_factory=ValidationConfig)
    log_every: int = 25
    checkpoint_every: int = 500
    keep_checkpoints: int = 2
    logger: str = "csv"
    out: str = ""
    resume: bool = False
    init: str = ""
    train: str = "all"
    seed: int = 0
    threads: int = 0
    device: str = "cpu"
