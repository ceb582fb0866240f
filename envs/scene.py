"""Procedural dual-arm scene: two 6-DoF arms with parallel grippers facing each other across a table.

Built from primitive geoms with dm_control's ``mjcf`` (no downloaded assets). The layout follows bimanual
rigs such as ALOHA or the AgileX PIPER pair of the paper's real robot: the left arm stands at
``x = -0.5`` facing ``+x``, the right arm at ``x = +0.5`` facing ``-x``, the table top is the plane
``z = 0``. A head camera looks over the table from ``-y``; each arm carries a wrist camera.

Each arm has the joint layout yaw, pitch, pitch, roll, pitch, roll (like PIPER) and a gripper whose two
fingers slide on prismatic joints; grasping works through contact and friction only. Joints carry
armature and damping, and arm links are gravity-compensated, so kp-driven position servos stay stable
(NOTES s.3: without armature the scene diverges within 10 ms). Rendering settings follow NOTES s.3:
no shadows, no multisampling, an offscreen buffer sized to the images.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dm_control import mjcf

from .layout import ARM_DOF, ARMS, RGBA

TABLE_HALF = (0.75, 0.5, 0.02)
ARM_BASE_X = 0.5
LINK_LENGTHS = (0.3, 0.28)  # upper arm, forearm
FINGER_RANGE = 0.04  # per finger; the opening is twice the finger joint position
FINGERTIP_Z = 0.085  # pinch point below the flange (link6 frame)
JOINT_RANGES = (
    (-2.6, 2.6),
    (-1.2, 2.2),
    (-0.5, 2.8),
    (-2.6, 2.6),
    (-2.2, 2.2),
    (-2.6, 2.6),
)
CAMERAS: tuple[str, ...] = ("head", "wrist_left", "wrist_right")


@dataclass(frozen=True)
class SceneOptions:
    """Global scene settings.

    Attributes:
        timestep: physics step (s). The env runs ``n_substeps`` of them per control step.
        image_size: offscreen buffer size (pixels); the renderer's images may not exceed it.
    """

    timestep: float = 0.002
    image_size: int = 64


class DualArmScene:
    """An MJCF model under construction: the rig plus whatever the task adds through ``add_*``."""

    def __init__(self, options: SceneOptions | None = None) -> None:
        self.options = options or SceneOptions()
        root = mjcf.RootElement(model="cogwam_dual_arm")
        self.root = root
        root.compiler.angle = "radian"
        root.option.timestep = self.options.timestep
        root.option.integrator = "implicitfast"
        root.option.cone = "elliptic"
        root.option.impratio = 10
        root.size.nuserdata = 10  # the arm controllers' desired poses (envs/control.py)
        size = max(64, int(self.options.image_size))
        root.visual.quality.shadowsize = 0
        root.visual.quality.offsamples = 0
        root.visual.quality.numslices = 12  # fewer triangles per capsule/cylinder/sphere: CPU rendering
        root.visual.quality.numstacks = 6
        getattr(root.visual, "global").offwidth = size
        getattr(root.visual, "global").offheight = size
        root.visual.headlight.ambient = (0.45, 0.45, 0.45)
        root.visual.headlight.diffuse = (0.5, 0.5, 0.5)
        root.default.geom.friction = (1.0, 0.01, 0.001)
        root.default.geom.solref = (0.01, 1)
        root.asset.add(
            "texture",
            name="grid",
            type="2d",
            builtin="checker",
            width=64,
            height=64,
            rgb1=(0.55, 0.47, 0.38),
            rgb2=(0.50, 0.42, 0.34),
        )
        root.asset.add("material", name="table", texture="grid", texrepeat=(4, 3))
        wb = root.worldbody
        wb.add("light", name="top", pos=(0, 0, 2.0), dir=(0, 0, -1), castshadow=False, diffuse=(0.6,) * 3)
        wb.add(
            "geom", name="floor", type="plane", pos=(0, 0, -0.75), size=(2, 2, 0.1), rgba=(0.3, 0.3, 0.32, 1)
        )
        wb.add(
            "geom",
            name="table",
            type="box",
            pos=(0, 0, -TABLE_HALF[2]),
            size=TABLE_HALF,
            material="table",
        )
        wb.add(
            "camera",
            name="head",
            mode="fixed",
            pos=(0.0, -0.72, 0.62),
            xyaxes=(1, 0, 0, 0, 0.658, 0.752),
            fovy=58,
        )
        for arm in ARMS:
            self._add_arm(arm)

    # -- the rig -----------------------------------------------------------------------------------
    def _add_arm(self, arm: str) -> None:
        sign = -1.0 if arm == "left" else 1.0
        color = (0.25, 0.27, 0.32, 1) if arm == "left" else (0.32, 0.27, 0.25, 1)
        yaw = 0.0 if arm == "left" else np.pi
        base = self.root.worldbody.add(
            "body", name=f"{arm}_base", pos=(sign * ARM_BASE_X, 0, 0), euler=(0, 0, yaw)
        )
        base.add("geom", type="cylinder", size=(0.06, 0.05), pos=(0, 0, 0.05), rgba=color)
        l1 = base.add("body", name=f"{arm}_link1", pos=(0, 0, 0.1), gravcomp=1)
        self._joint(l1, arm, 1, "hinge", (0, 0, 1), armature=0.1, damping=4)
        l1.add("geom", type="cylinder", size=(0.045, 0.025), pos=(0, 0, 0.025), rgba=color, mass=0.6)
        l2 = l1.add("body", name=f"{arm}_link2", pos=(0, 0, 0.05), gravcomp=1)
        self._joint(l2, arm, 2, "hinge", (0, 1, 0), armature=0.1, damping=4)
        l2.add(
            "geom",
            type="capsule",
            fromto=(0, 0, 0, 0, 0, LINK_LENGTHS[0]),
            size=(0.028,),
            rgba=color,
            mass=0.5,
        )
        l3 = l2.add("body", name=f"{arm}_link3", pos=(0, 0, LINK_LENGTHS[0]), gravcomp=1)
        self._joint(l3, arm, 3, "hinge", (0, 1, 0), armature=0.08, damping=3)
        l3.add(
            "geom",
            type="capsule",
            fromto=(0, 0, 0, 0, 0, LINK_LENGTHS[1]),
            size=(0.024,),
            rgba=color,
            mass=0.35,
        )
        l4 = l3.add("body", name=f"{arm}_link4", pos=(0, 0, LINK_LENGTHS[1]), gravcomp=1)
        self._joint(l4, arm, 4, "hinge", (0, 0, 1), armature=0.03, damping=1)
        l4.add("geom", type="cylinder", size=(0.024, 0.02), pos=(0, 0, 0.02), rgba=color, mass=0.15)
        l5 = l4.add("body", name=f"{arm}_link5", pos=(0, 0, 0.04), gravcomp=1)
        self._joint(l5, arm, 5, "hinge", (0, 1, 0), armature=0.03, damping=1)
        l5.add("geom", type="capsule", fromto=(0, 0, 0, 0, 0, 0.03), size=(0.02,), rgba=color, mass=0.12)
        l6 = l5.add("body", name=f"{arm}_link6", pos=(0, 0, 0.03), gravcomp=1)
        self._joint(l6, arm, 6, "hinge", (0, 0, 1), armature=0.02, damping=0.5)
        # Palm: spans the finger travel along the local y axis.
        l6.add(
            "geom",
            name=f"{arm}_palm",
            type="box",
            size=(0.018, 0.05, 0.012),
            pos=(0, 0, 0.027),
            rgba=(0.15, 0.15, 0.15, 1),
            mass=0.1,
        )
        l6.add("site", name=f"{arm}_pinch", pos=(0, 0, FINGERTIP_Z), size=(0.006,), rgba=(1, 0, 1, 0))
        l6.add(
            # in front of the palm (local -x points away from the arm's base), looking down past the
            # fingertips
            "camera",
            name=f"wrist_{arm}",
            mode="fixed",
            pos=(-0.07, 0, 0.045),
            xyaxes=(0, 1, 0, 0.866, 0, -0.5),
            fovy=80,
        )
        for side, s in (("a", 1.0), ("b", -1.0)):
            f = l6.add("body", name=f"{arm}_finger_{side}", pos=(0, 0, 0.039), gravcomp=1)
            f.add(
                "joint",
                name=f"{arm}_finger_{side}",
                type="slide",
                axis=(0, s, 0),
                range=(0, FINGER_RANGE),
                armature=0.01,
                damping=2,
            )
            f.add(
                "geom",
                name=f"{arm}_finger_{side}",
                type="box",
                size=(0.014, 0.006, 0.028),
                pos=(0, s * 0.006, 0.028),
                rgba=(0.8, 0.8, 0.82, 1),
                mass=0.03,
                friction=(1.5, 0.02, 0.002),
                condim=4,
            )
            self.root.actuator.add(
                "position",
                name=f"{arm}_finger_{side}",
                joint=f"{arm}_finger_{side}",
                kp=300,
                ctrlrange=(0, FINGER_RANGE),
                forcerange=(-12, 12),
            )
        self._exclude_self_collisions(arm)

    def _exclude_self_collisions(self, arm: str) -> None:
        """No contacts between links of one arm (the joint limits keep them apart); the two arms, the
        table and the objects still collide with every link."""
        bodies = [
            f"{arm}_base",
            *(f"{arm}_link{k}" for k in range(1, ARM_DOF + 1)),
            f"{arm}_finger_a",
            f"{arm}_finger_b",
        ]
        for i, a in enumerate(bodies):
            for b in bodies[i + 1 :]:
                self.root.contact.add("exclude", body1=a, body2=b)

    def _joint(self, body, arm: str, k: int, kind: str, axis, armature: float, damping: float) -> None:
        name = f"{arm}_j{k}"
        lo, hi = JOINT_RANGES[k - 1]
        body.add("joint", name=name, type=kind, axis=axis, range=(lo, hi), armature=armature, damping=damping)
        kp = (600, 600, 400, 150, 150, 80)[k - 1]
        self.root.actuator.add(
            "position", name=name, joint=name, kp=kp, ctrlrange=(lo, hi), forcerange=(-80, 80)
        )

    # -- what tasks add ----------------------------------------------------------------------------
    def add_free_box(
        self, name: str, half_size, color: str, pos, mass: float = 0.05, obj_type: str = "block"
    ):
        """A free-floating box (block, item). Returns the body element."""
        body = self.root.worldbody.add("body", name=name, pos=pos)
        body.add("freejoint", name=name)
        body.add(
            "geom",
            name=name,
            type="box",
            size=half_size,
            rgba=RGBA[color],
            mass=mass,
            friction=(1.2, 0.02, 0.002),
            condim=4,
        )
        return body

    def add_pad(self, name: str, half_size, color: str, pos):
        """A flat colored target area lying on the table (no collision)."""
        return self.root.worldbody.add(
            "geom",
            name=name,
            type="box",
            size=half_size,
            pos=pos,
            rgba=RGBA[color],
            contype=0,
            conaffinity=0,
        )

    def add_button(self, name: str, color: str, pos, radius: float = 0.024, travel: float = 0.012):
        """A spring-loaded push button: a housing and a colored cap on a vertical slide joint."""
        housing = self.root.worldbody.add("body", name=f"{name}_housing", pos=pos)
        # The housing is visual only, so the cap can travel into it.
        housing.add(
            "geom",
            type="cylinder",
            size=(radius + 0.012, 0.008),
            pos=(0, 0, 0.008),
            rgba=(0.2, 0.2, 0.2, 1),
            contype=0,
            conaffinity=0,
        )
        cap = housing.add("body", name=name, pos=(0, 0, 0.016 + 0.008), gravcomp=1)
        cap.add(
            "joint",
            name=name,
            type="slide",
            axis=(0, 0, 1),
            range=(-travel, 0),
            stiffness=150,
            damping=3,
            armature=0.005,
        )
        cap.add("geom", name=name, type="cylinder", size=(radius, 0.008), rgba=RGBA[color], mass=0.02)
        return cap

    def add_panel(self, name: str, num_lamps: int, pos):
        """An upright indicator panel facing the head camera, with ``num_lamps`` lamps in a row."""
        panel = self.root.worldbody.add("body", name=name, pos=pos)
        panel.add(
            "geom",
            type="box",
            size=(0.035 * num_lamps + 0.03, 0.01, 0.06),
            pos=(0, 0, 0.06),
            rgba=(0.12, 0.12, 0.14, 1),
        )
        lamps = []
        for i in range(num_lamps):
            x = (i - (num_lamps - 1) / 2) * 0.07
            lamps.append(
                panel.add(
                    "geom",
                    name=f"{name}_lamp{i}",
                    type="sphere",
                    size=(0.022,),
                    pos=(x, -0.012, 0.07),
                    rgba=(0.08, 0.08, 0.08, 1),
                    contype=0,
                    conaffinity=0,
                )
            )
        return lamps

    def to_xml(self) -> str:
        return self.root.to_xml_string()


def arm_joint_names(arm: str) -> list[str]:
    return [f"{arm}_j{k}" for k in range(1, ARM_DOF + 1)]
