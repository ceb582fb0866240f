"""Known-answer tests for the semantic-label data contract (cogwam_rl.labels, paper App. C)."""

from __future__ import annotations

import numpy as np
import pytest

from cogwam_rl.labels import (
    KEEP,
    MEMORY_NONE,
    SUBTASK_START,
    UPDATE,
    canonicalize,
    decision_labels,
    generation_target,
    memory_increment,
    memory_text,
    normalize,
    parse_generation,
    parse_memory_text,
)


def test_constants():
    assert (KEEP, UPDATE) == (0, 1)
    assert MEMORY_NONE == "None."
    assert SUBTASK_START == "<start>"
    assert normalize(SUBTASK_START) == SUBTASK_START


# -- normalize ---------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("  Left  arm: Press the RED button. ", "left arm: press the red button"),
        ("observe the order: red, blue, green.", "observe the order: red, blue, green"),
        ("a\tb\n  c", "a b c"),
        ("Done!?.", "done"),
        ("done . ; ", "done"),
        ("left arm:", "left arm"),
        ("...", ""),
        ("", ""),
        ("Straße", "strasse"),  # casefold, not lower
    ],
)
def test_normalize(text, expected):
    assert normalize(text) == expected


def test_normalize_is_idempotent():
    text = "  Right arm: take the BLUE block,  from the left arm ;. "
    assert normalize(normalize(text)) == normalize(text)


# -- memory text -------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("items", "text"),
    [
        ([], "None."),
        (["a"], "a."),
        (["a", "b"], "a. b."),
        (
            ["observe the order: red, blue, green", "left arm: press the red button"],
            "observe the order: red, blue, green. left arm: press the red button.",
        ),
        (["a", "a"], "a. a."),
    ],
)
def test_memory_text_round_trip(items, text):
    assert memory_text(items) == text
    assert parse_memory_text(text) == items


@pytest.mark.parametrize("item", ["", "a.", " a", "a. b", "None", "none"])
def test_memory_text_rejects_items_that_do_not_read_back(item):
    with pytest.raises(ValueError, match="memory item"):
        memory_text(["x", item])


@pytest.mark.parametrize("text", ["", ".", "a", "a. . b.", "a.. b.", "a.  b.", "None. a."])
def test_parse_memory_text_rejects_malformed(text):
    with pytest.raises(ValueError, match="memory text"):
        parse_memory_text(text)


# -- canonicalize ------------------------------------------------------------------------------------
def test_canonicalize_example():
    assert canonicalize([(2, 4, "a"), (6, 8, "b")], 10) == ["a"] * 4 + ["b"] * 6


def test_canonicalize_leading_gap_goes_to_the_first_span():
    assert canonicalize([(3, 5, "a")], 5) == ["a"] * 5


def test_canonicalize_internal_gap_goes_to_the_following_span():
    assert canonicalize([(0, 2, "a"), (4, 6, "b")], 6) == ["a", "a", "b", "b", "b", "b"]


def test_canonicalize_trailing_gap_goes_to_the_last_span():
    assert canonicalize([(0, 2, "a"), (2, 3, "b")], 6) == ["a", "a", "b", "b", "b", "b"]


def test_canonicalize_unsorted_and_exact_cover():
    spans = [(5, 8, "c"), (0, 2, "a"), (2, 5, "b")]
    assert canonicalize(spans, 8) == ["a"] * 2 + ["b"] * 3 + ["c"] * 3


@pytest.mark.parametrize(
    ("spans", "num_frames", "match"),
    [
        ([], 5, "at least one span"),
        ([(0, 3, "a"), (2, 5, "b")], 5, "overlap"),
        ([(0, 6, "a")], 5, "outside"),
        ([(-1, 2, "a")], 5, "outside"),
        ([(2, 2, "a")], 5, "empty"),
        ([(0, 1, "a")], 0, "num_frames"),
    ],
)
def test_canonicalize_errors(spans, num_frames, match):
    with pytest.raises(ValueError, match=match):
        canonicalize(spans, num_frames)


# -- memory increment --------------------------------------------------------------------------------
def test_memory_increment_keeps_a_repeated_sentence():
    assert memory_increment(["a"], ["a", "a"]) == ["a"]


@pytest.mark.parametrize(
    ("prev", "cur", "expected"),
    [
        ([], [], []),
        ([], ["a", "b"], ["a", "b"]),
        (["a"], ["a", "b"], ["b"]),
        (["a", "b"], ["a", "b"], []),
        (["Left arm: press the red button."], ["left arm: press the red button", "b"], ["b"]),  # N1 compare
        (["a", "b"], ["a"], []),  # shorter: nothing after the common prefix
        (["a", "b"], ["a", "c", "d"], ["c", "d"]),  # diverges: the rest after the common prefix
        (["x"], ["a"], ["a"]),
    ],
)
def test_memory_increment(prev, cur, expected):
    assert memory_increment(prev, cur) == expected


