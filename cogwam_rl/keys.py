"""Every tensordict key of cogwam-rl in one place (like ``torchrl/data/vla/schema.py``).

TorchRL's VLA schema names are used where they fit (``observation``, ``observation/state``,
``observation/image``, ``vla_action/chunk``). One TorchRL step of the env is one *replanning step*:
the policy emits an action chunk, the env executes its first ``replan_interval`` actions.

``[*B]`` is the env batch shape; ``S = MAX_STAGES``, ``Lm = MEMORY_LEN``, ``Ls = SUBTASK_LEN``,
``Li = INSTRUCTION_LEN``, ``H`` the chunk horizon, ``A = 12`` the action dim. "by" = who writes it
(the primer resets and carries the semantic keys; the policy writes them on UPDATE).

==================================  =========  =============  =========  =========  =================
key                                 dtype      shape          by         where      at reset
==================================  =========  =============  =========  =========  =================
("observation", "state")            float32    [*B, 304]      env        root/next  first observation
("observation", "image", cam)       uint8      [*B, 3, H, W]  env        root/next  first frame
("observation", "instruction")      int64      [*B, Li]       env        root/next  token ids
("observation", "instruction_len")  int64      [*B]           env        root/next  its length
("text", "instruction")             NonTensor  [*B]           env        root/next  the text
("stage", "mask")                   bool       [*B, S]        env        root/next  True: real stage
("stage", "index")                  int64      [*B]           env        root/next  0
("stage", "done")                   bool       [*B, S]        env        root/next  all False
("stage", "success")                bool       [*B]           env        root/next  False
("stage", "ssr")                    float32    [*B]           env        root/next  0
("stage", "score")                  float32    [*B]           env        root/next  0
("stage", "unstable")               bool       [*B]           env        root/next  False
("stage", "shaping")                float32    [*B]           env        root/next  0 (tick sum)
("stage", "steps")                  int64      [*B]           env        root/next  0 (steps run)
("stage", "t")                      int64      [*B]           env        root/next  0 (control step)
("stage", "changed")                bool       [*B]           env        root/next  False (this tick)
("truth", "subtask")                int64      [*B, Ls]       env        root/next  first stage
("truth", "subtask_len")            int64      [*B]           env        root/next  its length
("truth", "memory")                 int64      [*B, Lm]       env        root/next  "None."
("truth", "memory_len")             int64      [*B]           env        root/next  its length
("semantic", "memory")              int64      [*B, Lm]       primer     root/next  "None."
("semantic", "subtask")             int64      [*B, Ls]       primer     root/next  "<start>"
("semantic", "memory_len")          int64      [*B]           primer     root/next  2
("semantic", "subtask_len")         int64      [*B]           primer     root/next  1
("semantic", "n_decisions")         int64      [*B]           policy     root/next  0 (ticks)
("semantic", "n_calls")             int64      [*B]           policy     root/next  0 ("Total")
("semantic", "n_regen")             int64      [*B]           policy     root/next  0 ("Regen.")
("semantic", "n_tokens")            int64      [*B]           policy     root/next  0 (decoded)
("semantic", "n_truncated")         int64      [*B]           policy     root/next  0 (dropped)
("semantic", "n_parse_fail")        int64      [*B]           policy     root/next  0
("vla_action", "chunk")             float32    [*B, H, A]     policy     root       (action)
("gate", "decision")                int64      [*B]           policy     root       KEEP=0/UPDATE=1
("gate", "logits")                  float32    [*B, 2]        policy     root       not carried
("gate", "log_prob")                float32    [*B]           policy     root       when sampled
("gate", "features")                float32    [*B, F]        policy     root       gate input
("expert", "chunk")                 float32    [*B, H, A]     env        root/next  relabel (optional)
("expert", "pad")                   bool       [*B, H]        env        root/next  past the episode end
("expert", "executed")              bool       [*B]           env        root/next  False (this tick)
"reward"                            float32    [*B, 1]        transform  next       progress - cost
"done", "terminated", "truncated"   bool       [*B, 1]        env        root/next  False
==================================  =========  =============  =========  =========  =================

Semantic keys are carried from step to step by a ``TensorDictPrimer`` (the paper's Semantic State persists
across chunks and changes only on UPDATE): on KEEP the policy writes nothing and the primer copies the
root value into ``next``; on UPDATE it writes ``("next", "semantic", ...)`` (mixed per env with
``torch.where``). Counters are written every step. Gate outputs live at the root and are not carried.
"""

