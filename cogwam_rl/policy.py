"""The CogWAM policy as a TorchRL module (paper Sec. 3, App. A).

One call = one replanning step for a batch of envs:

1. **decide** (every step): encode Z_t, run the planner over [Z_t | instruction | S_{t-} | decision slot]
   and read the KEEP/UPDATE logits from the slot: one forward, no decoding.
2. **gate**: a gate policy (``cogwam_rl.gates``) turns the logits (or a schedule, or the env's truth)
   into UPDATE decisions; the first decision of an episode is a forced UPDATE.
3. **generate** (UPDATE rows only): greedy decoding of ``Memory Add: ... Current Subtask: ...``, parsed
   into the increment and the new subtask; ``S_t = (m_{t-} + increment, subtask)``. An unparsable output
   keeps ``S_{t-}`` and counts a parse failure; a memory too long for its padded length drops its oldest
   items and counts them. The context is re-encoded with ``S_t`` (reusing the [Z_t | instruction] cache).
4. **act**: WORLD / ACTION queries over [Z_t | instruction | S_t | queries]; the action stream of the
   world-action MoT generates the chunk by flow matching (Euler, 20 steps). The world stream is not
   computed at inference.

Keys read and written: ``cogwam_rl/keys.py``. On KEEP the policy writes no semantic state (the env's
primer carries it); on UPDATE it writes ``("next", "semantic", ...)`` mixed per env with ``torch.where``;
counters are written every step.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn

from . import keys
from .checkpoint import load_checkpoint, save_checkpoint
from .device import module_device
from .encoders import VisualEncoder
from .flow_matching import euler_sample
from .gates import EventGate, Gate, GateInput, parse_gate
from .labels import memory_text
from .model_config import ModelConfig
from .planner import Planner
from .semantic_state import apply_generations, make_tensordict_primer, write_update
from .spec import PolicySpec
from .teacher import RandomTeacher, StateTeacher, load_teacher
from .tokenizer import Tokenizer
from .world_action import WorldActionMoT

TIMING_DECIDE = ("timing", "decide_ms")
OPTIONAL_BUFFERS = ("action_mean", "action_std")  # absent from checkpoints written before they existed
TIMING_GENERATE = ("timing", "generate_ms")
TIMING_ACT = ("timing", "act_ms")


@dataclass
class Decision:
    """What :meth:`CogWAMPolicy.decide` computed for a batch: the encoded observation ``z``, the context
    cache ``ctx`` ([Z | instruction]), the semantic cache ``cache`` (ctx + S_{t-}), ``sem`` = S_{t-}
    and the gate's input (logits and features). With ``separate_semantic``, ``z`` and ``ctx`` are the
    action path's and ``cache`` the semantic planner's own."""

    z: torch.Tensor
    z_mask: torch.Tensor | None
    ctx: object
    cache: object
    sem: tuple[torch.Tensor, ...] = ()
    gate_input: GateInput | None = None
    decide_ms: float = 0.0


class CogWAMModel(nn.Module):
    """The trainable components: visual encoder, planner, world-action MoT (and the frozen teacher)."""

    def __init__(self, cfg: ModelConfig, spec: PolicySpec, *, load_teacher_file: bool = True) -> None:
        super().__init__()
        self.cfg, self.policy_spec = cfg, spec
        if cfg.separate_semantic and not cfg.semantic:
            raise ValueError("separate_semantic=True needs semantic=True (no semantic path to separate)")
        if not cfg.sem_relative_slots and not (cfg.separate_semantic and cfg.relative_slots):
            raise ValueError(
                "sem_relative_slots=False needs separate_semantic=True and relative_slots=True "
                "(it hides the relative slot features from a semantic path of its own)"
            )
        self.encoder = VisualEncoder(cfg, spec.state, spec.cameras, spec.image_size)
        self.planner = Planner(cfg, spec.vocab_size)
        if cfg.separate_semantic:  # registered only then: shared models keep their state-dict names
            self.sem_encoder = VisualEncoder(
                cfg, spec.state, spec.cameras, spec.image_size, relative_input=cfg.sem_relative_slots
            )
            self.sem_planner = Planner(cfg, spec.vocab_size)
        self.mot = WorldActionMoT(cfg)
        # the frozen world target (paper: a frozen DINOv3): fixed projection for states, a pretrained
        # conv encoder for pixels (its weights travel in the checkpoint's state dict)
        if not spec.cameras:
            self.teacher: nn.Module = StateTeacher(spec.state, cfg.teacher_dim)
        elif cfg.teacher_path and load_teacher_file:
            self.teacher = load_teacher(cfg.teacher_path)
        else:
            self.teacher = RandomTeacher(spec.image_size, cfg.teacher_dim, cfg.image_patch)

        # action normalisation (Sec. 3.5 trains flow matching on normalised chunks): identity until a
        # trainer sets the demonstrations' statistics; they travel in the state dict
        self.register_buffer("action_mean", torch.zeros(cfg.action_dim))
        self.register_buffer("action_std", torch.ones(cfg.action_dim))

    @property
    def semantic_encoder(self) -> VisualEncoder:
        """The encoder of the semantic path (decision, generation): ``encoder`` unless
        ``cfg.separate_semantic``."""
        return self.sem_encoder if self.cfg.separate_semantic else self.encoder

    @property
    def semantic_planner(self) -> Planner:
        """The planner of the decision slot and the generation: ``planner`` unless
        ``cfg.separate_semantic`` (``planner`` always answers the WORLD / ACTION queries)."""
        return self.sem_planner if self.cfg.separate_semantic else self.planner

    def set_state_normalization(self, mean: torch.Tensor, std: torch.Tensor) -> None:
        """The state statistics of every visual encoder (``encoder`` and a separate ``sem_encoder``)."""
        for enc in {id(e): e for e in (self.encoder, self.semantic_encoder)}.values():
            enc.state_encoder.set_normalization(mean, std)

    def set_action_normalization(self, mean: torch.Tensor, std: torch.Tensor, floor: float = 0.05) -> None:
        """Flow matching then runs on ``(action - mean) / std`` (``std`` clamped to ``floor``, so a dim the
        demonstrations never move maps to 0 instead of dividing by zero). Shapes ``[action_dim]``."""
        if mean.shape != self.action_mean.shape or std.shape != self.action_std.shape:
            raise ValueError(f"action statistics must have shape {tuple(self.action_mean.shape)}")
        self.action_mean.copy_(mean)
        self.action_std.copy_(std.clamp_min(floor))

    def normalize_action(self, action: torch.Tensor) -> torch.Tensor:
        """``[..., A]`` env actions -> the flow-matching space."""
        return (action - self.action_mean) / self.action_std

    def denormalize_action(self, x: torch.Tensor) -> torch.Tensor:
        """``[..., A]`` flow-matching samples -> env actions (not clipped)."""
        return x * self.action_std + self.action_mean

    def num_parameters(self) -> dict[str, int]:
        def count(m: nn.Module) -> int:
            return sum(p.numel() for p in m.parameters())

        names = ["encoder", "planner", "mot", "teacher"]
        if self.cfg.separate_semantic:
            names += ["sem_encoder", "sem_planner"]
        out = {name: count(getattr(self, name)) for name in names}
        out["trainable"] = sum(p.numel() for p in self.parameters() if p.requires_grad)
        return out


class CogWAMPolicy(TensorDictModuleBase):
    """The policy module a ``Collector`` runs (see the module docs for the per-step stages).

    Args:
        model: the components.
        tokenizer: the vocabulary of the planner (``policy.tokenizer``).
        gate: a gate spec or :class:`~cogwam_rl.gates.Gate`.
        seed: seed of the action-noise generator (same seed and inputs, same actions).
        noise_scale: scale of the Gaussian the flow-matching sampler starts from (1 = the trained
            distribution; 0 = one deterministic chunk per input, the flow of the zero-noise point).
    """

    def __init__(
        self,
        model: CogWAMModel,
        tokenizer: Tokenizer,
        gate: str | Gate = "event",
        seed: int = 0,
        noise_scale: float = 1.0,
    ) -> None:
        super().__init__()
        if not noise_scale >= 0.0:
            raise ValueError(f"noise_scale must be >= 0, got {noise_scale}")
        self.noise_scale = float(noise_scale)
        self.model, self.tokenizer = model, tokenizer
        self.cfg, self.policy_spec = model.cfg, model.policy_spec
        self.set_gate(gate)
        self.generator = torch.Generator().manual_seed(seed)
        cams = [keys.image_key(c) for c in self.policy_spec.cameras]
        self.in_keys = [keys.STATE, *cams, keys.INSTRUCTION, keys.INSTRUCTION_LEN_KEY]
        if self.cfg.semantic:
            self.in_keys += [*keys.SEM_STATE_KEYS, *keys.COUNTER_KEYS]
        self.out_keys = [
            keys.ACTION,
            keys.GATE_DECISION,
            keys.GATE_LOGITS,
            keys.GATE_FEATURES,
            TIMING_DECIDE,
            TIMING_GENERATE,
            TIMING_ACT,
        ]
        self._reset_ids = {
            "memory": tokenizer.encode_padded(memory_text([]), keys.MEMORY_LEN),
            "subtask": tokenizer.encode_padded("<start>", keys.SUBTASK_LEN),
        }

    # -- configuration -----------------------------------------------------------------------------
    def set_gate(self, gate: str | Gate) -> None:
        self.gate = parse_gate(gate)
        if isinstance(self.gate, EventGate):
            self.gate.default_threshold = self.cfg.decision_threshold

    def make_tensordict_primer(self):
        """The env-side primer of the semantic state (TorchRL's ``auto_register_policy_transforms``)."""
        return make_tensordict_primer(self.tokenizer)

    @property
    def device(self) -> torch.device:
        return module_device(self.model)

    # -- one replanning step -----------------------------------------------------------------------
    @torch.no_grad()
    def forward(self, td: TensorDictBase) -> TensorDictBase:
        if td.batch_dims == 0:
            flat = td.unsqueeze(0)
            self._step(flat)
            td.update(flat.squeeze(0))
            return td
        shape = td.batch_size
        flat = td.reshape(-1)
        self._step(flat)
        td.update(flat.reshape(shape))
        return td

    def _images(self, td: TensorDictBase) -> dict[str, torch.Tensor] | None:
        if not self.policy_spec.cameras:
            return None
        return {c: td.get(keys.image_key(c)).to(self.device) for c in self.policy_spec.cameras}

    def _step(self, td: TensorDictBase) -> None:
        decision = self.decide(td)
        update, extras = self.gate.step(decision.gate_input)
        self.act(td, decision, update.cpu(), extras)

    def decide(self, td: TensorDictBase) -> Decision:
        """Stage 1 for a flat ``[B]`` tensordict: encoding, context and the KEEP/UPDATE logits and features
        (no gate, no writes). :class:`~cogwam_rl.envs.GateEnv` calls it, lets an outside learner choose,
        then calls :meth:`act`."""
        dev, b = self.device, td.batch_size[0]
        t0 = time.perf_counter()
        state = td.get(keys.STATE).to(dev) if keys.STATE in td.keys(True, True) else None
        images = self._images(td)
        instruction = td.get(keys.INSTRUCTION).to(dev), td.get(keys.INSTRUCTION_LEN_KEY).to(dev)
        z, z_mask = self.model.encoder(state, images)
        ctx = self.model.planner.encode_context(z, z_mask, *instruction)
        out = Decision(z=z, z_mask=z_mask, ctx=ctx, cache=ctx)
        if self.cfg.semantic:
            planner, sem_ctx = self.model.semantic_planner, ctx
            if self.cfg.separate_semantic:
                sem_ctx = planner.encode_context(*self.model.semantic_encoder(state, images), *instruction)
            out.sem = self._semantic(td, dev)
            out.cache = planner.extend(sem_ctx, *out.sem)
            logits, features = planner.decide(out.cache)
            out.gate_input = GateInput(
                n_decisions=td.get(keys.N_DECISIONS),
                logits=logits.float().cpu(),
                stage_changed=td.get(keys.STAGE_CHANGED, None),
                features=features.float().cpu(),
            )
        else:
            out.gate_input = GateInput(
                n_decisions=torch.zeros(b, dtype=torch.int64),
                logits=torch.zeros(b, 2),
                features=torch.zeros(b, self.cfg.d_model),
            )
        out.decide_ms = (time.perf_counter() - t0) * 1e3
        return out

    def act(
        self,
        td: TensorDictBase,
        decision: Decision,
        update: torch.Tensor,
        extras: dict | None = None,
    ) -> None:
        """Stages 3-4: regenerate the UPDATE rows, write the state and counters, sample the chunk; writes
        every output key (``extras``: more gate outputs, e.g. ``("gate", "log_prob")``)."""
        dev, b = self.device, td.batch_size[0]
        planner, cache = self.model.planner, decision.cache
        update = update.bool().reshape(b) if self.cfg.semantic else torch.zeros(b, dtype=torch.bool)
        gen_ms = 0.0
        if self.cfg.semantic:
            t1 = time.perf_counter()
            new_sem, n_tokens, n_trunc, n_fail = self._regenerate(td, cache, decision.sem, update)
            if update.any():
                write_update(td, update, *new_sem)
                gen_ms = (time.perf_counter() - t1) * 1e3
            if update.any() or self.cfg.separate_semantic:  # separate: decide's cache is the other planner's
                cache = planner.extend(decision.ctx, *(x.to(dev) for x in new_sem))
            self._count(td, update, n_tokens, n_trunc, n_fail)
        t2 = time.perf_counter()
        _, h_act = planner.queries(cache)
        noise = torch.randn(b, self.cfg.horizon, self.cfg.action_dim, generator=self.generator).to(dev)
        noise = noise * self.noise_scale  # x 1.0 is exact: the default path is unchanged bit for bit
        z, z_mask = decision.z, decision.z_mask

        def velocity(x: torch.Tensor, tau: torch.Tensor) -> torch.Tensor:
            return self.model.mot(z, h_act, x, tau, context_mask=z_mask)[1]

        chunk = euler_sample(velocity, noise, steps=self.cfg.fm_inference_steps, shift=self.cfg.fm_shift)
        chunk = self.model.denormalize_action(chunk)
        act_ms = (time.perf_counter() - t2) * 1e3
        inp = decision.gate_input
        td.set(keys.ACTION, chunk.clamp(-1.0, 1.0).float().cpu())
        td.set(keys.GATE_DECISION, update.long())
        td.set(keys.GATE_LOGITS, inp.logits)
        td.set(keys.GATE_FEATURES, inp.features)
        for key, value in (extras or {}).items():
            td.set(key, value)
        timings = ((TIMING_DECIDE, decision.decide_ms), (TIMING_GENERATE, gen_ms), (TIMING_ACT, act_ms))
        for key, ms in timings:
            td.set(key, torch.full((b,), ms, dtype=torch.float32))

    def _semantic(self, td: TensorDictBase, dev) -> tuple[torch.Tensor, ...]:
        """``(memory, memory_len, subtask, subtask_len)``: the planner's and ``write_update``'s order."""
        order = (keys.SEM_MEMORY, keys.SEM_MEMORY_LEN, keys.SEM_SUBTASK, keys.SEM_SUBTASK_LEN)
        return tuple(td.get(k).to(dev) for k in order)

    # -- regeneration ------------------------------------------------------------------------------
    def _regenerate(self, td, cache, sem, update):
        """New semantic state for the UPDATE rows: ``(memory, memory_len, subtask, subtask_len)`` (old
        values on KEEP rows), tokens decoded, memory items dropped and parse failures per row."""
        b = update.shape[0]
        memory, memory_len, subtask, subtask_len = (x.clone().cpu() for x in sem)
        n_tokens = torch.zeros(b, dtype=torch.int64)
        n_trunc = torch.zeros(b, dtype=torch.int64)
        n_fail = torch.zeros(b, dtype=torch.int64)
        rows = torch.nonzero(update).squeeze(-1)
        if len(rows) == 0:
            return (memory, memory_len, subtask, subtask_len), n_tokens, n_trunc, n_fail
        if self.gate.writes_truth:  # oracle_state: the env's true state, no generation
            memory[rows] = td.get(keys.TRUE_MEMORY)[rows]
            memory_len[rows] = td.get(keys.TRUE_MEMORY_LEN)[rows]
            subtask[rows] = td.get(keys.TRUE_SUBTASK)[rows]
            subtask_len[rows] = td.get(keys.TRUE_SUBTASK_LEN)[rows]
            return (memory, memory_len, subtask, subtask_len), n_tokens, n_trunc, n_fail
        ids, lengths = self.model.semantic_planner.generate(cache, rows=update.to(cache_device(cache)))
        sem_prev = (memory, memory_len, subtask, subtask_len)
        return apply_generations(self.tokenizer, rows, ids, lengths, sem_prev)

    def _count(self, td, update, n_tokens, n_trunc, n_fail) -> None:
        generated = update & ~torch.tensor(self.gate.writes_truth)
        increments = {
            keys.N_DECISIONS: torch.ones_like(n_tokens),
            keys.N_CALLS: 1 + generated.long(),  # one decision forward, plus a generation on UPDATE
            keys.N_REGEN: update.long(),
            keys.N_TOKENS: n_tokens,
            keys.N_TRUNCATED: n_trunc,
            keys.N_PARSE_FAIL: n_fail,
        }
        for key, inc in increments.items():
            td.set(("next", *key), td.get(key) + inc)


def cache_device(cache) -> torch.device:
    for name in ("mask", "valid", "key_mask"):
        value = getattr(cache, name, None)
        if isinstance(value, torch.Tensor):
            return value.device
    return torch.device("cpu")


def load_model_config(name: str, **overrides) -> ModelConfig:
    """``configs/model/<name>.yaml`` as a :class:`ModelConfig`, with keyword overrides."""
    from omegaconf import OmegaConf

    from .config import ConfigError, config_dir, field_names

    path = config_dir() / "model" / f"{name}.yaml"
    if not path.is_file():
        known = sorted(p.stem for p in (config_dir() / "model").glob("*.yaml"))
        raise ConfigError(f"unknown model {name!r}; known: {', '.join(known)}")
    cfg = OmegaConf.to_object(OmegaConf.merge(OmegaConf.structured(ModelConfig), OmegaConf.load(path)))
    bad = sorted(set(overrides) - set(field_names(ModelConfig)))
    if bad:
        raise ConfigError(f"unknown model option(s) {bad}; valid: {', '.join(field_names(ModelConfig))}")
    return replace(cfg, **overrides)


def spec_from_env(env) -> PolicySpec:
    """The spec bundle of a TorchRL env of ``make_torchrl_env`` (its ``policy_spec``, else its specs)."""
    spec = getattr(env, "policy_spec", None)
    if spec is None:
        action = env.full_action_spec[keys.ACTION]
        obs = env.observation_spec
        cams = tuple(k[-1] for k in obs.keys(True, True) if isinstance(k, tuple) and k[:2] == keys.IMAGE)
        size = obs[keys.image_key(cams[0])].shape[-1] if cams else 64
        spec = PolicySpec(
            action_dim=action.shape[-1], horizon=action.shape[-2], cameras=cams, image_size=size
        )
    tok = env.tokenizer
    return replace(spec, vocab_size=len(tok), vocab_hash=tok.hash)


def make_policy(
    env,
    model: str | ModelConfig = "tiny",
    gate: str | Gate = "event",
    *,
    seed: int = 0,
    device: str | torch.device = "cpu",
    **overrides,
) -> CogWAMPolicy:
    """A fresh CogWAM policy for a TorchRL env of ``make_torchrl_env`` (reads its specs and tokenizer).

    Args:
        env: the env (``env.tokenizer`` and ``env.policy_spec`` are read).
        model: ``"tiny"``, ``"small"``, ``"base"`` or a :class:`ModelConfig`.
        gate: a gate spec (``cogwam_rl.gates``).
        seed: parameter-initialisation and action-noise seed.
        device: where the model lives.
        **overrides: :class:`ModelConfig` fields (``semantic=False``, ``world=False``, ...).
    """
    spec = spec_from_env(env)
    cfg = model if isinstance(model, ModelConfig) else load_model_config(model, **overrides)
    if isinstance(model, ModelConfig) and overrides:
        cfg = replace(cfg, **overrides)
    cfg = replace(cfg, horizon=spec.horizon, action_dim=spec.action_dim)
    torch.manual_seed(seed)
    net = CogWAMModel(cfg, spec).to(device)
    net.eval()
    return CogWAMPolicy(net, env.tokenizer, gate=gate, seed=seed)


def save_policy(policy: CogWAMPolicy, path, *, extra: dict | None = None):
    """Writes ``policy`` as a checkpoint folder (``cogwam_rl.checkpoint``)."""
    return save_checkpoint(
        path,
        policy.model.state_dict(),
        policy.cfg,
        policy.policy_spec,
        policy.tokenizer,
        gate=policy.gate.spec,
        extra=extra,
    )


def load_policy(
    path,
    gate: str | Gate | None = None,
    *,
    device: str | torch.device = "cpu",
    seed: int = 0,
    noise_scale: float = 1.0,
) -> CogWAMPolicy:
    """Rebuilds a policy from a checkpoint folder or run folder, without an env.

    Args:
        path: checkpoint folder, or a run folder holding ``checkpoint/``.
        gate: gate spec; default: the one saved with the checkpoint.
        device / seed / noise_scale: see :class:`CogWAMPolicy`.
    """
    from .checkpoint import resolve

    state, cfg, spec, tokenizer, meta = load_checkpoint(path)
    gate = _resolve_gate_path(gate or meta["gate"], resolve(path))
    net = CogWAMModel(cfg, spec, load_teacher_file=False)  # the teacher's weights are in the state dict
    try:
        missing, unexpected = net.load_state_dict(state, strict=False)
    except RuntimeError as err:  # shape mismatches
        raise ValueError(f"checkpoint {path} does not fit its model config: {err}") from None
    missing = [k for k in missing if k not in OPTIONAL_BUFFERS]  # older checkpoints: identity
    if missing or unexpected:
        raise ValueError(
            f"checkpoint {path} does not fit its model: missing {missing}, unexpected {unexpected}"
        )
    net.to(device).eval()
    return CogWAMPolicy(net, tokenizer, gate=gate, seed=seed, noise_scale=noise_scale)


def _resolve_gate_path(gate, folder):
    """``sb3:<path>``: a relative path that does not exist from here is taken relative to the checkpoint
    folder (where ``finetune algo=sb3`` stores its network as ``sb3:gate``)."""
    from pathlib import Path

    if isinstance(gate, str) and gate.startswith("sb3:"):
        p = Path(gate[4:])
        if not p.is_absolute() and not p.exists() and (folder / p).exists():
            return f"sb3:{folder / p}"
    return gate
