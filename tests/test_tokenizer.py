"""Tests of the word-level tokenizer (cogwam_rl.tokenizer): ids, round trips, versioned persistence."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cogwam_rl.labels import SUBTASK_START, generation_target, normalize, parse_generation
from cogwam_rl.tokenizer import SPECIAL_TOKENS, VERSION, Tokenizer, UnknownTokenError, pre_tokenize

CORPUS = [
    "press the buttons in the order shown on the panel",
    "observe the order: red, blue, green",
    "left arm: press the red button",
    "right arm: take the blue block from the left arm",
    "all stages done",
]


@pytest.fixture
def tok() -> Tokenizer:
    return Tokenizer.build(CORPUS)


def _canonical(text: str) -> str:
    return " ".join(text.split()).casefold()


# -- vocabulary --------------------------------------------------------------------------------------
def test_special_ids_are_fixed(tok):
    assert tok.tokens[:10] == (*SPECIAL_TOKENS, ".")
    assert tok.tokens[:9] == (
        "<pad>",
        "<bos>",
        "<eos>",
        "<sep>",
        "<unk>",
        "Memory Add:",
        "Current Subtask:",
        "none",
        "<start>",
    )
    ids = [tok.pad_id, tok.bos_id, tok.eos_id, tok.sep_id, tok.unk_id]
    ids += [tok.memory_add_id, tok.current_subtask_id, tok.none_id, tok.start_id]
    assert ids == list(range(9)) and tok.pad_id == 0
    assert [tok.tokens[i] for i in ids] == list(SPECIAL_TOKENS)
    assert tok.token_to_id("<start>") == tok.start_id and tok.id_to_token(tok.none_id) == "none"


def test_corpus_words_follow_sorted(tok):
    words = tok.tokens[10:]
    assert list(words) == sorted(words)
    assert {",", ":", "press", "arm", "red", "done"} <= set(words)
    assert len(tok) == len(tok.tokens) == 10 + len(words)
    assert len(set(tok.tokens)) == len(tok)


def test_ids_independent_of_corpus_order_and_duplicates():
    a = Tokenizer.build(CORPUS)
    b = Tokenizer.build([*reversed(CORPUS), CORPUS[0].upper()])
    assert a == b and a.tokens == b.tokens and a.hash == b.hash
    assert a != Tokenizer.build(CORPUS[:2])


def test_build_rejects_a_single_string():
    with pytest.raises(TypeError):
        Tokenizer.build("left arm: press the red button")


def test_constructor_checks_the_fixed_prefix():
    with pytest.raises(ValueError, match="must start with"):
        Tokenizer(["<pad>", "a"])
    with pytest.raises(ValueError, match="duplicated"):
        Tokenizer([*SPECIAL_TOKENS, ".", "a", "a"])


# -- pre-tokenisation --------------------------------------------------------------------------------
def test_pre_tokenize():
    assert pre_tokenize("  Observe the ORDER:  red,blue ") == [
        "observe",
        "the",
        "order",
        ":",
        "red",
        ",",
        "blue",
    ]
    assert pre_tokenize("MEMORY ADD: None. current subtask: <START>.") == [
        "Memory Add:",
        "none",
        ".",
        "Current Subtask:",
        "<start>",
        ".",
    ]


# -- encode / decode ---------------------------------------------------------------------------------
@pytest.mark.parametrize("text", CORPUS)
def test_round_trip_corpus(tok, text):
    decoded = tok.decode(tok.encode(text))
    assert decoded == _canonical(text)
    assert normalize(decoded) == normalize(text)


@pytest.mark.parametrize(
    "text",
    ["  Observe the Order:   red, blue, green. ", "LEFT  arm:\tpress the red button.", "ALL stages done."],
)
def test_round_trip_casefolds_and_collapses(tok, text):
    decoded = tok.decode(tok.encode(text))
    assert decoded == _canonical(text)
    assert normalize(decoded) == normalize(text)


def test_decode_attaches_punctuation(tok):
    ids = tok.encode("observe the order: red, blue, green.")
    assert tok.decode(ids) == "observe the order: red, blue, green."
    assert tok.decode([tok.token_to_id(","), tok.token_to_id("red")]) == ", red"


@pytest.mark.parametrize(
    ("increment", "subtask"),
    [
        ([], "press the buttons in the order shown on the panel"),
        (["observe the order: red, blue, green"], "left arm: press the red button"),
        (["left arm: press the red button", "left arm: press the red button"], "all stages done"),
        ([], SUBTASK_START),
    ],
)
def test_generation_target_round_trip(tok, increment, subtask):
    target = generation_target(increment, subtask)
    ids = tok.encode(target, add_bos=True, add_eos=True)
    assert ids[0] == tok.bos_id and ids[1] == tok.memory_add_id and ids[-1] == tok.eos_id
    assert tok.current_subtask_id in ids
    decoded = tok.decode(ids)
    assert decoded == target
    assert parse_generation(decoded) == (increment, subtask)


def test_none_and_start_are_special_tokens(tok):
    assert tok.encode("None. <start>") == [tok.none_id, tok.period_id, tok.start_id]
    assert tok.decode([tok.memory_add_id, tok.none_id, tok.period_id]) == "Memory Add: none."


def test_bos_eos_and_skip_special(tok):
    ids = tok.encode("all stages done", add_bos=True, add_eos=True)
    assert ids[0] == tok.bos_id and ids[-1] == tok.eos_id and len(ids) == 5
    assert tok.decode([*ids, tok.pad_id, tok.pad_id]) == "all stages done"
    assert tok.decode(ids, skip_special=False) == "<bos> all stages done <eos>"


def test_decode_accepts_arrays(tok):
    ids = np.asarray(tok.encode("left arm: press the red button"), dtype=np.int64)
    assert tok.decode(ids) == "left arm: press the red button"
    assert tok.batch_decode([ids, ids[:2]]) == ["left arm: press the red button", "left arm"]
    with pytest.raises(IndexError):
        tok.decode([len(tok)])


def test_unknown_word_error_names_word_and_text(tok):
    with pytest.raises(UnknownTokenError, match="'purple'") as info:
        tok.encode("press the Purple button")
    assert isinstance(info.value, ValueError)
    assert info.value.word == "purple" and info.value.text == "press the Purple button"
    assert "press the Purple button" in str(info.value)


def test_allow_unk_maps_to_unk(tok):
    ids = tok.encode("press the purple button", allow_unk=True)
    assert ids == [tok.token_to_id("press"), tok.token_to_id("the"), tok.unk_id, tok.token_to_id("button")]
    assert tok.decode(ids) == "press the <unk> button"


def test_unknown_words_are_what_encode_refuses(tok):
    assert tok.unknown_words(["Press the Purple button.", "press the teal button"]) == ["purple", "teal"]
    assert tok.unknown_words(CORPUS) == []
    with pytest.raises(TypeError, match="not one string"):
        tok.unknown_words("press the purple button")


# -- encode_padded -----------------------------------------------------------------------------------
def test_encode_padded(tok):
    ids, n = tok.encode_padded("all stages done", 8, add_eos=True)
    assert ids.dtype == np.int64 and ids.shape == (8,) and n == 4
    np.testing.assert_array_equal(ids[:n], tok.encode("all stages done", add_eos=True))
    assert (ids[n:] == tok.pad_id).all()
    exact, n = tok.encode_padded("all stages done", 3)
    assert n == 3 and exact.tolist() == tok.encode("all stages done")


def test_encode_padded_overflow(tok):
    text = "left arm: press the red button"
    with pytest.raises(ValueError, match=r"left arm: press the red button.*7 ids.*length 4"):
        tok.encode_padded(text, 4)
    ids, n = tok.encode_padded(text, 4, truncate=True)
    assert n == 4 and ids.tolist() == tok.encode(text)[:4]
    with pytest.raises(ValueError, match="length"):
        tok.encode_padded(text, -1)


# -- versioning and persistence ----------------------------------------------------------------------
def test_hash_and_version(tok):
    assert tok.version == VERSION == "cogwam-vocab-1"
    assert len(tok.hash) == 64 and int(tok.hash, 16) >= 0
    assert tok.hash != Tokenizer.build(CORPUS[:1]).hash


def test_save_load_round_trip(tok, tmp_path):
    path = tok.save(tmp_path / "sub" / "vocab.json")
    data = json.loads(path.read_text())
    assert set(data) == {"format", "version", "hash", "tokens"}
    assert data["version"] == VERSION and data["hash"] == tok.hash and data["tokens"] == list(tok.tokens)
    loaded = Tokenizer.load(path)
    assert loaded == tok and loaded.hash == tok.hash
    assert Tokenizer.from_dict(tok.to_dict()) == tok
    assert not list(tmp_path.glob("sub/*.tmp"))  # atomic write leaves no temporary file


def test_load_rejects_corrupted_hash(tok, tmp_path):
    data = tok.to_dict()
    data["tokens"][-1] = "tampered"
    path = tmp_path / "vocab.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="hash mismatch"):
        Tokenizer.load(path)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"format": "something-else"}, "format"),
        ({"version": "cogwam-vocab-999"}, "version"),
        ({"tokens": None}, "token list"),
    ],
)
def test_from_dict_rejects_unknown_format(tok, change, match):
    with pytest.raises(ValueError, match=match):
        Tokenizer.from_dict({**tok.to_dict(), **change})


def test_load_rejects_invalid_json(tmp_path):
    path = tmp_path / "vocab.json"
    path.write_text("{not json")
    with pytest.raises(ValueError, match="not a valid tokenizer file"):
        Tokenizer.load(path)


# -- extend ------------------------------------------------------------------------------------------
def test_extend_keeps_existing_ids(tok):
    new_texts = ["right arm: put the yellow block on the green pad", "left arm: press the red button"]
    bigger = tok.extend(new_texts)
    assert bigger is not tok and len(bigger) > len(tok)
    assert bigger.tokens[: len(tok)] == tok.tokens
    added = bigger.tokens[len(tok) :]
    assert list(added) == sorted(added) and {"yellow", "put", "pad"} <= set(added)
    assert "green" not in added  # already known
    for text in CORPUS:
        assert bigger.encode(text) == tok.encode(text)
    assert bigger.decode(bigger.encode(new_texts[0])) == new_texts[0]
    assert tok.extend(CORPUS) == tok  # nothing new: same vocabulary
    with pytest.raises(UnknownTokenError):
        tok.encode(new_texts[0])  # the original is unchanged
