"""Frozen visual teachers: the feature space in which the world stream predicts the future (paper Sec. 3.4).

The paper's world stream regresses Z_{t+H}, features of a FROZEN DINOv3 encoder on the future frames. Here
that role goes to (best first): a local DINOv2/v3-style checkpoint (:func:`load_dino_checkpoint`, never
downloads); a :class:`PixelTeacher` autoencoder-pretrained on the framework's own rendered frames
(:func:`pretrain_pixel_teacher`); for state observations a fixed projection (:class:`StateTeacher`); and,
only as a fallback, a fixed random conv encoder (:class:`RandomTeacher`). Every teacher returned is frozen
(:func:`freeze`), so the world loss can never move its own targets.
"""

from __future__ import annotations

import hashlib
import json
import math
import re
import sys
import types
from pathlib import Path

import safetensors.torch
import torch
import torch.nn.functional as F
from torch import Tensor, nn

from .atomic import write_bytes_atomic, write_json_atomic
from .encoders import DinoStyleViT, flatten_images, split_state, to_unit_float
from .spec import StateLayoutSpec

PIXEL_TEACHER_FORMAT = "cogwam-rl/pixel-teacher-1"


class CheckpointError(ValueError):
    """A teacher checkpoint that cannot be loaded (unrecognised or inconsistent contents)."""


# -- freezing ------------------------------------------------------------------------------------------
def _frozen_train(self: nn.Module, mode: bool = True) -> nn.Module:
    # Ignore train(True), from the module itself or from a parent's recursive train(): the targets must
    # not change with dropout or normalisation statistics while the student trains.
    return type(self).train(self, False)


def _frozen_forward(self: nn.Module, *args, **kwargs):
    with torch.no_grad():
        return type(self).forward(self, *args, **kwargs)


def freeze(module: nn.Module) -> nn.Module:
    """Freezes ``module`` in place and returns it.

    All parameters get ``requires_grad=False`` and lose any ``.grad``; ``train`` and ``forward`` are
    replaced on the instance (bound methods, so ``copy.deepcopy`` rebinds them to the copy) by an
    eval-only ``train`` and a forward under ``torch.no_grad()``. Works on any ``nn.Module``.
    """
    module.requires_grad_(False)
    for p in module.parameters():
        p.grad = None  # stale gradients (e.g. from pretraining) must not leak into an optimizer step
    if not getattr(module, "_cogwam_frozen", False):
        module.train = types.MethodType(_frozen_train, module)
        module.forward = types.MethodType(_frozen_forward, module)
        module._cogwam_frozen = True
    return module.eval()


def is_frozen(module: nn.Module) -> bool:
    """True if ``module`` went through :func:`freeze` and is still frozen: no parameter requires grad
    and every submodule is in eval mode."""
    return (
        bool(getattr(module, "_cogwam_frozen", False))
        and not any(p.requires_grad for p in module.parameters())
        and not any(m.training for m in module.modules())
    )


def fixed_orthonormal(d_in: int, d_out: int, generator: torch.Generator) -> Tensor:
    """A fixed random ``[d_in, d_out]`` matrix with orthonormal columns (d_in >= d_out, a projection) or
    orthonormal rows (d_in < d_out, a norm-preserving embedding).

    Deterministic for a given generator state: float64 Gaussian from the seeded CPU generator, then QR
    with the sign of ``diag(R)`` fixed so that the result does not depend on the LAPACK build.
    """
    a = torch.randn(max(d_in, d_out), min(d_in, d_out), generator=generator, dtype=torch.float64)
    q, r = torch.linalg.qr(a)
    q = q * torch.where(torch.diagonal(r) >= 0, 1.0, -1.0).to(q)
    return (q if d_in >= d_out else q.T).float().contiguous()


