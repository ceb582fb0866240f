"""Semantic labels: the official CogWAM data contract for memory, subtask and decision targets (paper App. C).

The planner keeps two pieces of language state: a *memory* (the ordered list of completed stage sentences)
and a *subtask* (the stage being worked on). Training needs, per frame:

* a canonical subtask label with no gaps (:func:`canonicalize` turns annotated spans into one label per
  frame; a frame between two annotated spans already belongs to the stage being worked towards);
* a binary decision label, UPDATE or KEEP, saying whether the planner should regenerate its language
  state at that frame (:func:`decision_labels`). The planner runs with a lag of ``offset`` frames, so the
  label at frame ``t`` compares the state with frame ``t - offset``; the first ``offset`` frames have no
  such reference, are labelled UPDATE (the planner must produce a first state) and are masked out;
* the text generated on UPDATE (:func:`generation_target`): the memory *increment* since the last update
  plus the new subtask, in a fixed template that :func:`parse_generation` inverts.

All comparisons go through :func:`normalize` ("N1"), so casing, spacing and trailing punctuation never
create spurious UPDATE labels. Memory sentences and subtasks may contain ``:`` and ``,`` (``"observe the
order: red, blue, green"``), so the generation template is split on its exact markers, never on ``:``.
"""

from __future__ import annotations

import numpy as np

KEEP = 0
"""Decision label: the language state still holds; the planner keeps it."""
UPDATE = 1
"""Decision label: the language state changed (or there is none yet); the planner regenerates it."""
MEMORY_NONE = "None."
"""The memory text of an empty memory (official contract)."""
SUBTASK_START = "<start>"
"""The subtask before anything was planned (after a reset): an explicit empty marker, never a real stage."""
MEMORY_ADD_MARKER = "Memory Add:"
"""Opens the memory increment in a generation target."""
CURRENT_SUBTASK_MARKER = "Current Subtask:"
"""Opens the subtask in a generation target."""
INCREMENT_NONE = "none"
"""Written (followed by ``.``) in a generation target when nothing was added to the memory."""

_TRAILING = ".;,:!? "
_MARKERS = (MEMORY_ADD_MARKER, CURRENT_SUBTASK_MARKER)


def normalize(text: str) -> str:
    """N1 normalisation: the form in which labels are compared.

    Collapses runs of whitespace to one space, strips the ends, casefolds, then strips trailing
    ``.;,:!?`` characters (and whitespace between them) repeatedly. Internal punctuation is kept.

    Args:
        text: any label text.

    Returns:
        The normalised text, e.g. ``"  Left  arm: Press the RED button. "`` -> ``"left arm: press the red
        button"``.
    """
    return " ".join(text.split()).casefold().rstrip(_TRAILING)


def _check_item(item: str) -> None:
    if not isinstance(item, str) or not item:
        raise ValueError(f"memory item {item!r} must be a non-empty string")
    if item != item.strip():
        raise ValueError(f"memory item {item!r} has leading or trailing whitespace")
    if item.endswith("."):
        raise ValueError(f"memory item {item!r} ends with '.': items are joined as '. '.join(items) + '.'")
    if ". " in item:
        raise ValueError(f"memory item {item!r} contains '. ', the item separator of the memory text")
    if item.casefold() == INCREMENT_NONE:
        raise ValueError(f"memory item {item!r} would be read back as the empty memory")


def memory_text(items: list[str]) -> str:
    """The memory as text (official contract): ``". ".join(items) + "."``, or ``"None."`` when empty.

    Args:
        items: completed stage sentences in completion order, used as given.

    Returns:
        The memory text, e.g. ``["a", "b"]`` -> ``"a. b."``.

    Raises:
        ValueError: if an item could not be read back by :func:`parse_memory_text`: empty, with surrounding
            whitespace, ending with ``.``, containing ``". "``, or equal to ``"none"`` (any case).
    """
    if not items:
        return MEMORY_NONE
    for item in items:
        _check_item(item)
    return ". ".join(items) + "."


