"""Tests of the frozen teachers (cogwam_rl.teacher): freezing, determinism, pretraining, checkpoints."""

from __future__ import annotations

import copy
import json
import pickle

import pytest
import safetensors.torch
import torch
from torch import nn

from cogwam_rl.encoders import DinoStyleViT
from cogwam_rl.spec import StateLayoutSpec
from cogwam_rl.teacher import (
    CheckpointError,
    PixelTeacher,
    RandomTeacher,
    StateTeacher,
    fixed_orthonormal,
    freeze,
    is_frozen,
    load_dino_checkpoint,
    load_teacher,
    pretrain_pixel_teacher,
    save_teacher,
)

LAYOUT = StateLayoutSpec()
SIZE = 32


def rendered_frames(n: int = 64, size: int = SIZE, seed: int = 0) -> torch.Tensor:
    """``[n, 3, size, size]`` uint8: two random coloured rectangles on a random plain background."""
    g = torch.Generator().manual_seed(seed)
    frames = torch.empty(n, 3, size, size, dtype=torch.uint8)
    for i in range(n):
        frames[i] = torch.randint(0, 256, (3, 1, 1), generator=g, dtype=torch.uint8)
        for _ in range(2):
            x0, y0 = torch.randint(0, size - 8, (2,), generator=g).tolist()
            w, h = torch.randint(4, 14, (2,), generator=g).tolist()
            frames[i, :, y0 : y0 + h, x0 : x0 + w] = torch.randint(
                0, 256, (3, 1, 1), generator=g, dtype=torch.uint8
            )
    return frames


def make_state(b: int = 3, used: int = 4) -> torch.Tensor:
    state = torch.randn(b, LAYOUT.state_dim)
    slots = state[:, LAYOUT.n_arms * LAYOUT.proprio_per_arm :].view(b, LAYOUT.n_slots, LAYOUT.slot_dim)
    slots[..., -1] = 0.0
    slots[:, :used, -1] = 1.0
    return state