class FixedProjection(nn.Module):
    """A FIXED (not learned) linear map ``[..., d_in] -> [..., d_out]`` by :func:`fixed_orthonormal`,
    seeded by ``seed``; the matrix is a buffer, there are no parameters."""

    def __init__(self, d_in: int, d_out: int, seed: int = 0):
        super().__init__()
        self.register_buffer("weight", fixed_orthonormal(d_in, d_out, torch.Generator().manual_seed(seed)))

    def forward(self, x: Tensor) -> Tensor:
        return x @ self.weight


# -- state teacher --------------------------------------------------------------------------------------
class StateTeacher(nn.Module):
    """The world target for state observations: a FIXED projection of the (future) state, not learned.

    Each entity (arm block, object slot; split as in :class:`~cogwam_rl.encoders.StateEncoder`) is mapped
    to ``teacher_dim`` by a fixed random orthonormal-ish matrix (:func:`fixed_orthonormal`): one per arm,
    one shared by all slots (slots are an unordered set). The matrices come from a CPU generator seeded
    with ``seed``, so they are identical across instances and processes; they are buffers (saved with a
    checkpoint) and there are no parameters. Masked slots give zero tokens.
    """

    def __init__(self, layout: StateLayoutSpec, teacher_dim: int, seed: int = 0):
        super().__init__()
        self.layout, self.teacher_dim, self.seed = layout, teacher_dim, seed
        g = torch.Generator().manual_seed(seed)
        arms = [fixed_orthonormal(layout.proprio_per_arm, teacher_dim, g) for _ in range(layout.n_arms)]
        self.register_buffer("arm_proj", torch.stack(arms))  # [n_arms, proprio_per_arm, teacher_dim]
        self.register_buffer("slot_proj", fixed_orthonormal(layout.slot_dim, teacher_dim, g))
        freeze(self)

    def forward(self, state: Tensor) -> Tensor:
        """Args: state ``[B, state_dim]``. Returns: ``[B, n_entities, teacher_dim]`` (arms, then slots)."""
        arms, slots, mask = split_state(state.float(), self.layout)
        arm_tok = torch.einsum("bap,apt->bat", arms, self.arm_proj)
        return torch.cat([arm_tok, slots @ self.slot_proj], dim=1) * mask.unsqueeze(-1)


# -- pixel teacher -------------------------------------------------------------------------------------
def _check_pixel_args(image_size: int, patch: int) -> int:
    n_down = int(round(math.log2(patch))) if patch >= 1 else -1
    if n_down < 0 or 2**n_down != patch or image_size % patch:
        raise ValueError(f"patch must be a power of 2 dividing image_size, got patch={patch}, {image_size=}")
    return n_down


class PixelTeacher(nn.Module):
    """A small conv encoder: ``log2(patch)`` stride-2 3x3 convs + GELU, then a 1x1 conv to teacher_dim.

    Trainable as constructed; :func:`pretrain_pixel_teacher` trains it as an autoencoder on rendered
    frames and returns it frozen.
    """

    def __init__(self, image_size: int, teacher_dim: int, patch: int = 8, hidden: int = 32):
        super().__init__()
        n_down = _check_pixel_args(image_size, patch)
        self.config = {"image_size": image_size, "teacher_dim": teacher_dim, "patch": patch, "hidden": hidden}
        self.image_size, self.teacher_dim, self.patch = image_size, teacher_dim, patch
        layers: list[nn.Module] = []
        for i in range(n_down):
            layers += [nn.Conv2d(3 if i == 0 else hidden, hidden, 3, stride=2, padding=1), nn.GELU()]
        self.encoder = nn.Sequential(*layers, nn.Conv2d(hidden if n_down else 3, teacher_dim, 1))

    def feature_map(self, x: Tensor) -> Tensor:
        """``[N, 3, H, W]`` float in [0, 1] -> ``[N, teacher_dim, H/patch, W/patch]``."""
        return self.encoder(x * 2.0 - 1.0)  # centre the pixels

    def forward(self, images: Tensor) -> Tensor:
        """Args: images ``[..., 3, H, W]`` uint8 or float in [0, 1].
        Returns: ``[..., P, teacher_dim]``, P = (H/patch) * (W/patch), row-major patches."""
        x, lead = flatten_images(images)
        if x.shape[-1] % self.patch or x.shape[-2] % self.patch:
            raise ValueError(f"image side {tuple(x.shape[-2:])} is not a multiple of patch {self.patch}")
        tok = self.feature_map(x).flatten(2).transpose(1, 2)
        return tok.reshape(*lead, *tok.shape[1:])


