"""Configuration of ``cogwam-rl finetune algo=exposure`` (``configs/algo/exposure.yaml``)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..bc.objective import ObjectiveConfig
from ..finetune_config import FinetuneCommon


@dataclass
class ExposureAlgo:
    """DAgger over the Semantic State (see ``algos/exposure/train.py``).

    Attributes:
        iterations: collect + train rounds.
        num_envs / frames_per_batch: envs side by side; replanning steps collected per iteration.
        updates: optimisation steps per iteration; batch_size: decision points per step.
        lr / clip_norm / weight_decay: AdamW on every trainable part of the model.
        online_ratio: on-policy share of each batch (the rest: demonstrations).
        buffer_size: on-policy samples kept (FIFO).
        offline_samples: demonstration decision points loaded into the offline buffer.
        data: demonstration folders; empty = generate ``demo_episodes`` per task (DART noise
            ``demo_noise``) into ``data/`` (reused when complete).
        demo_tasks: the tasks whose demonstrations fill the offline share of each batch; empty = ``tasks``
            (the rolled-out ones). Naming more tasks than are rolled out rehearses them while the
            on-policy share corrects the others (e.g. ``tasks=[sequence_press]`` with all five here).
        beta / beta_end / beta_decay / beta_schedule: DAgger's expert mixing (``schedules.py``).
        rho / rho_lo / rho_hi / rho_schedule: exposure of the action branch to the visited states.
        objective: the imitation loss weights (as pretraining).
        train: which parameters train: ``all`` (the whole model but a frozen teacher), ``semantic``
            (only the semantic path, ``sem_encoder`` and ``sem_planner`` of a ``separate_semantic``
            model: DAgger for the gate and the state it writes, the action stream left as pretrained) or
            ``decision`` (only the decision head, the LayerNorm + linear layer on the decision slot's
            features: DAgger for the gate's timing alone; states, generation and actions stay exactly as
            pretrained; the loss is the decision cross-entropy alone).
        decision_labels: the on-policy decision targets: ``state`` (UPDATE where the carried state
            differs from the sim's true one, :func:`cogwam_rl.labels.relabel`) or ``stage`` (the ``oracle``
            gate's: UPDATE where the true stage count changed since the policy's last UPDATE,
            :class:`~cogwam_rl.algos.exposure.samples.StageLabels`).
        checkpoint_every: iterations between checkpoints (the last one is always written).
    """

    name: str = "exposure"
    iterations: int = 8
    num_envs: int = 10
    frames_per_batch: int = 360
    updates: int = 60
    batch_size: int = 32
    lr: float = 1e-4
    clip_norm: float = 1.0
    weight_decay: float = 1e-8
    online_ratio: float = 0.5
    buffer_size: int = 20000
    offline_samples: int = 4096
    data: list[str] = field(default_factory=list)
    demo_tasks: list[str] = field(default_factory=list)
    demo_episodes: int = 20
    demo_noise: float = 0.1
    beta: float = 0.5
    beta_end: float = 0.0
    beta_decay: float = 0.7
    beta_schedule: str = "linear"
    rho: float = 0.5
    rho_lo: float = 0.1
    rho_hi: float = 0.9
    rho_schedule: str = "fixed"
    objective: ObjectiveConfig = field(default_factory=lambda: ObjectiveConfig(lambda_sem=1.0))
    train: str = "all"
    decision_labels: str = "state"
    checkpoint_every: int = 2


@dataclass
class ExposureConfig(FinetuneCommon):
    name: str = "exposure"
    algo: ExposureAlgo = field(default_factory=ExposureAlgo)
