"""The TorchRL layer: specs on every task (unbatched, SerialEnv, ParallelEnv), the carried semantic
state through a Collector over ParallelEnv, the stage-progress reward and bad policy outputs."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import Collector
from torchrl.envs.utils import check_env_specs

import cogwam_rl.envs as E
from cogwam_rl import keys
from cogwam_rl.envs.torchrl_env import make_torchrl_env
from cogwam_rl.labels import MEMORY_NONE, SUBTASK_START
from cogwam_rl.semantic_state import decode_state, write_update


@pytest.mark.parametrize("task", E.list_tasks())
@pytest.mark.parametrize("variant", ["std", "rand"])
@pytest.mark.parametrize("batch", [{}, {"num_envs": 2}, {"num_envs": 2, "parallel": True}])
def test_check_env_specs(task, variant, batch):
    env = make_torchrl_env(task, variant=variant, **batch)
    try:
        check_env_specs(env, seed=0)
        assert env.action_key == keys.ACTION
        assert env.full_action_spec[keys.ACTION].shape[-2:] == (25, 12)
    finally:
        env.close()


class ScriptedGate(TensorDictModuleBase):
    """UPDATE on every ``period``-th decision of an episode (and on the first), writing the true labels
    as the new state; KEEP otherwise (no write). Counters as a policy keeps them."""

    def __init__(self, period: int = 3) -> None:
        super().__init__()
        self.period = period
        self.in_keys = [*keys.SEM_STATE_KEYS, *keys.COUNTER_KEYS, keys.TRUE_MEMORY, keys.TRUE_SUBTASK]
        self.out_keys = [keys.ACTION, keys.GATE_DECISION]

    def forward(self, td: TensorDictBase) -> TensorDictBase:
        n = td.get(keys.N_DECISIONS)
        update = (n % self.period) == 0
        td.set(keys.ACTION, torch.zeros(*td.batch_size, 25, 12))
        td.set(keys.GATE_DECISION, update.long())
        write_update(
            td,
            update,
            td.get(keys.TRUE_MEMORY),
            td.get(keys.TRUE_MEMORY_LEN),
            td.get(keys.TRUE_SUBTASK),
            td.get(keys.TRUE_SUBTASK_LEN),
        )
        td.set(("next", *keys.N_DECISIONS), n + 1)
        td.set(("next", *keys.N_REGEN), td.get(keys.N_REGEN) + update.long())
        td.set(("next", *keys.N_CALLS), td.get(keys.N_CALLS) + 1 + update.long())
        for key in (keys.N_TOKENS, keys.N_TRUNCATED, keys.N_PARSE_FAIL):
            td.set(("next", *key), td.get(key))
        return td


def test_semantic_state_is_carried_through_a_collector_over_parallel_env():
    env = make_torchrl_env("sequence_press", num_envs=2, parallel=True, max_episode_steps=60)
    tok = env.tokenizer
    collector = Collector(
        env,
        ScriptedGate(period=3),
        frames_per_batch=2 * 16,
        total_frames=2 * 16,
        auto_register_policy_transforms=True,
    )
    try:
        data = next(iter(collector))
    finally:
        collector.shutdown()  # closes the env too
    assert data.batch_size == torch.Size([2, 16])
    decision = data.get(keys.GATE_DECISION)
    for key in keys.SEM_STATE_KEYS:
        now, nxt = data.get(key), data.get(("next", *key))
        keep = decision == keys.KEEP
        # unchanged on every KEEP step
        assert (now[keep] == nxt[keep]).all(), key
    # equal to the written value (the true labels at the tick) after each UPDATE
    upd = decision == keys.UPDATE
    assert (data.get(("next", *keys.SEM_MEMORY))[upd] == data.get(keys.TRUE_MEMORY)[upd]).all()
    assert (data.get(("next", *keys.SEM_SUBTASK))[upd] == data.get(keys.TRUE_SUBTASK)[upd]).all()
    # 60 control steps = 6 ticks per episode: the state and the counters are reset at episode start
    n_dec = data.get(keys.N_DECISIONS)
    expected = torch.arange(16).remainder(6).expand(2, 16)
    assert (n_dec == expected).all()
    starts = n_dec == 0
    for text, sub in decode_state(data[starts], tok):
        assert (text, sub) == (tok.decode(tok.encode(MEMORY_NONE)), tok.decode(tok.encode(SUBTASK_START)))
    assert (decision[starts] == keys.UPDATE).all()  # the first decision is an UPDATE (t < offset)
    # counters: regenerations and calls as the policy counted them, carried across steps
    n_regen = data.get(keys.N_REGEN)
    assert (n_regen == (n_dec + 2).div(3, rounding_mode="floor")).all()
    assert (data.get(keys.N_CALLS) == n_dec + n_regen).all()


def test_stage_reward_and_regeneration_cost():
    env = make_torchrl_env("sequence_press", regen_cost=0.25)
    td = env.reset()
    td.set(keys.ACTION, torch.zeros(25, 12))
    td.set(keys.GATE_DECISION, torch.tensor(1))
    out = env.step(td)
    # the observe stage completes at control step 10: +1 stage, -0.25 for the UPDATE
    assert out["next", "reward"].item() == pytest.approx(0.75)
    assert out["next", *keys.STAGE_T].item() == 10 and out["next", *keys.STAGE_DONE][0]
    td = out["next"].clone()
    td.set(keys.ACTION, torch.zeros(25, 12))
    with pytest.raises(KeyError, match="gate"):
        env.step(td)  # a cost without the decision to charge it to


def test_bad_policy_output_names_the_key():
    env = make_torchrl_env("handover")
    td = env.reset()
    with pytest.raises(KeyError, match="vla_action"):
        env.step(td)
    td.set(keys.ACTION, torch.zeros(10, 12))
    with pytest.raises(ValueError, match=r"vla_action.*\(25, 12\)"):
        env.step(td)


def test_chunk_stops_early_on_done_and_reports_steps():
    env = make_torchrl_env("handover", max_episode_steps=15)
    td = env.reset()
    td.set(keys.ACTION, torch.zeros(25, 12))
    td = env.step(td)
    assert td["next", *keys.STAGE_STEPS].item() == 10
    td = td["next"].clone()
    td.set(keys.ACTION, torch.zeros(25, 12))
    td = env.step(td)
    assert td["next", *keys.STAGE_STEPS].item() == 5 and td["next", "truncated"].item()


def test_pixels_are_channel_first_uint8():
    env = make_torchrl_env("handover", obs_mode="state+pixels", image_size=32)
    td = env.reset()
    img = td.get(keys.image_key("head"))
    assert img.shape == (3, 32, 32) and img.dtype == torch.uint8 and img.float().std() > 1


def test_tokenizer_round_trips_every_suite_text():
    from cogwam_rl.envs.torchrl_env import default_tokenizer
    from cogwam_rl.labels import normalize

    tok = default_tokenizer()
    for text in E.suite_texts():
        assert normalize(tok.decode(tok.encode(text))) == normalize(text)
        assert len(tok.encode(text)) <= keys.INSTRUCTION_LEN
    for task in E.list_tasks():  # every stage text fits the padded subtask length
        env = E.make(task)
        for seed in range(10):
            _, info = env.reset(seed=seed)
            assert max(len(tok.encode(t)) for t in info["stage_texts"]) <= keys.SUBTASK_LEN


def test_a_tokenizer_without_a_task_text_is_refused_at_construction():
    from cogwam_rl.envs.tasks.fill_box import REST_TEXT
    from cogwam_rl.tokenizer import Tokenizer

    # the vocabulary of a checkpoint trained before fill_box v3 added its last stage
    old = Tokenizer.build([t for t in E.suite_texts() if t != REST_TEXT])
    missing = r"task 'fill_box' \(v\d+, std\): 'back'.*'both arms: go back to rest'"
    with pytest.raises(ValueError, match=missing):
        make_torchrl_env("fill_box", tokenizer=old)
    make_torchrl_env("drawer", tokenizer=old).close()  # the other tasks still encode


def test_true_labels_follow_the_stage_checklist():
    env = make_torchrl_env("handover")
    td = env.reset()
    tok = env.tokenizer
    sub = tok.decode(td[keys.TRUE_SUBTASK][: td[keys.TRUE_SUBTASK_LEN]].tolist())
    mem = tok.decode(td[keys.TRUE_MEMORY][: td[keys.TRUE_MEMORY_LEN]].tolist())
    assert sub.startswith("left arm: pick up the") and mem == "none."
    assert td[keys.STAGE_MASK].sum() == 4 and not td[keys.STAGE_DONE].any()


def test_reset_seed_kwarg_seeds_the_episode():
    env = make_torchrl_env("handover")
    env.set_seed(123)
    ref = env.reset()
    env.reset()  # the env's own RNG moved on
    again = env.reset(seed=123)
    assert torch.equal(again[keys.STATE], ref[keys.STATE])
    batched = make_torchrl_env("handover", num_envs=2)
    both = batched.reset(list_of_kwargs=[{"seed": 7}, {"seed": 123}])
    assert torch.equal(both[keys.STATE][1], ref[keys.STATE])
    assert not torch.equal(both[keys.STATE][0], ref[keys.STATE])


def test_partial_reset_keeps_observations_and_resets_only_those_rows():
    """One env of a batch ending (a Collector's partial reset): the semantic reset values go to that row,
    the other rows keep their carried state, and no observation is lost (TorchRL 0.14's primer drops them)."""
    env = make_torchrl_env(["sequence_press", "drawer", "stack"], num_envs=3)
    td = env.reset()
    td.set(keys.SEM_MEMORY_LEN, torch.tensor([5, 6, 7]))
    td.set("_reset", torch.tensor([[False], [True], [False]]))
    out = env.reset(td)
    assert out.get(keys.SEM_MEMORY_LEN).tolist() == [5, 2, 7]  # "None." is 2 tokens
    assert out.get(keys.STATE).shape == (3, 304) and keys.TRUE_SUBTASK in out.keys(True, True)
    env.close()