class _PixelDecoder(nn.Module):
    """Mirror of the PixelTeacher encoder, used only during pretraining."""

    def __init__(self, teacher_dim: int, patch: int, hidden: int = 32):
        super().__init__()
        n_down = int(round(math.log2(patch)))
        layers: list[nn.Module] = [nn.Conv2d(teacher_dim, hidden, 1), nn.GELU()]
        for _ in range(n_down):
            layers += [nn.ConvTranspose2d(hidden, hidden, 4, stride=2, padding=1), nn.GELU()]
        self.net = nn.Sequential(*layers, nn.Conv2d(hidden, 3, 3, padding=1))

    def forward(self, z: Tensor) -> Tensor:
        return self.net(z)


class RandomTeacher(PixelTeacher):
    """A FIXED RANDOM conv encoder (PixelTeacher architecture, seeded init, frozen at construction).

    Only a documented fallback for when no trained teacher exists (no DINO checkpoint, no pretrained
    PixelTeacher): random conv features keep some spatial/colour structure but are a weak target.
    Prefer :func:`load_dino_checkpoint` or :func:`pretrain_pixel_teacher`.
    """

    def __init__(self, image_size: int, teacher_dim: int, patch: int = 8, hidden: int = 32, seed: int = 0):
        with torch.random.fork_rng(devices=[]):  # seeded init without touching the global RNG
            torch.manual_seed(seed)
            super().__init__(image_size, teacher_dim, patch, hidden)
        freeze(self)