def tiny_vit(**kw) -> DinoStyleViT:
    args = {"embed_dim": 32, "depth": 2, "num_heads": 1, "patch_size": 8, "num_patches": (SIZE // 8) ** 2}
    return DinoStyleViT(**{**args, **kw})


def save_vit(vit: nn.Module, path, heads: int | None = None):
    safetensors.torch.save_file({k: v.contiguous() for k, v in vit.state_dict().items()}, str(path))
    if heads is not None:
        (path.parent / "config.json").write_text(json.dumps({"num_heads": heads}))
    return path


# -- freezing ------------------------------------------------------------------------------------------
def _dino(tmp_path):
    return load_dino_checkpoint(save_vit(tiny_vit(), tmp_path / "vit.safetensors"))


TEACHERS = {
    "state": (lambda tmp: StateTeacher(LAYOUT, 16), lambda: make_state()),
    "random": (lambda tmp: RandomTeacher(SIZE, 16), lambda: torch.rand(2, 3, SIZE, SIZE, requires_grad=True)),
    "pixel": (
        lambda tmp: pretrain_pixel_teacher(rendered_frames(8), steps=2, batch_size=4, hidden=8)[0],
        lambda: rendered_frames(2),
    ),
    "dino": (_dino, lambda: torch.rand(2, 3, SIZE, SIZE, requires_grad=True)),
    "dino_proj": (
        lambda tmp: load_dino_checkpoint(save_vit(tiny_vit(), tmp / "v.safetensors"), teacher_dim=16),
        lambda: rendered_frames(2),
    ),
}


@pytest.mark.parametrize("name", list(TEACHERS))
def test_teachers_are_frozen(name, tmp_path):
    make, make_input = TEACHERS[name]
    teacher = make(tmp_path)
    assert is_frozen(teacher) and not teacher.training
    assert not any(p.requires_grad for p in teacher.parameters())
    teacher.train()
    parent = nn.Sequential(teacher, nn.Linear(1, 1))
    parent.train()
    assert parent[1].training and not any(m.training for m in teacher.modules())
    x = make_input()
    out = teacher(x)
    assert not out.requires_grad  # the forward ran under no_grad
    head = nn.Linear(out.shape[-1], 1)
    head(out).sum().backward()
    assert head.weight.grad is not None
    assert all(p.grad is None for p in teacher.parameters())
    if x.requires_grad:
        assert x.grad is None
    twin = copy.deepcopy(teacher)  # the instance patches are rebound to the copy, not the original
    assert is_frozen(twin) and twin.forward.__self__ is twin and torch.equal(twin(x), out)


def test_freeze_any_module_and_is_frozen():
    m = nn.Sequential(nn.Linear(4, 4), nn.Dropout(0.5))
    assert not is_frozen(m)
    assert freeze(m) is m and is_frozen(m)
    m.train()
    x = torch.randn(8, 4)
    assert torch.equal(m(x), m(x))  # dropout stays off
    m[0].weight.requires_grad_(True)
    assert not is_frozen(m)
    assert not is_frozen(PixelTeacher(SIZE, 8))  # a fresh PixelTeacher is trainable


# -- state teacher -------------------------------------------------------------------------------------
def test_state_teacher_shape_mask_and_determinism():
    state = make_state(used=4)
    torch.manual_seed(1)
    a = StateTeacher(LAYOUT, 16, seed=3)
    torch.manual_seed(2)  # the global RNG does not matter, only the seed
    b = StateTeacher(LAYOUT, 16, seed=3)
    out = a(state)
    assert out.shape == (3, 14, 16)
    assert torch.equal(out, b(state)) and torch.equal(a.slot_proj, b.slot_proj)
    assert not torch.allclose(out, StateTeacher(LAYOUT, 16, seed=4)(state))
    assert (out[:, 2 + 4 :] == 0).all() and (out[:, : 2 + 4].abs().sum(-1) > 0).all()
    assert list(dict(a.named_parameters())) == [] and {"arm_proj", "slot_proj"} <= set(a.state_dict())
    # A fixed LINEAR projection: the target of an entity is its vector times the fixed matrix.
    torch.testing.assert_close(out[:, 2], state[:, 28:51] @ a.slot_proj)


def test_fixed_orthonormal():
    g = torch.Generator().manual_seed(0)
    tall, wide = fixed_orthonormal(23, 16, g), fixed_orthonormal(14, 16, g)
    assert tall.shape == (23, 16) and wide.shape == (14, 16)
    torch.testing.assert_close(tall.T @ tall, torch.eye(16), atol=1e-5, rtol=0)
    torch.testing.assert_close(wide @ wide.T, torch.eye(14), atol=1e-5, rtol=0)


# -- pixel teacher -------------------------------------------------------------------------------------
def test_pretrain_pixel_teacher_learns_and_round_trips(tmp_path):
    frames = rendered_frames(64)
    rng = torch.get_rng_state()
    teacher, hist = pretrain_pixel_teacher(
        frames, teacher_dim=16, patch=8, steps=60, batch_size=16, hidden=16
    )
    assert torch.equal(torch.get_rng_state(), rng)  # seeded locally, the global RNG is untouched
    assert len(hist["loss"]) == 60 and hist["first_loss"] == hist["loss"][0]
    assert hist["last_loss"] < 0.7 * hist["first_loss"]
    assert hist["eval_loss_after"] < 0.7 * hist["eval_loss_before"]
    assert isinstance(teacher, PixelTeacher) and is_frozen(teacher)
    tokens = teacher(frames[:4])
    assert tokens.shape == (4, (SIZE // 8) ** 2, 16)
    assert teacher(frames[:4].view(2, 2, 3, SIZE, SIZE)).shape == (2, 2, 16, 16)  # leading dims kept

    path = save_teacher(teacher, tmp_path / "t" / "pixel.safetensors")
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta["args"] == {"image_size": SIZE, "teacher_dim": 16, "patch": 8, "hidden": 16}
    loaded = load_teacher(path)
    assert is_frozen(loaded) and torch.equal(loaded(frames), teacher(frames))
    assert not list(tmp_path.glob("t/*.tmp"))  # atomic writes leave no temporary files

    data = bytearray(path.read_bytes())
    data[-1] ^= 1
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="sha256"):
        load_teacher(path)
    with pytest.raises(ValueError, match="safetensors"):
        save_teacher(teacher, tmp_path / "pixel.json")


def test_pretrain_is_seeded_and_validates():
    frames = rendered_frames(8)
    kw = {"steps": 3, "batch_size": 4, "hidden": 8}
    a, ha = pretrain_pixel_teacher(frames, seed=5, **kw)
    b, hb = pretrain_pixel_teacher(frames, seed=5, **kw)
    assert ha["loss"] == hb["loss"] and torch.equal(a(frames), b(frames))
    with pytest.raises(ValueError, match="uint8"):
        pretrain_pixel_teacher(frames.float(), **kw)
    with pytest.raises(ValueError, match="power of 2"):
        pretrain_pixel_teacher(frames, patch=6, **kw)
    with pytest.raises(ValueError, match="multiple of patch"):
        a(torch.rand(1, 3, SIZE, SIZE + 4))


def test_random_teacher_is_seeded():
    x = rendered_frames(2)
    assert torch.equal(RandomTeacher(SIZE, 8, seed=1)(x), RandomTeacher(SIZE, 8, seed=1)(x))
    assert not torch.equal(RandomTeacher(SIZE, 8, seed=1)(x), RandomTeacher(SIZE, 8, seed=2)(x))


# -- DINO-style checkpoints ----------------------------------------------------------------------------
def test_dino_checkpoint_round_trip(tmp_path):
    vit = tiny_vit()
    x = torch.rand(2, 3, SIZE, SIZE)
    loaded = load_dino_checkpoint(save_vit(vit, tmp_path / "vit.safetensors"))
    assert isinstance(loaded, DinoStyleViT) and is_frozen(loaded)
    assert loaded.config["depth"] == 2 and loaded.config["patch_size"] == 8 and loaded.config["layerscale"]
    with torch.no_grad():
        expected = vit(x)
    assert expected.shape == (2, 16, 32)
    torch.testing.assert_close(loaded(x), expected, rtol=0, atol=1e-6)
    assert loaded(torch.rand(1, 3, 48, 48)).shape == (1, 36, 32)  # pos_embed resized to a 6 x 6 grid
    proj = load_dino_checkpoint(tmp_path / "vit.safetensors", teacher_dim=16)
    assert proj(x).shape == (2, 16, 16) and is_frozen(proj) and is_frozen(proj[0])
    torch.testing.assert_close(proj(x), expected @ proj[1].weight)


def test_dino_heads_from_config_and_pth_variants(tmp_path):
    vit = tiny_vit(num_heads=4, layerscale=False, num_register_tokens=2)
    x = torch.rand(2, 3, SIZE, SIZE)
    with torch.no_grad():
        expected = vit(x)
    (tmp_path / "a").mkdir()
    no_config = load_dino_checkpoint(save_vit(vit, tmp_path / "a" / "vit.safetensors"))
    assert not torch.allclose(no_config(x), expected)  # default 32 // 64 -> 1 head: a different model
    (tmp_path / "b").mkdir()
    with_config = load_dino_checkpoint(save_vit(vit, tmp_path / "b" / "vit.safetensors", heads=4))
    torch.testing.assert_close(with_config(x), expected, rtol=0, atol=1e-6)
    # A training-style .pth: nested under "teacher", "backbone." prefix, plus training-only keys.
    sd = {f"backbone.{k}": v for k, v in vit.state_dict().items()}
    sd["backbone.mask_token"] = torch.zeros(1, 32)
    torch.save({"teacher": sd, "iteration": torch.tensor(7)}, tmp_path / "b" / "ckpt.pth")
    torch.testing.assert_close(
        load_dino_checkpoint(tmp_path / "b" / "ckpt.pth")(x), expected, rtol=0, atol=1e-6
    )


class _NotWeights:
    pass


def test_dino_loader_errors(tmp_path):
    sd = dict(tiny_vit().state_dict())
    with pytest.raises(FileNotFoundError, match="nope"):
        load_dino_checkpoint(tmp_path / "nope.safetensors")
    del sd["blocks.0.attn.qkv.weight"]
    safetensors.torch.save_file(sd, str(tmp_path / "broken.safetensors"))
    with pytest.raises(CheckpointError, match=r"blocks\.0\.attn\.qkv\.weight"):
        load_dino_checkpoint(tmp_path / "broken.safetensors")
    safetensors.torch.save_file({"blocks.0.norm1.weight": torch.ones(4)}, str(tmp_path / "other.safetensors"))
    with pytest.raises(CheckpointError, match="patch_embed.proj.weight"):
        load_dino_checkpoint(tmp_path / "other.safetensors")
    extra = {**tiny_vit().state_dict(), "blocks.1.mlp.w12.weight": torch.ones(2)}
    safetensors.torch.save_file(extra, str(tmp_path / "extra.safetensors"))
    with pytest.raises(CheckpointError, match="w12"):
        load_dino_checkpoint(tmp_path / "extra.safetensors")
    # Never unpickle: a .pth holding an arbitrary object is refused by weights_only loading.
    torch.save({"obj": _NotWeights()}, tmp_path / "evil.pth")
    with pytest.raises(pickle.UnpicklingError):
        load_dino_checkpoint(tmp_path / "evil.pth")
