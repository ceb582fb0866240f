"""Tests of the observation encoders (cogwam_rl.encoders): shapes, masks, validation, gradients."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from cogwam_rl.encoders import ImageEncoder, StateEncoder, VisualEncoder, split_state, to_unit_float
from cogwam_rl.model_config import ModelConfig
from cogwam_rl.spec import StateLayoutSpec

LAYOUT = StateLayoutSpec()
CFG = ModelConfig(d_model=32, image_patch=8)
SIZE = 32  # image side: 4 x 4 = 16 patch tokens per camera
P = (SIZE // CFG.image_patch) ** 2


def make_state(used: list[int]) -> torch.Tensor:
    """``[B, state_dim]`` random state; row b uses the first ``used[b]`` slots (one-hot type, mask 1)."""
    b, lay = len(used), LAYOUT
    state = torch.randn(b, lay.state_dim)
    slots = state[:, lay.n_arms * lay.proprio_per_arm :].view(b, lay.n_slots, lay.slot_dim)
    slots[..., : lay.n_types] = 0.0
    slots[..., -1] = 0.0
    for i, n in enumerate(used):
        slots[i, :n, -1] = 1.0
        slots[i, torch.arange(n), torch.arange(n) % lay.n_types] = 1.0
    return state


def test_layout_numbers():
    assert LAYOUT.n_entities == 14 and LAYOUT.state_dim == 304


def test_state_encoder_shapes_and_mask():
    enc = StateEncoder(CFG, LAYOUT)
    state = make_state([0, 3, 12])
    tokens, mask = enc(state)
    assert tokens.shape == (3, 14, CFG.d_model) and mask.shape == (3, 14) and mask.dtype == torch.bool
    assert mask[:, :2].all()  # arm tokens are always valid
    assert mask[:, 2:].sum(1).tolist() == [0, 3, 12]  # unused slots are masked out
    assert mask[1, 2:5].all() and not mask[1, 5:].any()
    assert (tokens[~mask] == 0).all() and (tokens[mask].abs().sum(-1) > 0).all()
    assert enc.num_parameters() == sum(p.numel() for p in enc.parameters()) > 0


def test_split_state_matches_layout():
    state = make_state([2])
    arms, slots, mask = split_state(state, LAYOUT)
    assert arms.shape == (1, 2, 14) and slots.shape == (1, 12, 23)
    assert torch.equal(arms[0, 1], state[0, 14:28]) and torch.equal(slots[0, 0], state[0, 28:51])
    assert mask[0].tolist() == [True] * 4 + [False] * 10


def test_slot_tokens_follow_their_objects():
    # No per-slot-index embedding: swapping two used slots swaps their tokens.
    enc = StateEncoder(CFG, LAYOUT)
    state = make_state([3])
    swapped = state.clone()
    base = LAYOUT.n_arms * LAYOUT.proprio_per_arm
    a, b = slice(base, base + LAYOUT.slot_dim), slice(base + LAYOUT.slot_dim, base + 2 * LAYOUT.slot_dim)
    swapped[:, a], swapped[:, b] = state[:, b], state[:, a]
    t0, _ = enc(state)
    t1, _ = enc(swapped)
    torch.testing.assert_close(t1[:, [3, 2, 4]], t0[:, 2:5])
    assert not torch.allclose(t0[:, 0], t0[:, 1])  # the arm embedding tells the arms apart


def test_state_normalization():
    enc = StateEncoder(CFG, LAYOUT)
    state = make_state([2, 5])
    before, mask = enc(state)
    mean, std = state.mean(0), state.std(0)
    enc.set_normalization(mean, std)
    after, mask2 = enc(state)
    assert torch.equal(mask, mask2)  # the mask is read from the raw state, not the normalised one
    assert not torch.allclose(before, after)
    torch.testing.assert_close(enc.state_std, std.clamp_min(0.02))  # STD_FLOOR
    far = state.clone()
    far[:, 0] = mean[0] + 1e6  # a wild input is clipped to Z_CLIP standard deviations, not passed on
    far_out, _ = enc(far)
    clipped = state.clone()
    clipped[:, 0] = mean[0] + 10.0 * enc.state_std[0]
    torch.testing.assert_close(far_out, enc(clipped)[0])
    with pytest.raises(ValueError, match="mean"):
        enc.set_normalization(mean[:-1], std)


def test_wrong_state_dim_is_named():
    enc = VisualEncoder(CFG, LAYOUT)
    with pytest.raises(ValueError, match="state_dim=304"):
        enc(torch.zeros(2, 303), None)
    with pytest.raises(ValueError, match="state_dim"):
        StateEncoder(CFG, LAYOUT)(torch.zeros(304))


def test_image_encoder_shapes_and_embeddings():
    enc = ImageEncoder(CFG, SIZE, n_cameras=2)
    img = torch.randint(0, 256, (2, 1, 3, SIZE, SIZE), dtype=torch.uint8).expand(2, 2, 3, SIZE, SIZE)
    tokens = enc(img)
    assert tokens.shape == (2, 2 * P, CFG.d_model) and enc.tokens_per_camera == P
    # Same picture in both cameras: the camera embedding still tells the views apart.
    assert not torch.allclose(tokens[:, :P], tokens[:, P:])
    with pytest.raises(ValueError, match="shape"):
        enc(torch.zeros(2, 3, 3, SIZE, SIZE))
    with pytest.raises(ValueError, match="multiple"):
        ImageEncoder(CFG, 30, 1)


def test_uint8_and_float_images_give_the_same_tokens():
    enc = ImageEncoder(CFG, SIZE, n_cameras=1)
    img = torch.randint(0, 256, (3, 1, 3, SIZE, SIZE), dtype=torch.uint8)
    torch.testing.assert_close(enc(img), enc(img.float() / 255.0))
    assert not torch.allclose(enc(img), enc(img.float()))  # float input is NOT rescaled again
    assert to_unit_float(img).max() <= 1.0


def _images(b: int, cams=("front", "wrist")) -> dict[str, torch.Tensor]:
    return {c: torch.randint(0, 256, (b, 3, SIZE, SIZE), dtype=torch.uint8) for c in cams}


def test_visual_encoder_combines_both():
    enc = VisualEncoder(CFG, LAYOUT, cameras=("front", "wrist"), image_size=SIZE)
    state, images = make_state([1, 4]), _images(2)
    tokens, mask = enc(state, {**images, "extra": torch.zeros(2, 3, 8, 8)})  # extra views are ignored
    nz = 14 + 2 * P
    assert tokens.shape == (2, nz, CFG.d_model) and mask.shape == (2, nz) and enc.num_tokens() == nz
    assert mask[:, 14:].all() and mask[:, :14].sum(1).tolist() == [3, 6]
    state_tok, state_mask = enc(state, None)
    torch.testing.assert_close(state_tok, tokens[:, :14])
    assert torch.equal(state_mask, mask[:, :14])
    img_tok, img_mask = enc(None, images)
    assert img_tok.shape == (2, 2 * P, CFG.d_model) and img_mask.all()
    assert enc.num_tokens(state=False) == 2 * P and enc.num_tokens(images=False) == 14


def test_visual_encoder_errors_name_the_problem():
    enc = VisualEncoder(CFG, LAYOUT, cameras=("front", "wrist"), image_size=SIZE)
    state = make_state([1, 1])
    with pytest.raises(ValueError, match="both are None"):
        enc(None, None)
    with pytest.raises(ValueError, match="wrist"):
        enc(state, _images(2, cams=("front",)))
    bad = _images(2)
    bad["front"] = torch.zeros(2, 3, SIZE, SIZE + 8)
    with pytest.raises(ValueError, match="'front'"):
        enc(state, bad)
    with pytest.raises(ValueError, match="batch size"):
        enc(make_state([1]), _images(2))
    with pytest.raises(ValueError, match="no cameras"):
        VisualEncoder(CFG, LAYOUT)(state, _images(2))


def test_gradients_reach_every_encoder_parameter():
    enc = VisualEncoder(CFG, LAYOUT, cameras=("front",), image_size=SIZE)
    tokens, mask = enc(make_state([12, 5]), _images(2, cams=("front",)))
    weights = torch.randn_like(tokens)
    (tokens * weights * mask.unsqueeze(-1)).sum().backward()
    names = {n for n, _ in enc.named_parameters()}
    assert {"state_encoder.type_embed", "image_encoder.camera_embed", "image_encoder.row_embed"} <= names
    for name, p in enc.named_parameters():
        assert p.grad is not None and p.grad.abs().sum() > 0, name
    assert enc.num_parameters() == enc.state_encoder.num_parameters() + enc.image_encoder.num_parameters()


# -- relative slot features (ModelConfig.relative_slots) --------------------------------------------
def test_relative_slot_features_on_a_real_state_match_the_envs_layout_and_the_sim():
    from cogwam_rl.encoders import REL_COARSE, REL_FINE, relative_slot_features
    from cogwam_rl.envs import make
    from cogwam_rl.envs.layout import split_state as env_split

    env = make("stack", variant="std")
    obs, _ = env.reset(seed=3)
    task = env.unwrapped.task
    state = torch.as_tensor(obs["state"])[None]
    feats = relative_slot_features(state, LAYOUT)[0].view(LAYOUT.n_slots, LAYOUT.n_arms, 6)
    parts = env_split(obs["state"])
    ee, pos, vis = parts["ee_pos"], parts["slot_pos"], parts["slot_visible"]
    for k in range(LAYOUT.n_slots):
        for a in range(LAYOUT.n_arms):
            d = torch.as_tensor(pos[k] - ee[a]) * float(vis[k])
            want = torch.cat([(d / REL_COARSE).clamp(-10, 10), torch.tanh(d / REL_FINE) * float(vis[k])])
            torch.testing.assert_close(feats[k, a], want.float(), atol=1e-6, rtol=0)
    # against the sim: the named arm's pinch site to its block (the first pick of the episode)
    arm = task.arm_of["mid"]
    a = ["left", "right"].index(arm)
    d_sim = task.pos("mid") - env.unwrapped.data.site_xpos[env.unwrapped.arms[arm].site_id]
    k = int(np.argmin(np.linalg.norm(pos - task.pos("mid"), axis=-1)))
    np.testing.assert_allclose(feats[k, a, :3].numpy() * REL_COARSE, d_sim, atol=1e-5)
    assert float(np.abs(d_sim).max()) > 0.05  # far from the block at reset: the coarse scale is not trivial
    assert (feats[vis < 0.5] == 0).all() and (vis < 0.5).any()  # unused slots carry no feature
    env.close()


def test_relative_slots_let_a_slot_token_see_the_arms_and_keep_slots_a_set():
    cfg = ModelConfig(d_model=32, image_patch=8, relative_slots=True)
    enc, plain = StateEncoder(cfg, LAYOUT), StateEncoder(CFG, LAYOUT)
    assert enc.slot_mlp[0].in_features == LAYOUT.slot_dim + 12 and plain.slot_mlp[0].in_features == 23
    state = make_state([3])
    base = LAYOUT.n_arms * LAYOUT.proprio_per_arm
    state[:, base + LAYOUT.slot_dim - 2 :: LAYOUT.slot_dim] = 1.0  # visible
    moved = state.clone()
    moved[:, 7:10] += 0.05  # the left end-effector only
    t0, _ = enc(state)
    t1, _ = enc(moved)
    assert not torch.allclose(t0[:, 2:5], t1[:, 2:5])  # the slot tokens changed with the arm
    p0, _ = plain(state)
    p1, _ = plain(moved)
    torch.testing.assert_close(p0[:, 2:5], p1[:, 2:5])  # without the option they cannot
    swapped = state.clone()
    a, b = slice(base, base + LAYOUT.slot_dim), slice(base + LAYOUT.slot_dim, base + 2 * LAYOUT.slot_dim)
    swapped[:, a], swapped[:, b] = state[:, b], state[:, a]
    torch.testing.assert_close(enc(swapped)[0][:, [3, 2, 4]], t0[:, 2:5])


def test_relative_input_off_keeps_the_parameters_and_hides_the_arms_from_the_slot_tokens():
    cfg = ModelConfig(d_model=32, image_patch=8, relative_slots=True)
    torch.manual_seed(0)
    enc = StateEncoder(cfg, LAYOUT)
    torch.manual_seed(0)
    blind = StateEncoder(cfg, LAYOUT, relative_input=False)
    assert enc.state_dict().keys() == blind.state_dict().keys()
    for k, v in enc.state_dict().items():  # the same parameters, drawn alike (shapes checked too)
        torch.testing.assert_close(blind.state_dict()[k], v)
    state = make_state([3])
    base = LAYOUT.n_arms * LAYOUT.proprio_per_arm
    state[:, base + LAYOUT.slot_dim - 2 :: LAYOUT.slot_dim] = 1.0  # visible
    moved = state.clone()
    moved[:, 7:10] += 0.05  # the left end-effector only
    b0, b1 = blind(state)[0], blind(moved)[0]
    torch.testing.assert_close(b0[:, 2:5], b1[:, 2:5])  # the slot tokens no longer see the arm
    assert not torch.allclose(b0[:, :2], b1[:, :2])  # the arm token still does
    assert not torch.allclose(enc(state)[0][:, 2:5], b0[:, 2:5])  # zeros, not the features, were read