def pretrain_pixel_teacher(
    frames: Tensor,
    *,
    teacher_dim: int = 16,
    patch: int = 8,
    steps: int = 200,
    batch_size: int = 32,
    lr: float = 1e-3,
    seed: int = 0,
    progress: bool = False,
    hidden: int = 32,
) -> tuple[PixelTeacher, dict]:
    """Trains a PixelTeacher + decoder as an autoencoder (MSE on [0, 1] pixels) and freezes the encoder.

    Args:
        frames: ``[N, 3, H, W]`` uint8 rendered frames (H = W).
        teacher_dim / patch: token width and pixels per token side.
        steps / batch_size / lr: Adam steps, minibatch size (sampled with replacement), learning rate.
        seed: seeds the init and the batches (the global RNG is left untouched).
        progress: print the loss about ten times to stderr.
        hidden: conv channels of the encoder and decoder.

    Returns:
        The frozen encoder and a history dict: ``loss`` (per step), ``first_loss``, ``last_loss``, and
        ``eval_loss_before`` / ``eval_loss_after`` on a fixed subset of up to 256 frames.
    """
    if frames.dim() != 4 or frames.shape[1] != 3 or frames.shape[2] != frames.shape[3]:
        raise ValueError(f"frames must have shape [N, 3, H, H], got {tuple(frames.shape)}")
    if frames.dtype != torch.uint8:
        raise ValueError(f"frames must be uint8, got {frames.dtype}")
    if steps < 1 or frames.shape[0] < 1:
        raise ValueError(f"need steps >= 1 and at least one frame, got {steps=}, {frames.shape[0]} frames")
    x_all = to_unit_float(frames)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        enc = PixelTeacher(frames.shape[-1], teacher_dim, patch, hidden)
        dec = _PixelDecoder(teacher_dim, patch, hidden)
    g = torch.Generator().manual_seed(seed)
    opt = torch.optim.Adam([*enc.parameters(), *dec.parameters()], lr=lr)
    eval_x = x_all[:256]

    def eval_loss() -> float:
        with torch.no_grad():
            return F.mse_loss(dec(enc.feature_map(eval_x)), eval_x).item()

    history: dict = {"loss": [], "eval_loss_before": eval_loss()}
    for step in range(steps):
        x = x_all[torch.randint(x_all.shape[0], (batch_size,), generator=g)]
        loss = F.mse_loss(dec(enc.feature_map(x)), x)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        history["loss"].append(loss.item())
        if progress and (step % max(1, steps // 10) == 0 or step == steps - 1):
            print(f"pixel teacher step {step + 1}/{steps}: loss {loss.item():.5f}", file=sys.stderr)
    history.update(first_loss=history["loss"][0], last_loss=history["loss"][-1], eval_loss_after=eval_loss())
    return freeze(enc), history


def _sidecar(path: Path) -> Path:
    if path.suffix != ".safetensors":
        raise ValueError(f"teacher weights path must end in .safetensors, got {path}")
    return path.with_suffix(".json")


def save_teacher(teacher: PixelTeacher, path: str | Path) -> Path:
    """Writes ``path`` (``.safetensors`` weights) and ``path.with_suffix('.json')`` (constructor args and
    the weights' sha256, so that a mismatched pair is detected), both atomically. Returns ``path``."""
    if not isinstance(teacher, PixelTeacher):
        raise TypeError(f"save_teacher saves a PixelTeacher, got {type(teacher).__name__}")
    path = Path(path)
    sidecar = _sidecar(path)
    data = safetensors.torch.save({k: v.detach().cpu().contiguous() for k, v in teacher.state_dict().items()})
    write_bytes_atomic(path, data)
    meta = {"format": PIXEL_TEACHER_FORMAT, "class": type(teacher).__name__, "args": teacher.config}
    write_json_atomic(sidecar, {**meta, "sha256": hashlib.sha256(data).hexdigest()})
    return path


def load_teacher(path: str | Path) -> PixelTeacher:
    """Loads a teacher written by :func:`save_teacher`; returns it frozen."""
    path = Path(path)
    sidecar = _sidecar(path)
    for p in (path, sidecar):
        if not p.is_file():
            raise FileNotFoundError(f"teacher file not found: {p}")
    meta = json.loads(sidecar.read_text())
    if meta.get("format") != PIXEL_TEACHER_FORMAT:
        raise CheckpointError(f"{sidecar}: format {meta.get('format')!r}, expected {PIXEL_TEACHER_FORMAT!r}")
    data = path.read_bytes()
    if hashlib.sha256(data).hexdigest() != meta.get("sha256"):
        raise CheckpointError(f"{path} does not match the sha256 recorded in {sidecar}")
    teacher = PixelTeacher(**meta["args"])
    teacher.load_state_dict(safetensors.torch.load(data))
    return freeze(teacher)


_IGNORED_KEYS = re.compile(r"^(mask_token|head\..*|dino_head\..*)$")  # training-only parts of checkpoints


def _unwrap_state_dict(obj: object) -> dict[str, Tensor]:
    # Training checkpoints nest the weights ({"teacher": {"backbone.x": ...}}, {"model": ...}).
    while isinstance(obj, dict):
        inner = next(
            (obj[k] for k in ("teacher", "model", "state_dict") if isinstance(obj.get(k), dict)), None
        )
        if inner is None:
            break
        obj = inner
    if not isinstance(obj, dict) or not obj or not all(isinstance(v, Tensor) for v in obj.values()):
        raise CheckpointError("checkpoint is not a state dict of tensors (or one nested under model/teacher)")
    for prefix in ("module.", "backbone."):
        if all(k.startswith(prefix) for k in obj):
            obj = {k[len(prefix) :]: v for k, v in obj.items()}
    return obj


def load_dino_checkpoint(path: str | Path, *, teacher_dim: int | None = None, seed: int = 0) -> nn.Module:
    """Loads a LOCAL DINOv2/v3-style ViT checkpoint (never downloads) as a frozen :class:`DinoStyleViT`.

    Width, patch size, depth, MLP width, LayerScale and registers are inferred from the tensor shapes;
    the head count comes from ``config.json`` next to the file (``num_heads``, ``n_heads`` or
    ``num_attention_heads``), else ``max(1, width // 64)``.

    Args:
        path: ``.safetensors`` (read with safetensors) or ``.pth``/``.pt``/``.bin`` (read with
            ``torch.load(weights_only=True)``, which never unpickles arbitrary objects).
        teacher_dim / seed: if ``teacher_dim`` is set, the patch tokens go through a
            :class:`FixedProjection` to that width.

    Returns:
        A frozen module: ``images [B, 3, H, W] -> [B, P, width or teacher_dim]``; the ViT itself, or
        ``nn.Sequential(vit, FixedProjection)`` (the ViT is ``[0]``).

    Raises:
        FileNotFoundError: no such file.
        CheckpointError: unrecognised state dict (names the missing / unexpected keys) or wrong shapes.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"DINO checkpoint not found: {path}")
    if path.suffix == ".safetensors":
        raw: object = safetensors.torch.load_file(str(path))
    elif path.suffix in (".pth", ".pt", ".bin"):
        raw = torch.load(path, map_location="cpu", weights_only=True)
    else:
        raise CheckpointError(f"{path}: unknown checkpoint suffix (use .safetensors, .pth, .pt or .bin)")
    sd = {k: v for k, v in _unwrap_state_dict(raw).items() if not _IGNORED_KEYS.match(k)}
    missing = [k for k in ("patch_embed.proj.weight", "pos_embed", "cls_token") if k not in sd]
    depth = 1 + max((int(m.group(1)) for k in sd if (m := re.match(r"blocks\.(\d+)\.", k))), default=-1)
    if missing or depth == 0:
        raise CheckpointError(f"{path}: not a DINO-style ViT, missing keys {missing or ['blocks.0.*']}")
    width, _, patch, patch_w = sd["patch_embed.proj.weight"].shape
    config = path.parent / "config.json"
    cfg = json.loads(config.read_text()) if config.is_file() else {}
    heads = next((cfg[k] for k in ("num_heads", "n_heads", "num_attention_heads") if k in cfg), None)
    fc1, reg = sd.get("blocks.0.mlp.fc1.weight"), sd.get("register_tokens")
    args = {
        "embed_dim": width,
        "depth": depth,
        "num_heads": int(heads) if heads is not None else max(1, width // 64),
        "patch_size": patch,
        "num_patches": sd["pos_embed"].shape[1] - 1,
        "mlp_hidden": None if fc1 is None else fc1.shape[0],
        "layerscale": "blocks.0.ls1.gamma" in sd,
        "num_register_tokens": 0 if reg is None else reg.shape[1],
    }
    try:
        vit = DinoStyleViT(**args)
    except ValueError as e:
        raise CheckpointError(f"{path}: inconsistent ViT shape ({e})") from e
    expected = set(vit.state_dict())
    missing, unexpected = sorted(expected - set(sd)), sorted(set(sd) - expected)
    if missing or unexpected or patch != patch_w:
        raise CheckpointError(
            f"{path}: unrecognised state dict, missing keys {missing}, unexpected {unexpected}"
        )
    try:
        vit.load_state_dict(sd)
    except RuntimeError as e:  # shape mismatches
        raise CheckpointError(f"{path}: {e}") from e
    vit.config = args
    if teacher_dim is None:
        return freeze(vit)
    return freeze(nn.Sequential(freeze(vit), FixedProjection(width, teacher_dim, seed)))