def parse_memory_text(text: str) -> list[str]:
    """Inverse of :func:`memory_text`: ``"None."`` (any case) -> ``[]``, ``"a. b."`` -> ``["a", "b"]``.

    Args:
        text: a memory text; surrounding whitespace is ignored.

    Returns:
        The memory items.

    Raises:
        ValueError: if the text is not an output of :func:`memory_text` (no final ``.``, or an item that
            :func:`memory_text` would reject).
    """
    text = text.strip()
    if normalize(text) == normalize(MEMORY_NONE):  # also the casefolded "none." a tokenizer decodes
        return []
    if not text.endswith("."):
        raise ValueError(f"memory text {text!r} is neither {MEMORY_NONE!r} nor items ending with '.'")
    items = text[:-1].split(". ")
    try:
        for item in items:
            _check_item(item)
    except ValueError as err:
        raise ValueError(f"memory text {text!r}: {err}") from err
    return items


def canonicalize(spans: list[tuple[int, int, str]], num_frames: int) -> list[str]:
    """Labelled spans -> one label per frame with no gaps.

    Frames before the first span and between two spans belong to the FOLLOWING span (they are spent
    working towards it); frames after the last span belong to the LAST span.

    Args:
        spans: right-open ``(start, end, label)`` spans covering frames ``start..end-1``, in any order.
        num_frames: episode length ``T``.

    Returns:
        ``T`` labels, e.g. ``canonicalize([(2, 4, "a"), (6, 8, "b")], 10)`` -> 4 x ``"a"`` then 6 x ``"b"``.

    Raises:
        ValueError: on no spans, an empty span, a span outside ``[0, num_frames)``, or overlapping spans.
    """
    if num_frames < 1:
        raise ValueError(f"num_frames must be >= 1, got {num_frames}")
    if not spans:
        raise ValueError("canonicalize needs at least one span, got none")
    ordered = sorted(spans, key=lambda span: span[0])
    for start, end, label in ordered:
        if start >= end:
            raise ValueError(f"span ({start}, {end}, {label!r}) is empty (spans are right-open)")
        if start < 0 or end > num_frames:
            raise ValueError(f"span ({start}, {end}, {label!r}) lies outside [0, {num_frames})")
    for (s0, e0, l0), (s1, e1, l1) in zip(ordered, ordered[1:], strict=False):
        if s1 < e0:
            raise ValueError(f"spans ({s0}, {e0}, {l0!r}) and ({s1}, {e1}, {l1!r}) overlap")
    frames: list[str] = []
    for _, end, label in ordered:
        frames += [label] * (end - len(frames))  # absorbs the gap before the span
    frames += [ordered[-1][2]] * (num_frames - len(frames))  # trailing gap
    return frames


def memory_increment(prev_items: list[str], cur_items: list[str]) -> list[str]:
    """What was added to the memory between two states, compared position by position.

    The longest common prefix of the two lists (items compared after :func:`normalize`) is dropped and the
    rest of ``cur_items`` is returned, so completing the same sentence a second time is an increment:
    ``memory_increment(["a"], ["a", "a"]) == ["a"]``.

    The memory only grows in a well-formed episode. If ``cur_items`` is shorter than ``prev_items`` or
    diverges from it before its end, the items of ``cur_items`` after the common prefix are still returned
    (possibly none); callers that must detect such a rewrite compare the prefix length themselves.

    Args:
        prev_items: memory at the previous update.
        cur_items: memory now.

    Returns:
        The items of ``cur_items`` after the common prefix, as given (not normalised).
    """
    k = 0
    while k < min(len(prev_items), len(cur_items)) and normalize(prev_items[k]) == normalize(cur_items[k]):
        k += 1
    return list(cur_items[k:])


def _memory_key(items: list[str]) -> str:
    return memory_text([normalize(item) for item in items])


def decision_labels(
    subtasks: list[str], memories: list[list[str]], offset: int = 10
) -> tuple[np.ndarray, np.ndarray]:
    """Per-frame UPDATE/KEEP labels for the planner running ``offset`` frames behind (paper App. C).

    Frame ``t`` is UPDATE when ``t < offset`` (no reference frame yet), or when its N1-normalised subtask
    or memory (items normalised, then joined by :func:`memory_text`) differs from frame ``t - offset``;
    otherwise KEEP. A change at frame ``c`` therefore gives UPDATE at frames ``c .. c + offset - 1``.

    Args:
        subtasks: subtask text per frame.
        memories: list of completed items per frame.
        offset: lag between a frame and its reference frame, >= 1.

    Returns:
        ``(labels, valid)``, both of shape ``[T]``: ``labels`` int64 (UPDATE=1, KEEP=0); ``valid`` bool,
        False for ``t < offset`` (no reference frame: excluded from the loss).

    Raises:
        ValueError: if the two lists differ in length, ``offset < 1``, or a memory item is malformed.
    """
    if len(subtasks) != len(memories):
        raise ValueError(f"got {len(subtasks)} subtasks but {len(memories)} memories: one of each per frame")
    if offset < 1:
        raise ValueError(f"offset must be >= 1, got {offset}")
    keys = [(normalize(s), _memory_key(m)) for s, m in zip(subtasks, memories, strict=True)]
    t = len(keys)
    labels = np.full(t, UPDATE, dtype=np.int64)
    valid = np.zeros(t, dtype=bool)
    for i in range(offset, t):
        labels[i] = UPDATE if keys[i] != keys[i - offset] else KEEP
        valid[i] = True
    return labels, valid


