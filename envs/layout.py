"""The state-observation layout shared by every task, so that one policy can train on all of them.

The flat ``"state"`` vector is ``[proprio | slots]``:

======================  ======  ==========================================================
part                    size    content
======================  ======  ==========================================================
per arm (left, right)   14      6 joint positions (rad), gripper opening (m, 0..0.08),
                                end-effector position (m, world), end-effector quaternion
                                (w, x, y, z, world)
object slot k (K=12)    23      type one-hot (8), color one-hot (6), position (3),
                                quaternion (4), visibility (1), slot mask (1)
======================  ======  ==========================================================

Unused slots are all zeros (mask 0). A slot whose object is hidden (a dark panel lamp, an item inside
an opaque box) keeps its mask 1 but reports zeros everywhere else, visibility 0: state observations keep
the aliasing that memory tasks are built on (paper Sec. 3.1, "history-dependent aliasing").
"""

from __future__ import annotations

import numpy as np

from cogwam_rl import keys

COLORS: tuple[str, ...] = ("red", "green", "blue", "yellow", "purple", "orange")
RGBA: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.12, 0.10, 1.0),
    "green": (0.15, 0.70, 0.20, 1.0),
    "blue": (0.12, 0.30, 0.90, 1.0),
    "yellow": (0.95, 0.85, 0.10, 1.0),
    "purple": (0.55, 0.20, 0.75, 1.0),
    "orange": (0.98, 0.50, 0.05, 1.0),
}
DARK_RGBA = (0.08, 0.08, 0.08, 1.0)
OBJECT_TYPES: tuple[str, ...] = ("block", "button", "lamp", "pad", "box", "item", "drawer", "handle")

ARMS: tuple[str, ...] = ("left", "right")
HOME = {"left": (-0.25, 0.0, 0.25), "right": (0.25, 0.0, 0.25)}
"""Each arm's rest pose (hand position, m): where episodes start and idle arms wait."""
ARM_DOF = 6
PROPRIO_PER_ARM = ARM_DOF + 1 + 3 + 4
PROPRIO_DIM = PROPRIO_PER_ARM * len(ARMS)

NUM_SLOTS = 12
SLOT_DIM = len(OBJECT_TYPES) + len(COLORS) + 3 + 4 + 1 + 1
STATE_DIM = PROPRIO_DIM + NUM_SLOTS * SLOT_DIM

# Offsets inside one slot.
_TYPE0 = 0
_COLOR0 = _TYPE0 + len(OBJECT_TYPES)
_POS0 = _COLOR0 + len(COLORS)
_QUAT0 = _POS0 + 3
_VIS = _QUAT0 + 4
_MASK = _VIS + 1

MAX_STAGES = keys.MAX_STAGES
"""Upper bound on the stage count of any task in the suite (padding length of stage tensors)."""


def state_layout_spec():
    """This layout as the core's :class:`~cogwam_rl.spec.StateLayoutSpec` (what policies are built on)."""
    from cogwam_rl.spec import StateLayoutSpec

    return StateLayoutSpec(
        n_arms=len(ARMS),
        proprio_per_arm=PROPRIO_PER_ARM,
        n_slots=NUM_SLOTS,
        slot_dim=SLOT_DIM,
        n_types=len(OBJECT_TYPES),
        n_colors=len(COLORS),
    )


def slot_vector(
    out: np.ndarray, obj_type: str, color: str | None, pos: np.ndarray, quat: np.ndarray, visible: bool
) -> None:
    """Writes one object slot into ``out`` (a ``[SLOT_DIM]`` view), zeros when the object is hidden."""
    out[:] = 0.0
    out[_MASK] = 1.0
    if not visible:
        return
    out[_TYPE0 + OBJECT_TYPES.index(obj_type)] = 1.0
    if color is not None:
        out[_COLOR0 + COLORS.index(color)] = 1.0
    out[_POS0 : _POS0 + 3] = pos
    out[_QUAT0 : _QUAT0 + 4] = quat
    out[_VIS] = 1.0


def split_state(state: np.ndarray) -> dict[str, np.ndarray]:
    """Views of a ``[..., STATE_DIM]`` state vector by part (for analysis and tests)."""
    state = np.asarray(state)
    proprio = state[..., :PROPRIO_DIM].reshape(*state.shape[:-1], len(ARMS), PROPRIO_PER_ARM)
    slots = state[..., PROPRIO_DIM:].reshape(*state.shape[:-1], NUM_SLOTS, SLOT_DIM)
    return {
        "joint_pos": proprio[..., :ARM_DOF],
        "gripper": proprio[..., ARM_DOF],
        "ee_pos": proprio[..., ARM_DOF + 1 : ARM_DOF + 4],
        "ee_quat": proprio[..., ARM_DOF + 4 :],
        "slot_type": slots[..., _TYPE0:_COLOR0],
        "slot_color": slots[..., _COLOR0:_POS0],
        "slot_pos": slots[..., _POS0:_QUAT0],
        "slot_quat": slots[..., _QUAT0:_VIS],
        "slot_visible": slots[..., _VIS],
        "slot_mask": slots[..., _MASK],
    }
