"""Observation encoders: state vectors and camera images -> the current visual tokens Z_t (paper Sec. 3.4).

Z_t is the "current visual anchor" that both MoT streams attend to. In this framework an observation is
a flat state vector (:class:`~cogwam_rl.spec.StateLayoutSpec`), camera images, or both:

* :class:`StateEncoder` gives one token per arm and one per object slot (entity tokens), with a mask
  that hides unused slots;
* :class:`ImageEncoder` gives patch tokens from a small conv stem, one set per camera;
* :class:`VisualEncoder` concatenates the two into ``(tokens [B, Nz, d_model], mask [B, Nz])``;
* :class:`DinoStyleViT` is the ViT architecture of a local DINOv2/v3-style teacher checkpoint.

The first three are TRAINED with the policy. The frozen teachers that give the world stream its
future-latent targets live in :mod:`cogwam_rl.teacher`.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import torch
import torch.nn.functional as F
from torch import Tensor, nn

from .model_config import ModelConfig
from .spec import StateLayoutSpec

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def to_unit_float(images: Tensor) -> Tensor:
    """Images as float32 in [0, 1]: uint8 is divided by 255, float input is taken as already in [0, 1].

    Args:
        images: ``[..., 3, H, W]`` uint8 or floating point.

    Returns:
        ``[..., 3, H, W]`` float32.
    """
    if images.dtype == torch.uint8:
        return images.float() / 255.0
    if not images.is_floating_point():
        raise ValueError(f"images must be uint8 or floating point, got dtype {images.dtype}")
    return images.float()


def split_state(state: Tensor, layout: StateLayoutSpec) -> tuple[Tensor, Tensor, Tensor]:
    """Splits flat state vectors into arm blocks, slot vectors and the entity mask.

    Args:
        state: ``[B, state_dim]`` raw (un-normalised) state; the mask is read from it.
        layout: the state layout.

    Returns:
        ``arms [B, n_arms, proprio_per_arm]``, ``slots [B, n_slots, slot_dim]`` and
        ``mask [B, n_entities]`` bool: True for every arm and for slots whose slot-mask entry (the last
        entry of the slot) is 1.

    Raises:
        ValueError: if ``state`` is not ``[B, state_dim]``.
    """
    if state.dim() != 2 or state.shape[-1] != layout.state_dim:
        raise ValueError(
            f"state must have shape [B, state_dim={layout.state_dim}] for layout {layout}, "
            f"got {tuple(state.shape)}"
        )
    b = state.shape[0]
    n_arm = layout.n_arms * layout.proprio_per_arm
    arms = state[:, :n_arm].reshape(b, layout.n_arms, layout.proprio_per_arm)
    slots = state[:, n_arm:].reshape(b, layout.n_slots, layout.slot_dim)
    # Threshold rather than == 1 so that a float round trip (or noise) cannot flip the mask.
    slot_valid = slots[..., -1] > 0.5
    arm_valid = torch.ones(b, layout.n_arms, dtype=torch.bool, device=state.device)
    return arms, slots, torch.cat([arm_valid, slot_valid], dim=1)


# state normalisation: smallest std (state units: metres, radians, unit one-hots) and the clip of z
STD_FLOOR = 0.02
Z_CLIP = 10.0
# relative slot features (ModelConfig.relative_slots): a coarse linear scale over the table and a fine,
# saturating one over the last centimetres of an approach (metres)
REL_COARSE = 0.1
REL_FINE = 0.02


def relative_width(layout: StateLayoutSpec) -> int:
    """Columns of :func:`relative_slot_features` per slot: a coarse and a fine 3-vector per arm."""
    return 6 * layout.n_arms


def relative_slot_features(state: Tensor, layout: StateLayoutSpec) -> Tensor:
    """Each slot's object position relative to each arm's end-effector: ``[B, n_slots, relative_width]``.

    Per arm, ``d = slot position - end-effector position`` (both world frame, metres; the end-effector
    position is entries ``-7:-4`` of the arm's proprio block, before its quaternion), as ``d / REL_COARSE``
    clipped to ``+-Z_CLIP`` and ``tanh(d / REL_FINE)``. Hidden and unused slots (visibility 0) get zeros.

    Args:
        state: ``[B, state_dim]`` raw (un-normalised) state.
    """
    arms, slots, _ = split_state(state.float(), layout)
    pos0 = layout.n_types + layout.n_colors
    ee = arms[..., -7:-4]  # [B, n_arms, 3]
    d = slots[..., None, pos0 : pos0 + 3] - ee[:, None]  # [B, n_slots, n_arms, 3]
    feats = torch.cat([(d / REL_COARSE).clamp(-Z_CLIP, Z_CLIP), torch.tanh(d / REL_FINE)], dim=-1)
    visible = slots[..., -2:-1] > 0.5  # the visibility entry, just before the slot mask
    return feats.flatten(2) * visible


class _Encoder(nn.Module):
    def num_parameters(self) -> int:
        """Number of parameters."""
        return sum(p.numel() for p in self.parameters())


def _mlp(d_in: int, d_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(d_in, d_out), nn.GELU(), nn.Linear(d_out, d_out))


class StateEncoder(_Encoder):
    """Entity tokens from a flat state: one token per arm, one per object slot.

    Arm tokens share an MLP on the proprio block and get a learned per-arm embedding (left and right arm
    differ). Slot tokens share an MLP on the slot vector and get a learned slot-type embedding: a table
    over the object types selected by the slot's type one-hot, plus a vector marking "object slot". No
    per-slot-index embedding: slots are an unordered set, so an object's token must not depend on which
    slot it happens to occupy. Unused slots are masked and their tokens zeroed.

    With ``cfg.relative_slots`` the slot MLP also reads :func:`relative_slot_features`: where the object
    is from each gripper, which a grasp needs to centimetre precision and which attention between an arm
    token and a slot token can only reconstruct as a difference of two normalised, embedded positions.
    ``relative_input=False`` feeds zeros there instead (same parameters; ``ModelConfig.sem_relative_slots``).
    """

    def __init__(self, cfg: ModelConfig, layout: StateLayoutSpec, relative_input: bool = True):
        super().__init__()
        self.cfg, self.layout, self.relative_input = cfg, layout, relative_input
        d = cfg.d_model
        self.arm_mlp = _mlp(layout.proprio_per_arm, d)
        rel = relative_width(layout) if cfg.relative_slots else 0
        self.slot_mlp = _mlp(layout.slot_dim + rel, d)
        self.arm_embed = nn.Parameter(torch.randn(layout.n_arms, d) * 0.02)
        self.slot_embed = nn.Parameter(torch.randn(d) * 0.02)
        self.type_embed = nn.Parameter(torch.randn(layout.n_types, d) * 0.02)
        self.norm = nn.LayerNorm(d)
        self.register_buffer("state_mean", torch.zeros(layout.state_dim))
        self.register_buffer("state_std", torch.ones(layout.state_dim))

    def set_normalization(self, mean: Tensor, std: Tensor, eps: float = STD_FLOOR) -> None:
        """Sets the input normalisation ``(state - mean) / std`` (default: identity).

        Args:
            mean: ``[state_dim]``.
            std: ``[state_dim]``; clamped to ``eps`` (default :data:`STD_FLOOR`): features that are
                (nearly) constant in the demonstrations, e.g. a wrist angle the expert never turns,
                vary a little in closed loop, and dividing by their tiny std turned millimetres into
                hundreds of standard deviations (measured: |z| up to 1286). Normalised values are also
                clipped to ``+-Z_CLIP``.
        """
        for name, t in (("mean", mean), ("std", std)):
            if t.shape != (self.layout.state_dim,):
                raise ValueError(f"{name} must have shape [{self.layout.state_dim}], got {tuple(t.shape)}")
        self.state_mean.copy_(mean.to(self.state_mean))
        self.state_std.copy_(std.to(self.state_std).clamp_min(eps))

    def forward(self, state: Tensor) -> tuple[Tensor, Tensor]:
        """Encodes states.

        Args:
            state: ``[B, state_dim]`` raw state.

        Returns:
            ``tokens [B, n_entities, d_model]`` (arms first, then slots) and ``mask [B, n_entities]``
            bool (True = valid token).
        """
        _, raw_slots, mask = split_state(state, self.layout)  # mask from the RAW state, before scaling
        z = ((state.float() - self.state_mean) / self.state_std).clamp(-Z_CLIP, Z_CLIP)
        arms, slots, _ = split_state(z, self.layout)
        if self.cfg.relative_slots:
            if self.relative_input:
                rel = relative_slot_features(state, self.layout)
            else:  # the same columns, read as zeros, without computing what would be dropped
                rel = slots.new_zeros(*slots.shape[:-1], relative_width(self.layout))
            slots = torch.cat([slots, rel], dim=-1)
        arm_tok = self.arm_mlp(arms) + self.arm_embed
        types = raw_slots[..., : self.layout.n_types].float()
        slot_tok = self.slot_mlp(slots) + types @ self.type_embed + self.slot_embed
        tokens = self.norm(torch.cat([arm_tok, slot_tok], dim=1))
        return tokens * mask.unsqueeze(-1), mask


class ImageEncoder(_Encoder):
    """Patch tokens from a small conv stem, for ``n_cameras`` views.

    Stem: conv 3x3 stride 2 + GELU, then a conv whose kernel = stride makes each token cover
    ``cfg.image_patch`` pixels per side (for an odd patch the first conv has stride 1). Tokens get a
    learned 2-D position embedding (row + column tables) and a learned camera embedding, so the streams
    can tell views and places apart after the views are concatenated.
    """

    def __init__(self, cfg: ModelConfig, image_size: int, n_cameras: int):
        super().__init__()
        patch = cfg.image_patch
        if patch < 1 or image_size % patch:
            raise ValueError(f"image_size={image_size} must be a multiple of cfg.image_patch={patch}")
        if n_cameras < 1:
            raise ValueError(f"n_cameras must be >= 1, got {n_cameras}")
        self.cfg, self.image_size, self.n_cameras = cfg, image_size, n_cameras
        self.grid = image_size // patch
        d, hidden = cfg.d_model, max(16, cfg.d_model // 2)
        first_stride = 2 if patch % 2 == 0 else 1
        rest = patch // first_stride
        self.stem = nn.Sequential(
            nn.Conv2d(3, hidden, 3, stride=first_stride, padding=1),
            nn.GELU(),
            nn.Conv2d(hidden, d, rest, stride=rest),
        )
        self.norm = nn.LayerNorm(d)
        self.row_embed = nn.Parameter(torch.randn(self.grid, d) * 0.02)
        self.col_embed = nn.Parameter(torch.randn(self.grid, d) * 0.02)
        self.camera_embed = nn.Parameter(torch.randn(n_cameras, d) * 0.02)
        self.register_buffer("pixel_mean", torch.tensor(IMAGENET_MEAN).view(3, 1, 1), persistent=False)
        self.register_buffer("pixel_std", torch.tensor(IMAGENET_STD).view(3, 1, 1), persistent=False)

    @property
    def tokens_per_camera(self) -> int:
        """P, the patch tokens per camera."""
        return self.grid * self.grid

    def forward(self, images: Tensor) -> Tensor:
        """Encodes images.

        Args:
            images: ``[B, n_cameras, 3, H, W]`` uint8 (0..255) or float (0..1), ``H = W = image_size``.

        Returns:
            ``[B, n_cameras * P, d_model]``, camera-major (all of camera 0's patches first).
        """
        expected = (self.n_cameras, 3, self.image_size, self.image_size)
        if images.dim() != 5 or tuple(images.shape[1:]) != expected:
            raise ValueError(f"images must have shape [B, *{expected}], got {tuple(images.shape)}")
        b = images.shape[0]
        x = (to_unit_float(images).flatten(0, 1) - self.pixel_mean) / self.pixel_std
        feat = self.stem(x)  # [B * n_cam, d, grid, grid]
        tok = self.norm(feat.flatten(2).transpose(1, 2))  # [B * n_cam, P, d], row-major patches
        pos = (self.row_embed[:, None, :] + self.col_embed[None, :, :]).flatten(0, 1)  # [P, d]
        tok = tok.view(b, self.n_cameras, self.tokens_per_camera, -1) + pos + self.camera_embed[:, None, :]
        return tok.flatten(1, 2)


class VisualEncoder(_Encoder):
    """Z_t: entity tokens of the state followed by patch tokens of each camera (in ``cameras`` order).

    Args:
        cfg: model config (``d_model``, ``image_patch``).
        layout: state layout.
        cameras: camera names the image encoder expects; empty = state only.
        image_size: side of the square camera images.
        relative_input: False = the state encoder reads zeros for the relative slot features
            (:class:`StateEncoder`).
    """

    def __init__(
        self,
        cfg: ModelConfig,
        layout: StateLayoutSpec,
        cameras: tuple[str, ...] = (),
        image_size: int = 64,
        relative_input: bool = True,
    ):
        super().__init__()
        if len(set(cameras)) != len(cameras):
            raise ValueError(f"camera names must be unique, got {cameras}")
        self.cfg, self.layout, self.cameras, self.image_size = cfg, layout, tuple(cameras), image_size
        self.state_encoder = StateEncoder(cfg, layout, relative_input)
        self.image_encoder = ImageEncoder(cfg, image_size, len(cameras)) if cameras else None

    def num_tokens(self, state: bool = True, images: bool = True) -> int:
        """Nz for the given inputs present."""
        n = self.layout.n_entities if state else 0
        if images and self.image_encoder is not None:
            n += len(self.cameras) * self.image_encoder.tokens_per_camera
        return n

    def forward(self, state: Tensor | None, images: dict[str, Tensor] | None) -> tuple[Tensor, Tensor]:
        """Encodes an observation.

        Args:
            state: ``[B, state_dim]`` or None.
            images: ``{camera: [B, 3, H, W]}`` (uint8 or float in [0, 1]) with every name in ``cameras``
                (extra keys are ignored, so an env may render more views than the policy uses), or None.

        Returns:
            ``tokens [B, Nz, d_model]`` and ``mask [B, Nz]`` bool (True = valid; patch tokens are always
            valid).

        Raises:
            ValueError: if both inputs are None, the state is mis-shaped, images are given without
                configured cameras, a camera is missing or mis-shaped, or batch sizes differ.
        """
        if state is None and images is None:
            raise ValueError("VisualEncoder needs a state or images (both are None)")
        tokens, masks = [], []
        if state is not None:
            tok, mask = self.state_encoder(state)
            tokens.append(tok)
            masks.append(mask)
        if images is not None:
            if self.image_encoder is None:
                raise ValueError("images were given but this VisualEncoder has no cameras configured")
            missing = [c for c in self.cameras if c not in images]
            if missing:
                raise ValueError(f"missing camera(s) {missing} in images (got keys {sorted(images)})")
            side = self.image_size
            b = state.shape[0] if state is not None else images[self.cameras[0]].shape[0]
            for c in self.cameras:
                if images[c].dim() != 4 or tuple(images[c].shape[1:]) != (3, side, side):
                    raise ValueError(
                        f"camera {c!r} image must have shape [B, 3, {side}, {side}], "
                        f"got {tuple(images[c].shape)}"
                    )
                if images[c].shape[0] != b:
                    raise ValueError(f"camera {c!r} has batch size {images[c].shape[0]}, expected {b}")
            stacked = torch.stack([to_unit_float(images[c]) for c in self.cameras], dim=1)
            tok = self.image_encoder(stacked)
            tokens.append(tok)
            masks.append(torch.ones(tok.shape[:2], dtype=torch.bool, device=tok.device))
        return torch.cat(tokens, dim=1), torch.cat(masks, dim=1)


# -- DINO-style ViT (the architecture; loading and freezing a checkpoint: cogwam_rl.teacher) -----------
def flatten_images(images: Tensor) -> tuple[Tensor, tuple[int, ...]]:
    """``[..., 3, H, W]`` uint8/float -> (``[N, 3, H, W]`` float in [0, 1], the leading shape)."""
    if images.dim() < 4 or images.shape[-3] != 3:
        raise ValueError(f"images must have shape [..., 3, H, W], got {tuple(images.shape)}")
    return to_unit_float(images).reshape(-1, *images.shape[-3:]), tuple(images.shape[:-3])


class _Attention(nn.Module):
    def __init__(self, dim: int, heads: int):
        super().__init__()
        self.heads, self.qkv, self.proj = heads, nn.Linear(dim, 3 * dim), nn.Linear(dim, dim)

    def forward(self, x: Tensor) -> Tensor:
        b, n, d = x.shape
        q, k, v = self.qkv(x).view(b, n, 3, self.heads, d // self.heads).permute(2, 0, 3, 1, 4)
        return self.proj(F.scaled_dot_product_attention(q, k, v).transpose(1, 2).reshape(b, n, d))


class _LayerScale(nn.Module):
    def __init__(self, dim: int):
        super().__init__()
        self.gamma = nn.Parameter(torch.ones(dim))  # 1.0 keeps a fresh model non-trivial; checkpoints set it

    def forward(self, x: Tensor) -> Tensor:
        return x * self.gamma


class _Block(nn.Module):
    def __init__(self, dim: int, heads: int, mlp_hidden: int, layerscale: bool):
        super().__init__()
        self.norm1, self.attn = nn.LayerNorm(dim, eps=1e-6), _Attention(dim, heads)
        self.norm2 = nn.LayerNorm(dim, eps=1e-6)
        fc1, fc2 = nn.Linear(dim, mlp_hidden), nn.Linear(mlp_hidden, dim)
        self.mlp = nn.Sequential(OrderedDict(fc1=fc1, act=nn.GELU(), fc2=fc2))  # DINOv2's mlp.fc1/fc2
        self.ls1 = _LayerScale(dim) if layerscale else nn.Identity()
        self.ls2 = _LayerScale(dim) if layerscale else nn.Identity()

    def forward(self, x: Tensor) -> Tensor:
        x = x + self.ls1(self.attn(self.norm1(x)))
        return x + self.ls2(self.mlp(self.norm2(x)))


class DinoStyleViT(_Encoder):
    """A minimal ViT whose state-dict names follow DINOv2's, so DINOv2/v3-style checkpoints load as they
    are (:func:`cogwam_rl.teacher.load_dino_checkpoint` infers the arguments and freezes it).

    Pre-norm blocks (LayerNorm eps 1e-6, GELU MLP, optional LayerScale ``ls1/ls2``), a cls token, optional
    ``register_tokens`` (DINOv2 "reg" models) and a learned ``pos_embed`` over cls + ``num_patches``
    positions, resized bicubically when the input grid differs (a 224-pixel checkpoint on 64-pixel
    frames). Images are ImageNet-normalised inside, as DINO expects.

    Args:
        embed_dim / depth / num_heads / patch_size: ViT shape.
        num_patches: patch positions in ``pos_embed`` (a square grid).
        mlp_hidden: MLP width (default ``4 * embed_dim``).
        layerscale / num_register_tokens: DINOv2 variants.
    """

    def __init__(
        self,
        embed_dim: int,
        depth: int,
        num_heads: int,
        patch_size: int,
        num_patches: int,
        mlp_hidden: int | None = None,
        layerscale: bool = True,
        num_register_tokens: int = 0,
    ):
        super().__init__()
        if num_heads < 1 or embed_dim % num_heads or math.isqrt(num_patches) ** 2 != num_patches:
            raise ValueError(
                f"need embed_dim % num_heads == 0, a square grid: {embed_dim=}, {num_heads=}, {num_patches=}"
            )
        self.embed_dim, self.patch_size, self.n_reg = embed_dim, patch_size, num_register_tokens
        self.patch_embed = nn.Module()
        self.patch_embed.proj = nn.Conv2d(3, embed_dim, patch_size, stride=patch_size)
        self.cls_token = nn.Parameter(torch.randn(1, 1, embed_dim) * 0.02)
        self.pos_embed = nn.Parameter(torch.randn(1, 1 + num_patches, embed_dim) * 0.02)
        if num_register_tokens:
            self.register_tokens = nn.Parameter(torch.randn(1, num_register_tokens, embed_dim) * 0.02)
        hidden = mlp_hidden or 4 * embed_dim
        self.blocks = nn.ModuleList(_Block(embed_dim, num_heads, hidden, layerscale) for _ in range(depth))
        self.norm = nn.LayerNorm(embed_dim, eps=1e-6)
        self.register_buffer("pixel_mean", torch.tensor(IMAGENET_MEAN).view(3, 1, 1), persistent=False)
        self.register_buffer("pixel_std", torch.tensor(IMAGENET_STD).view(3, 1, 1), persistent=False)

    def _pos(self, h: int, w: int) -> Tensor:
        cls_pos, patch_pos = self.pos_embed[:, :1], self.pos_embed[:, 1:]
        g = math.isqrt(patch_pos.shape[1])
        if (h, w) != (g, g):
            grid = patch_pos.reshape(1, g, g, -1).permute(0, 3, 1, 2)
            grid = F.interpolate(grid, size=(h, w), mode="bicubic", align_corners=False)
            patch_pos = grid.permute(0, 2, 3, 1).reshape(1, h * w, -1)
        return torch.cat([cls_pos, patch_pos], dim=1)

    def forward(self, images: Tensor) -> Tensor:
        """Args: images ``[..., 3, H, W]`` uint8 or float in [0, 1], H and W multiples of the patch.
        Returns: patch tokens ``[..., P, embed_dim]``, P = (H/patch) * (W/patch), row-major."""
        x, lead = flatten_images(images)
        if x.shape[-1] % self.patch_size or x.shape[-2] % self.patch_size:
            raise ValueError(f"image side {tuple(x.shape[-2:])} is not a multiple of patch {self.patch_size}")
        x = self.patch_embed.proj((x - self.pixel_mean) / self.pixel_std)
        h, w = x.shape[-2:]
        x = torch.cat([self.cls_token.expand(x.shape[0], -1, -1), x.flatten(2).transpose(1, 2)], dim=1)
        x = x + self._pos(h, w)
        if self.n_reg:
            x = torch.cat([x[:, :1], self.register_tokens.expand(x.shape[0], -1, -1), x[:, 1:]], dim=1)
        for block in self.blocks:
            x = block(x)
        x = self.norm(x)[:, 1 + self.n_reg :]
        return x.reshape(*lead, *x.shape[1:])
