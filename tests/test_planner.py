"""Tests of the planner (cogwam_rl.planner): KV cache, attention masks, decision, generation, queries."""

from __future__ import annotations

import math

import pytest
import torch

from cogwam_rl.attention import use_attention
from cogwam_rl.model_config import ModelConfig
from cogwam_rl.planner import KEEP, UPDATE, DecisionHead, Planner, PlannerCache, generation_loss
from cogwam_rl.tokenizer import Tokenizer

CORPUS = [
    "left arm: press the red button",
    "observe the order: red, blue",
    "press the buttons in the order shown on the panel",
    "right arm: take the blue block from the left arm",
    "Memory Add: none. Current Subtask: <start>",
]
NZ = 4  # visual tokens per row


def _cfg(**kwargs) -> ModelConfig:
    return ModelConfig(
        d_model=32, n_layers=2, n_heads=4, horizon=5, n_world_queries=4, max_new_tokens=12, **kwargs
    )


@pytest.fixture
def tok() -> Tokenizer:
    return Tokenizer.build(CORPUS)


def _make(tok: Tokenizer, seed: int = 0, sharp: bool = False, **kwargs) -> Planner:
    """A planner in eval mode; ``sharp`` re-draws the weights larger so token interactions are large."""
    torch.manual_seed(seed)
    planner = Planner(_cfg(**kwargs), len(tok), pad_id=tok.pad_id, bos_id=tok.bos_id, eos_id=tok.eos_id)
    if sharp:
        with torch.no_grad():
            for p in planner.parameters():
                if p.dim() > 1:
                    p.normal_(0.0, 0.3)
    return planner.eval()