def test_memory_increment_returns_items_as_given():
    assert memory_increment([], ["Left Arm: Press"]) == ["Left Arm: Press"]


# -- decision labels ---------------------------------------------------------------------------------
def test_decision_labels_transition_at_frame_12():
    subtasks = ["a"] * 12 + ["b"] * 13
    memories = [[]] * 12 + [["a"]] * 13
    labels_, valid = decision_labels(subtasks, memories, offset=10)
    # frames 0..9: no reference frame (UPDATE, invalid); 10, 11: same as 0, 1; 12..21: frame t-10 still
    # had "a"; 22..24: frame t-10 >= 12 already had "b".
    expected = np.array([1] * 10 + [0, 0] + [1] * 10 + [0, 0, 0], dtype=np.int64)
    np.testing.assert_array_equal(labels_, expected)
    np.testing.assert_array_equal(valid, np.array([False] * 10 + [True] * 15))
    assert labels_.dtype == np.int64 and valid.dtype == bool
    assert labels_.shape == valid.shape == (25,)


def test_decision_labels_first_offset_frames_are_update_and_invalid():
    labels_, valid = decision_labels(["a"] * 8, [[]] * 8, offset=3)
    np.testing.assert_array_equal(labels_, [1, 1, 1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(valid, [False, False, False, True, True, True, True, True])


def test_decision_labels_shorter_than_offset():
    labels_, valid = decision_labels(["a"] * 4, [[]] * 4, offset=10)
    np.testing.assert_array_equal(labels_, [1, 1, 1, 1])
    assert not valid.any()
    labels_, valid = decision_labels([], [], offset=10)
    assert labels_.shape == valid.shape == (0,)


def test_decision_labels_memory_change_alone_is_update():
    memories = [[]] * 3 + [["a"]] * 3 + [["a", "a"]] * 2
    labels_, valid = decision_labels(["s"] * 8, memories, offset=2)
    np.testing.assert_array_equal(labels_, [1, 1, 0, 1, 1, 0, 1, 1])
    assert valid[2:].all() and not valid[:2].any()


def test_decision_labels_ignore_n1_differences():
    subtasks = ["Left arm: press the red button."] * 3 + ["left  arm: press the RED button"] * 3
    memories = [["Observe the order: red, blue"]] * 3 + [["observe the order: red, blue."]] * 3
    labels_, _ = decision_labels(subtasks, memories, offset=1)
    np.testing.assert_array_equal(labels_, [1, 0, 0, 0, 0, 0])


def test_decision_labels_errors():
    with pytest.raises(ValueError, match="memories"):
        decision_labels(["a", "b"], [[]], offset=1)
    with pytest.raises(ValueError, match="offset"):
        decision_labels(["a"], [[]], offset=0)


# -- generation target -------------------------------------------------------------------------------
def test_generation_target_known_answers():
    assert generation_target([], "left arm: pick up the red block") == (
        "Memory Add: none. Current Subtask: left arm: pick up the red block."
    )
    assert generation_target(["left arm: press the red button"], "right arm: press the blue button") == (
        "Memory Add: left arm: press the red button. Current Subtask: right arm: press the blue button."
    )
    assert generation_target(["a", "b"], SUBTASK_START) == "Memory Add: a. b. Current Subtask: <start>."


@pytest.mark.parametrize(
    ("increment", "subtask"),
    [
        ([], "press the buttons in the order shown on the panel"),
        (["observe the order: red, blue, green"], "left arm: press the red button"),
        (["left arm: press the red button", "right arm: press the blue button"], "all stages done"),
        (["a", "a"], "a"),
        ([], SUBTASK_START),
    ],
)
def test_generation_round_trip(increment, subtask):
    assert parse_generation(generation_target(increment, subtask)) == (increment, subtask)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "left arm: press the red button.",  # no markers
        "Memory Add: none.",  # no subtask marker
        "Current Subtask: a.",  # no memory marker
        "Memory Add: none. Current Subtask: .",  # empty subtask
        "Memory Add: none. Current Subtask: ",  # empty subtask
        "Memory Add: none. Current Subtask: a",  # truncated: no final period
        "Memory Add: Current Subtask: a.",  # empty memory part
        "Memory Add: a Current Subtask: b.",  # memory part without its period
        "Current Subtask: a. Memory Add: none.",  # wrong order
        "Memory Add: none. Current Subtask: a. Current Subtask: b.",  # repeated marker
    ],
)
def test_parse_generation_rejects(text):
    assert parse_generation(text) is None


def test_parse_generation_tolerates_surrounding_whitespace():
    assert parse_generation("  Memory Add: a. Current Subtask: b.\n") == (["a"], "b")


@pytest.mark.parametrize(
    ("increment", "subtask"),
    [([], ""), ([], "a."), ([], " a"), (["a."], "b"), (["Memory Add: x"], "b"), ([], "Current Subtask: x")],
)
def test_generation_target_rejects_what_would_not_parse(increment, subtask):
    with pytest.raises(ValueError):
        generation_target(increment, subtask)