def relabel(
    carried_memory: list[str], carried_subtask: str, memory: list[str], subtask: str
) -> tuple[int, str]:
    """DAgger labels at a decision point the policy visited with its own carried state.

    The decision is UPDATE when the carried state (``carried_memory``, ``carried_subtask``) differs from the
    env's true state (``memory``, ``subtask``) after N1 normalisation, else KEEP; the generation target
    goes from the carried memory to the true one (:func:`memory_increment`) and names the true subtask. With
    the carried state equal to the true state one replanning interval earlier, this is
    :func:`decision_labels` at ``offset`` = the interval (tested on scripted trajectories).

    Returns:
        ``(decision, generation target text)``.
    """
    stale = (normalize(carried_subtask), _memory_key(carried_memory)) != (
        normalize(subtask),
        _memory_key(memory),
    )
    return (UPDATE if stale else KEEP), generation_target(memory_increment(carried_memory, memory), subtask)


def generation_target(increment: list[str], subtask: str) -> str:
    """The text the planner generates on UPDATE.

    ``"Memory Add: " + ("none." if not increment else memory_text(increment)) + " Current Subtask: " +
    subtask + "."``, e.g. ``"Memory Add: left arm: press the red button. Current Subtask: right arm: press
    the blue button."``.

    Args:
        increment: memory items added since the previous update (see :func:`memory_increment`).
        subtask: the current subtask, without a trailing period.

    Returns:
        The generation target; :func:`parse_generation` inverts it.

    Raises:
        ValueError: if an item is malformed (see :func:`memory_text`), the subtask is empty, has surrounding
            whitespace or ends with ``.``, or either contains a marker.
    """
    if not subtask or subtask != subtask.strip() or subtask.endswith("."):
        raise ValueError(f"subtask {subtask!r} must be non-empty, stripped and not end with '.'")
    for text in [*increment, subtask]:
        if any(marker in text for marker in _MARKERS):
            raise ValueError(f"text {text!r} contains a generation marker {_MARKERS}")
    memory = memory_text(increment) if increment else INCREMENT_NONE + "."
    return f"{MEMORY_ADD_MARKER} {memory} {CURRENT_SUBTASK_MARKER} {subtask}."


def parse_generation(text: str) -> tuple[list[str], str] | None:
    """Inverse of :func:`generation_target`: ``(increment, subtask)``, or None when the text does not parse.

    The text is split on the exact (case-sensitive) markers ``"Memory Add:"`` and ``"Current Subtask:"``,
    never on ``:``. It does not parse when it does not start with ``"Memory Add:"``, either marker is
    missing or repeated, the memory part is empty or not ``"none."`` / a memory text, or the subtask is
    empty or lacks its final ``.`` (a truncated generation).

    Args:
        text: a generated text, e.g. a decoded planner output.

    Returns:
        ``(increment items, subtask)`` or None.
    """
    text = text.strip()
    if not text.startswith(MEMORY_ADD_MARKER) or any(text.count(marker) != 1 for marker in _MARKERS):
        return None
    memory, _, subtask = text[len(MEMORY_ADD_MARKER) :].partition(CURRENT_SUBTASK_MARKER)
    memory, subtask = memory.strip(), subtask.strip()
    if not subtask.endswith(".") or not subtask[:-1].strip():
        return None
    if memory.casefold() == INCREMENT_NONE + ".":
        return [], subtask[:-1].strip()
    try:
        items = parse_memory_text(memory)
    except ValueError:
        return None
    return (items, subtask[:-1].strip()) if items else None