def _pad(tok: Tokenizer, texts: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
    """Ids ``[B, longest + 1]`` (every row has padding) and lengths ``[B]``."""
    seqs = [tok.encode(t) for t in texts]
    ids = torch.full((len(seqs), max(map(len, seqs)) + 1), tok.pad_id, dtype=torch.long)
    for i, s in enumerate(seqs):
        ids[i, : len(s)] = torch.tensor(s)
    return ids, torch.tensor([len(s) for s in seqs])


@pytest.fixture
def batch(tok: Tokenizer) -> dict[str, torch.Tensor]:
    torch.manual_seed(1)
    instr, instr_len = _pad(tok, [CORPUS[2], "observe the order: red, blue", "left arm: press the button"])
    memory, memory_len = _pad(tok, ["none.", "observe the order: red, blue.", "none."])
    subtask, subtask_len = _pad(tok, ["<start>", "left arm: press the red button", "press the blue button"])
    return dict(
        visual=torch.randn(3, NZ, 32),
        instr=instr,
        instr_len=instr_len,
        memory=memory,
        memory_len=memory_len,
        subtask=subtask,
        subtask_len=subtask_len,
    )


def _sem(b: dict, rows: slice | None = None, trim: bool = False) -> tuple[torch.Tensor, ...]:
    """``(memory, memory_len, subtask, subtask_len)``, optionally one row with its padding cut."""
    out = []
    for name in ("memory", "subtask"):
        ids, lens = b[name], b[f"{name}_len"]
        if rows is not None:
            ids, lens = ids[rows], lens[rows]
        if trim:
            ids = ids[:, : int(lens.max())]
        out += [ids, lens]
    return tuple(out)


def _ctx(b: dict, rows: slice | None = None, trim: bool = False) -> tuple:
    visual, instr, instr_len = b["visual"], b["instr"], b["instr_len"]
    if rows is not None:
        visual, instr, instr_len = visual[rows], instr[rows], instr_len[rows]
    if trim:
        instr = instr[:, : int(instr_len.max())]
    return visual, None, instr, instr_len


def _semantic_cache(planner: Planner, b: dict, rows: slice | None = None, trim: bool = False) -> PlannerCache:
    return planner.extend(planner.encode_context(*_ctx(b, rows, trim)), *_sem(b, rows, trim))


def _naive_greedy(planner: Planner, b: dict, row: int, max_new: int) -> tuple[list[int], int]:
    """Greedy decoding recomputing the whole (unpadded) sequence at every step, without any cache."""
    sel = slice(row, row + 1)
    gen = [planner.bos_id]
    for step in range(max_new):
        ids = torch.tensor([gen])
        h, _ = planner.full_forward(
            *_ctx(b, sel, True), _sem(b, sel, True), generated=(ids, torch.tensor([len(gen)]))
        )
        logits = planner.lm_logits(h[0, -1])
        logits[[planner.pad_id, planner.bos_id]] = float("-inf")
        nxt = int(logits.argmax())
        if nxt == planner.eos_id:
            return gen[1:], step + 1
        gen.append(nxt)
    return gen[1:], max_new


# -- KV cache ------------------------------------------------------------------------------------------
@torch.no_grad()
def test_generate_with_cache_matches_naive_greedy(tok, batch):
    planner = _make(tok, sharp=True)  # larger logit gaps: no near-ties for float noise to flip
    ids, steps = planner.generate(_semantic_cache(planner, batch))
    assert ids.dtype == torch.long and steps.shape == (3,)
    assert ids.shape[1] == int((ids != tok.pad_id).sum(1).max())
    for row in range(3):
        ref, ref_steps = _naive_greedy(planner, batch, row, max_new=12)
        assert ids[row, : len(ref)].tolist() == ref and (ids[row, len(ref) :] == tok.pad_id).all()
        assert int(steps[row]) == ref_steps
    assert int(steps.max()) > 1  # something was actually decoded


@torch.no_grad()
def test_decide_matches_full_forward_and_unpadded_rows(tok, batch):
    planner = _make(tok)
    logits, features = planner.decide(_semantic_cache(planner, batch))
    assert logits.shape == (3, 2) and features.shape == (3, 32)
    h, valid = planner.full_forward(*_ctx(batch), _sem(batch), decision_slot=True)
    assert valid[:, -1].all() and h.shape[1] == valid.shape[1]
    torch.testing.assert_close(features, h[:, -1], atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(logits, planner.decision_head(h[:, -1]), atol=1e-5, rtol=1e-5)
    for row in range(3):  # a row alone, without the batch's padding, gives the same decision
        one, _ = planner.decide(_semantic_cache(planner, batch, slice(row, row + 1), trim=True))
        torch.testing.assert_close(one[0], logits[row], atol=1e-5, rtol=1e-5)


@torch.no_grad()
def test_queries_match_full_forward(tok, batch):
    planner = _make(tok)
    h_w, h_a = planner.queries(_semantic_cache(planner, batch))
    assert h_w.shape == (3, 4, 32) and h_a.shape == (3, 5, 32)
    h, _ = planner.full_forward(*_ctx(batch), _sem(batch), queries=True)
    ref = planner.ln_f(h[:, -9:])
    torch.testing.assert_close(h_w, ref[:, :4], atol=1e-5, rtol=1e-5)
    torch.testing.assert_close(h_a, ref[:, 4:], atol=1e-5, rtol=1e-5)


@torch.no_grad()
def test_attention_implementations_agree(tok, batch):
    planner = _make(tok, sharp=True)
    out = {}
    for impl in ("sdpa", "explicit"):
        with use_attention(impl):
            cache = _semantic_cache(planner, batch)
            out[impl] = (*planner.decide(cache), *planner.queries(cache), planner.generate(cache)[0])
    for a, b in zip(out["sdpa"][:-1], out["explicit"][:-1], strict=True):
        torch.testing.assert_close(a, b, atol=1e-5, rtol=1e-5)
    assert torch.equal(out["sdpa"][-1], out["explicit"][-1])  # the same greedy tokens


@torch.no_grad()
def test_extend_does_not_mutate_the_context_cache(tok, batch):
    planner = _make(tok)
    ctx = planner.encode_context(*_ctx(batch))
    before = [t.clone() for t in (*ctx.keys, *ctx.values, ctx.key_mask, ctx.next_pos)]
    assert ctx.next_pos.tolist() == (NZ + batch["instr_len"]).tolist()
    first = planner.extend(ctx, *_sem(batch))
    other = (batch["subtask"], batch["subtask_len"], batch["memory"], batch["memory_len"])  # a new S
    second = planner.extend(ctx, *other)
    after = [*ctx.keys, *ctx.values, ctx.key_mask, ctx.next_pos]
    assert all(torch.equal(x, y) for x, y in zip(before, after, strict=True))
    assert ctx.key_mask.shape == (3, NZ + batch["instr"].shape[1])
    fresh = planner.extend(planner.encode_context(*_ctx(batch)), *other)
    assert torch.equal(planner.decide(second)[0], planner.decide(fresh)[0])
    assert not torch.equal(planner.decide(first)[0], planner.decide(second)[0])
    expected = NZ + batch["instr_len"] + batch["memory_len"] + batch["subtask_len"]
    assert first.next_pos.tolist() == expected.tolist()


# -- attention masks -----------------------------------------------------------------------------------
@torch.no_grad()
def test_visual_tokens_are_bidirectional(tok, batch):
    planner = _make(tok, sharp=True)
    h, _ = planner.full_forward(*_ctx(batch))
    visual = batch["visual"].clone()
    visual[:, -1] = torch.randn(3, 32)  # not a constant shift, which the LayerNorms would remove
    h2, _ = planner.full_forward(visual, None, batch["instr"], batch["instr_len"])
    assert (h[:, 0] - h2[:, 0]).abs().amax(-1).min() > 1e-3  # the first visual token saw the last one


@torch.no_grad()
def test_text_is_causal(tok, batch):
    planner = _make(tok, sharp=True)
    j = 2  # an instruction position inside every row's length
    assert (batch["instr_len"] > j).all()
    h, _ = planner.full_forward(*_ctx(batch), _sem(batch))
    instr = batch["instr"].clone()
    instr[:, j] = tok.token_to_id("blue")
    h2, _ = planner.full_forward(batch["visual"], None, instr, batch["instr_len"], _sem(batch))
    assert torch.equal(h[:, : NZ + j], h2[:, : NZ + j])  # visual tokens and earlier instruction tokens
    assert not torch.equal(h[:, NZ + j], h2[:, NZ + j])
    assert not torch.equal(h[:, -1], h2[:, -1])  # later tokens do see it


@torch.no_grad()
def test_padding_changes_nothing(tok, batch):
    planner = _make(tok, sharp=True)
    noisy = dict(batch)
    for name in ("instr", "memory", "subtask"):
        ids = batch[name].clone()
        beyond = torch.arange(ids.shape[1])[None, :] >= batch[f"{name}_len"][:, None]
        ids[beyond] = torch.randint(3, len(tok), (int(beyond.sum()),))
        noisy[name] = ids
    visual_mask = torch.ones(3, NZ, dtype=torch.bool)
    visual_mask[1, 2] = False
    noisy["visual"] = batch["visual"].clone()
    noisy["visual"][1, 2] = 5.0 * torch.randn(32)  # a masked visual token
    outs = []
    for b in (batch, noisy):
        cache = planner.extend(
            planner.encode_context(b["visual"], visual_mask, b["instr"], b["instr_len"]), *_sem(b)
        )
        h, valid = planner.full_forward(
            b["visual"], visual_mask, b["instr"], b["instr_len"], _sem(b), queries=True
        )
        outs.append((planner.decide(cache), planner.queries(cache), planner.generate(cache), h[valid], valid))
    (dec, q, gen, h, valid), (dec2, q2, gen2, h2, valid2) = outs
    assert torch.equal(valid, valid2) and not valid.all()
    for x, y in [
        (dec[0], dec2[0]),
        (dec[1], dec2[1]),
        (q[0], q2[0]),
        (q[1], q2[1]),
        (gen[0], gen2[0]),
        (h, h2),
    ]:
        assert torch.equal(x, y)


@torch.no_grad()
def test_fully_masked_visual_row_is_finite(tok, batch):
    planner = _make(tok)
    mask = torch.ones(3, NZ, dtype=torch.bool)
    mask[0] = False
    cache = planner.extend(
        planner.encode_context(batch["visual"], mask, batch["instr"], batch["instr_len"]), *_sem(batch)
    )
    logits, _ = planner.decide(cache)
    assert torch.isfinite(logits).all() and all(torch.isfinite(k).all() for k in cache.keys)


# -- WORLD / ACTION queries ----------------------------------------------------------------------------
def test_world_queries_come_before_action_queries(tok, batch):
    planner = _make(tok)
    cache = _semantic_cache(planner, batch)
    with torch.no_grad():
        h_w, h_a = planner.queries(cache)
        planner.action_queries.add_(1.0)
        h_w2, h_a2 = planner.queries(cache)
        assert torch.equal(h_w, h_w2) and not torch.equal(h_a, h_a2)
        planner.action_queries.sub_(1.0)
        planner.world_queries.add_(1.0)
        h_w3, h_a3 = planner.queries(cache)
        assert not torch.equal(h_a, h_a3) and not torch.equal(h_w, h_w3)
        planner.world_queries.sub_(1.0)
    # App. A.1 / Sec. 5.1.1: a world loss gives exactly zero gradient to the ACTION queries.
    planner.zero_grad()
    h_w, h_a = planner.queries(_semantic_cache(planner, batch))
    h_w.square().sum().backward()
    assert planner.action_queries.grad is None or not planner.action_queries.grad.any()
    assert planner.world_queries.grad.abs().sum() > 0
    planner.zero_grad()
    h_w, h_a = planner.queries(_semantic_cache(planner, batch))
    h_a.square().sum().backward()
    assert planner.world_queries.grad.abs().sum() > 0 and planner.action_queries.grad.abs().sum() > 0


@torch.no_grad()
def test_shared_query_ablation(tok, batch):
    shared, separate = _make(tok, shared_query=True), _make(tok)
    h_w, h_a = shared.queries(_semantic_cache(shared, batch))
    assert h_w is h_a and h_a.shape == (3, 5, 32)
    assert shared.world_queries is None and shared.action_queries is None
    assert separate.num_parameters() - shared.num_parameters() == 4 * 32
    assert separate.num_parameters() == sum(p.numel() for p in separate.parameters())


# -- generation ----------------------------------------------------------------------------------------
@torch.no_grad()
def test_generate_rows_subset(tok, batch):
    planner = _make(tok)
    cache = _semantic_cache(planner, batch)
    ids, steps = planner.generate(cache)
    rows = torch.tensor([True, False, True])
    sub, sub_steps = planner.generate(cache, rows=rows)
    assert sub.shape[0] == 2 and torch.equal(sub_steps, steps[rows])
    assert (
        torch.equal(sub, ids[rows][:, : sub.shape[1]]) and (ids[rows][:, sub.shape[1] :] == tok.pad_id).all()
    )
    idx_ids, idx_steps = planner.generate(cache, rows=torch.tensor([2, 0]))
    assert torch.equal(idx_steps, steps[[2, 0]])
    assert torch.equal(idx_ids, ids[[2, 0]][:, : idx_ids.shape[1]])
    none_ids, none_steps = planner.generate(cache, rows=torch.zeros(3, dtype=torch.bool))
    assert none_ids.shape == (0, 0) and none_steps.shape == (0,)
    # the decision slot's cache from decide_step is reused as is and gives the same tokens
    _, _, slot_cache = planner.decide_step(cache)
    assert torch.equal(planner.generate(slot_cache)[0], ids)
    with pytest.raises(ValueError):
        planner.decide(slot_cache)


def test_trained_generation_stops_at_eos_and_respects_max_new_tokens(tok, batch):
    planner = _make(tok).train()
    texts = ["press the red button", "observe the order: red, blue"]
    target, target_len = _pad(tok, texts)
    b = {k: v[:2] for k, v in batch.items()}
    opt = torch.optim.Adam(planner.parameters(), lr=1e-2)
    losses = []
    for _ in range(150):
        logits = planner.teacher_forced_logits(_semantic_cache(planner, b), target, target_len)
        assert logits.shape == (2, target.shape[1] + 1, len(tok))
        loss = generation_loss(logits, target, target_len, tok.eos_id)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        if loss.item() < 1e-3:
            break
    assert losses[-1] < 0.05 < losses[0]
    planner.eval()
    with torch.no_grad():
        cache = _semantic_cache(planner, b)
        ids, steps = planner.generate(cache)
        assert tok.batch_decode(ids.tolist()) == [tok.decode(tok.encode(t)) for t in texts]
        assert steps.tolist() == (target_len + 1).tolist()  # stopped at eos, which is counted, not output
        for row in range(2):  # the cached decoding agrees with the naive one here too, eos included
            ref, ref_steps = _naive_greedy(planner, b, row, max_new=12)
            assert ids[row, : len(ref)].tolist() == ref and int(steps[row]) == ref_steps
        short, short_steps = planner.generate(cache, max_new_tokens=3)
        assert torch.equal(short, ids[:, :3]) and short_steps.tolist() == [3, 3]
        # teacher forcing on the greedy output predicts that output, then eos
        tf = planner.teacher_forced_logits(cache, ids, target_len).argmax(-1)
        for row in range(2):
            n = int(target_len[row])
            assert tf[row, :n].tolist() == ids[row, :n].tolist() and int(tf[row, n]) == tok.eos_id


def test_generation_loss_known_answers():
    vocab, eos = 6, 2
    target = torch.tensor([[4, 5, 0], [3, 0, 0]])
    target_len = torch.tensor([2, 1])
    labels = [[4, 5, eos], [3, eos]]
    perfect = torch.zeros(2, 4, vocab)
    for r, row in enumerate(labels):
        for j, label in enumerate(row):
            perfect[r, j, label] = 50.0
    assert generation_loss(perfect, target, target_len, eos) < 1e-6
    uniform = torch.zeros(2, 4, vocab)
    assert generation_loss(uniform, target, target_len, eos).item() == pytest.approx(math.log(vocab))
    garbage = perfect.clone()
    garbage[0, 3] = torch.randn(vocab) * 10  # beyond target_len + 1: ignored
    garbage[1, 2:] = torch.randn(2, vocab) * 10
    assert generation_loss(garbage, target, target_len, eos) < 1e-6
    a = 2.0  # one labelled position with logit a on the label: CE = log(e^a + V - 1) - a
    one = torch.zeros(1, 1, vocab)
    one[0, 0, eos] = a
    expected = math.log(math.exp(a) + vocab - 1) - a
    assert generation_loss(
        one, torch.zeros(1, 0, dtype=torch.long), torch.tensor([0]), eos
    ).item() == pytest.approx(expected)
    wrong = torch.zeros(1, 1, vocab)
    wrong[0, 0, 0] = a  # mass on a wrong token: CE = log(e^a + V - 1)
    assert generation_loss(
        wrong, torch.zeros(1, 0, dtype=torch.long), torch.tensor([0]), eos
    ).item() == pytest.approx(math.log(math.exp(a) + vocab - 1))


# -- decision head, determinism, limits ----------------------------------------------------------------
@torch.no_grad()
def test_decision_head_on_stored_features(tok, batch):
    planner = _make(tok)
    assert (KEEP, UPDATE) == (0, 1)
    cache_a = _semantic_cache(planner, batch)
    cache_b = planner.extend(
        planner.encode_context(*_ctx(batch)),
        batch["subtask"],
        batch["subtask_len"],
        batch["memory"],
        batch["memory_len"],
    )
    (la, fa), (lb, fb) = planner.decide(cache_a), planner.decide(cache_b)
    stored = torch.stack([fa, fb]).clone()  # [T=2, B, d_model] as a rollout buffer would keep them
    head = planner.decision_head
    assert isinstance(head, DecisionHead)
    torch.testing.assert_close(head(stored), torch.stack([la, lb]), atol=1e-6, rtol=1e-6)
    fresh = DecisionHead(32)
    fresh.load_state_dict(head.state_dict())
    torch.testing.assert_close(fresh(stored[0]), la, atol=1e-6, rtol=1e-6)


@torch.no_grad()
def test_determinism_with_fixed_seed(tok, batch):
    p1, p2, p3 = _make(tok, seed=7), _make(tok, seed=7), _make(tok, seed=8)
    s1, s2, s3 = p1.state_dict(), p2.state_dict(), p3.state_dict()
    assert all(torch.equal(s1[k], s2[k]) for k in s1)
    assert not all(torch.equal(s1[k], s3[k]) for k in s1)
    c1, c2 = _semantic_cache(p1, batch), _semantic_cache(p2, batch)
    assert torch.equal(p1.decide(c1)[0], p2.decide(c2)[0])
    g1, g2 = p1.generate(c1), p2.generate(c2)
    assert torch.equal(g1[0], g2[0]) and torch.equal(g1[1], g2[1])


@torch.no_grad()
def test_max_len_and_bad_calls_raise(tok, batch):
    torch.manual_seed(0)
    planner = Planner(_cfg(), len(tok), max_len=NZ + 6).eval()
    with pytest.raises(ValueError, match="max_len"):
        planner.extend(planner.encode_context(*_ctx(batch)), *_sem(batch))
    planner = _make(tok)
    cache = _semantic_cache(planner, batch)
    with pytest.raises(ValueError):
        planner.queries(planner.decide_step(cache)[2])
    with pytest.raises(ValueError):
        planner.generate(cache, max_new_tokens=0)
