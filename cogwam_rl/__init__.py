"""cogwam-rl: closed-loop fine-tuning of CogWAM-style semantic-state robot policies with TorchRL."""

import os

# MuJoCo reads MUJOCO_GL when it is first imported: default to CPU rendering through EGL (Mesa) unless
# the user chose otherwise. Importing cogwam_rl before mujoco is enough.
os.environ.setdefault("MUJOCO_GL", "egl")

__version__ = "0.1.0"