from __future__ import annotations

from torchrl.data.vla import ACTION_CHUNK_KEY, IMAGE_KEY, OBSERVATION_KEY, STATE_KEY

MAX_STAGES = 8
"""Stage tensors are padded to this many stages (the suite's maximum), with ``("stage", "mask")``."""
MEMORY_LEN = 96
SUBTASK_LEN = 16
INSTRUCTION_LEN = 32

# observations
OBSERVATION = OBSERVATION_KEY
STATE = STATE_KEY
IMAGE = IMAGE_KEY
INSTRUCTION = (OBSERVATION_KEY, "instruction")
INSTRUCTION_LEN_KEY = (OBSERVATION_KEY, "instruction_len")
INSTRUCTION_TEXT = ("text", "instruction")


def image_key(camera: str) -> tuple[str, str, str]:
    return (*IMAGE_KEY, camera)


# env truth
STAGE_MASK = ("stage", "mask")
STAGE_INDEX = ("stage", "index")
STAGE_DONE = ("stage", "done")
STAGE_SUCCESS = ("stage", "success")
STAGE_SSR = ("stage", "ssr")
STAGE_SCORE = ("stage", "score")
STAGE_UNSTABLE = ("stage", "unstable")
STAGE_SHAPING = ("stage", "shaping")
STAGE_STEPS = ("stage", "steps")
STAGE_T = ("stage", "t")
STAGE_CHANGED = ("stage", "changed")
TRUE_SUBTASK = ("truth", "subtask")
TRUE_SUBTASK_LEN = ("truth", "subtask_len")
TRUE_MEMORY = ("truth", "memory")
TRUE_MEMORY_LEN = ("truth", "memory_len")

# carried semantic state
SEM_MEMORY = ("semantic", "memory")
SEM_SUBTASK = ("semantic", "subtask")
SEM_MEMORY_LEN = ("semantic", "memory_len")
SEM_SUBTASK_LEN = ("semantic", "subtask_len")
SEM_STATE_KEYS = (SEM_MEMORY, SEM_SUBTASK, SEM_MEMORY_LEN, SEM_SUBTASK_LEN)
N_DECISIONS = ("semantic", "n_decisions")
N_CALLS = ("semantic", "n_calls")
N_REGEN = ("semantic", "n_regen")
N_TOKENS = ("semantic", "n_tokens")
N_TRUNCATED = ("semantic", "n_truncated")
N_PARSE_FAIL = ("semantic", "n_parse_fail")
COUNTER_KEYS = (N_DECISIONS, N_CALLS, N_REGEN, N_TOKENS, N_TRUNCATED, N_PARSE_FAIL)

# policy outputs
ACTION = ACTION_CHUNK_KEY
GATE_DECISION = ("gate", "decision")
GATE_LOGITS = ("gate", "logits")
GATE_LOG_PROB = ("gate", "log_prob")
GATE_FEATURES = ("gate", "features")
KEEP, UPDATE = 0, 1

# expert relabelling (make_torchrl_env(..., expert_relabel=True)): DAgger targets
EXPERT_CHUNK = ("expert", "chunk")
EXPERT_PAD = ("expert", "pad")
EXPERT_EXECUTED = ("expert", "executed")

REWARD = "reward"
DONE = "done"
TERMINATED = "terminated"
TRUNCATED = "truncated"
