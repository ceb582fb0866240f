"""Word-level tokenizer over the suite's closed vocabulary, with a versioned, hash-checked token list.

The planner only ever reads and writes a closed language: task instructions, stage sentences, and the
generation template of paper App. C (``"Memory Add: ... Current Subtask: ..."``, see
:mod:`cogwam_rl.labels`). A word-level vocabulary built over that corpus is small, exact and needs no
trained sub-word model. Three rules keep token ids stable, because a trained model is only valid for the
ids it was trained with:

* ids are deterministic: fixed special tokens first, then ``"."``, then the corpus words sorted, so
  building twice from the same texts in any order gives identical ids;
* :meth:`Tokenizer.extend` appends new words at the END, so adding a task never shifts existing ids;
* the saved file carries a format version and the sha256 of its token list, checked on load.

Pre-tokenisation casefolds and collapses whitespace like :func:`cogwam_rl.labels.normalize` but keeps
punctuation: ``. , : ; ! ?`` are separate tokens, the two template markers (matched case-insensitively)
and ``<...>`` specials are single tokens, and the word ``none`` is the special ``"none"`` token.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .atomic import write_json_atomic
from .labels import CURRENT_SUBTASK_MARKER, INCREMENT_NONE, MEMORY_ADD_MARKER, SUBTASK_START

FORMAT = "cogwam-rl/word-tokenizer"
"""The ``format`` field of a saved tokenizer."""
VERSION = "cogwam-vocab-1"
"""The format version written by :meth:`Tokenizer.save`."""
KNOWN_VERSIONS = (VERSION,)

SPECIAL_TOKENS = (
    "<pad>",
    "<bos>",
    "<eos>",
    "<sep>",
    "<unk>",
    MEMORY_ADD_MARKER,
    CURRENT_SUBTASK_MARKER,
    INCREMENT_NONE,
    SUBTASK_START,
)
"""Fixed first tokens of every vocabulary (``<pad>`` is id 0), followed by ``"."``."""
PUNCTUATION = ".,:;!?"
"""Characters that are tokens of their own and attach to the previous token when decoding."""

_FIXED = (*SPECIAL_TOKENS, ".")
_SKIPPED = frozenset({"<pad>", "<bos>", "<eos>"})
_PUNCT_TOKENS = frozenset(PUNCTUATION)
_MARKER_TOKENS = {marker.casefold(): marker for marker in (MEMORY_ADD_MARKER, CURRENT_SUBTASK_MARKER)}
_PATTERN = re.compile(
    "|".join(
        [
            *(re.escape(marker) for marker in _MARKER_TOKENS),  # the markers, before ':' splits them
            r"<[^<>\s]+>",  # specials such as <start>
            f"[{re.escape(PUNCTUATION)}]",
            f"[^\\s{re.escape(PUNCTUATION)}]+",  # words
        ]
    )
)


class UnknownTokenError(ValueError):
    """A word of the text is not in the vocabulary.

    Attributes:
        word: the unknown (pre-tokenised, casefolded) word.
        text: the text being encoded.
    """

    def __init__(self, word: str, text: str) -> None:
        super().__init__(
            f"unknown word {word!r} in text {text!r}: build the tokenizer over a corpus that contains it "
            "(or Tokenizer.extend it), or encode with allow_unk=True"
        )
        self.word = word
        self.text = text


def pre_tokenize(text: str) -> list[str]:
    """Splits a text into vocabulary-space tokens (casefolded, markers in their canonical spelling).

    Args:
        text: any text.

    Returns:
        The tokens, e.g. ``"Left arm: press"`` -> ``["left", "arm", ":", "press"]``.
    """
    text = " ".join(text.split()).casefold()
    return [_MARKER_TOKENS.get(token, token) for token in _PATTERN.findall(text)]


def _hash(tokens: Sequence[str]) -> str:
    payload = json.dumps(list(tokens), ensure_ascii=True, separators=(",", ":"))
    return hashlib.sha256(payload.encode("utf-8")).hexdigest()


def _new_words(texts: Iterable[str], known: Iterable[str]) -> list[str]:
    if isinstance(texts, str):
        raise TypeError("texts must be an iterable of texts, not one string")
    known = set(known)
    return sorted({token for text in texts for token in pre_tokenize(text)} - known)


class Tokenizer:
    """Word-level tokenizer with fixed special ids and a hash-identified vocabulary.

    Build one with :meth:`build` (or :meth:`load`); the constructor takes a complete token list and checks
    that it starts with :data:`SPECIAL_TOKENS` and ``"."``.

    Args:
        tokens: the vocabulary, id ``i`` being ``tokens[i]``.

    Raises:
        ValueError: if the fixed tokens are not the prefix, or tokens are duplicated or not strings.
    """

    pad_id = 0
    bos_id = 1
    eos_id = 2
    sep_id = 3
    unk_id = 4
    memory_add_id = 5
    current_subtask_id = 6
    none_id = 7
    start_id = 8
    period_id = 9

    def __init__(self, tokens: Sequence[str]) -> None:
        tokens = tuple(tokens)
        if not all(isinstance(token, str) and token for token in tokens):
            raise ValueError("every token must be a non-empty string")
        if tokens[: len(_FIXED)] != _FIXED:
            raise ValueError(
                f"a vocabulary must start with {list(_FIXED)}, got {list(tokens[: len(_FIXED)])}"
            )
        if len(set(tokens)) != len(tokens):
            duplicated = sorted({token for token in tokens if tokens.count(token) > 1})
            raise ValueError(f"duplicated tokens in the vocabulary: {duplicated}")
        self._tokens = tokens
        self._ids = {token: i for i, token in enumerate(tokens)}
        self._hash = _hash(tokens)

    # -- construction ------------------------------------------------------------------------------
    @classmethod
    def build(cls, texts: Iterable[str]) -> Tokenizer:
        """A tokenizer over a corpus: the fixed tokens, then every other corpus token sorted.

        Args:
            texts: the corpus (e.g. the suite's instruction and stage texts); order does not matter.

        Returns:
            The tokenizer.
        """
        return cls([*_FIXED, *_new_words(texts, _FIXED)])

    def extend(self, texts: Iterable[str]) -> Tokenizer:
        """A NEW tokenizer with the words of ``texts`` that are missing appended, sorted, at the end.

        Existing ids never change, so a model trained with this tokenizer stays valid.

        Args:
            texts: additional texts (e.g. of a new task).

        Returns:
            The extended tokenizer (equal to this one when nothing is new).
        """
        return type(self)([*self._tokens, *_new_words(texts, self._tokens)])

    # -- vocabulary --------------------------------------------------------------------------------
    @property
    def tokens(self) -> tuple[str, ...]:
        """The vocabulary: id ``i`` is ``tokens[i]``."""
        return self._tokens

    @property
    def version(self) -> str:
        """The format version of the vocabulary file."""
        return VERSION

    @property
    def hash(self) -> str:
        """sha256 hex of the compact JSON encoding of the token list: identifies the vocabulary."""
        return self._hash

    def __len__(self) -> int:
        return len(self._tokens)

    def unknown_words(self, texts: Iterable[str]) -> list[str]:
        """The words of ``texts`` that this vocabulary lacks (pre-tokenised, casefolded, sorted): what
        :meth:`encode` would refuse. Empty when every text encodes."""
        return _new_words(texts, self._tokens)

    def __contains__(self, token: object) -> bool:
        return token in self._ids

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Tokenizer):
            return NotImplemented
        return self._tokens == other._tokens

    def __hash__(self) -> int:
        return hash(self._tokens)

    def __repr__(self) -> str:
        return f"Tokenizer(size={len(self)}, hash={self._hash[:12]})"

    def token_to_id(self, token: str) -> int:
        """The id of a vocabulary token (``KeyError`` if absent)."""
        return self._ids[token]

    def id_to_token(self, token_id: int) -> str:
        """The token of an id (``IndexError`` if out of range)."""
        if not 0 <= token_id < len(self._tokens):
            raise IndexError(f"token id {token_id} outside the vocabulary [0, {len(self._tokens)})")
        return self._tokens[token_id]

    # -- encoding ----------------------------------------------------------------------------------
    def encode(
        self, text: str, *, add_bos: bool = False, add_eos: bool = False, allow_unk: bool = False
    ) -> list[int]:
        """Text -> token ids.

        Args:
            text: the text.
            add_bos: prepend ``<bos>``.
            add_eos: append ``<eos>``.
            allow_unk: map unknown words to ``<unk>`` instead of raising.

        Returns:
            The ids.

        Raises:
            UnknownTokenError: on a word outside the vocabulary, unless ``allow_unk``.
        """
        ids = [self.bos_id] if add_bos else []
        for token in pre_tokenize(text):
            token_id = self._ids.get(token)
            if token_id is None:
                if not allow_unk:
                    raise UnknownTokenError(token, text)
                token_id = self.unk_id
            ids.append(token_id)
        if add_eos:
            ids.append(self.eos_id)
        return ids

    def encode_padded(
        self, text: str, length: int, *, truncate: bool = False, **kwargs: bool
    ) -> tuple[np.ndarray, int]:
        """Text -> exactly ``length`` ids, padded with ``<pad>``.

        Args:
            text: the text.
            length: the padded length.
            truncate: cut an encoding longer than ``length`` (an ``<eos>`` may be cut too) instead of
                raising.
            **kwargs: ``add_bos``, ``add_eos``, ``allow_unk`` as for :meth:`encode`.

        Returns:
            ``(ids, n)``: int64 array of shape ``[length]`` and the number of real (non-pad) ids.

        Raises:
            ValueError: if the encoding is longer than ``length`` and not ``truncate``, or ``length < 0``.
        """
        if length < 0:
            raise ValueError(f"length must be >= 0, got {length}")
        ids = self.encode(text, **kwargs)
        if len(ids) > length:
            if not truncate:
                raise ValueError(f"text {text!r} encodes to {len(ids)} ids, more than length {length}")
            ids = ids[:length]
        out = np.full(length, self.pad_id, dtype=np.int64)
        out[: len(ids)] = ids
        return out, len(ids)

    # -- decoding ----------------------------------------------------------------------------------
    def decode(self, ids: Iterable[int], *, skip_special: bool = True) -> str:
        """Token ids -> text: tokens joined by spaces, punctuation attached to the previous token.

        Args:
            ids: token ids (a list, numpy array or 1-D tensor).
            skip_special: drop ``<pad>``, ``<bos>`` and ``<eos>``. The markers, ``none``, ``<start>``,
                ``<sep>`` and ``<unk>`` are always written as text.

        Returns:
            The text: for a corpus text with canonical spacing (punctuation attached to the word before it
            and followed by a space), its casefolded, whitespace-collapsed form.

        Raises:
            IndexError: on an id outside the vocabulary.
        """
        text = ""
        for token_id in ids:
            token = self.id_to_token(int(token_id))
            if skip_special and token in _SKIPPED:
                continue
            text += token if (token in _PUNCT_TOKENS or not text) else " " + token
        return text

    def batch_decode(self, batch: Iterable[Iterable[int]], *, skip_special: bool = True) -> list[str]:
        """:meth:`decode` over a batch (e.g. rows of a ``[B, L]`` array)."""
        return [self.decode(ids, skip_special=skip_special) for ids in batch]

    # -- persistence -------------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """The saved form: ``{"format", "version", "hash", "tokens"}``."""
        return {"format": FORMAT, "version": VERSION, "hash": self._hash, "tokens": list(self._tokens)}

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Tokenizer:
        """Inverse of :meth:`to_dict`, checking format, version and hash.

        Args:
            data: the saved form.

        Returns:
            The tokenizer.

        Raises:
            ValueError: on an unknown format or version, a hash that does not match the tokens, or a
                malformed token list.
        """
        if not isinstance(data, dict) or data.get("format") != FORMAT:
            found = data.get("format") if isinstance(data, dict) else type(data).__name__
            raise ValueError(f"not a saved tokenizer: format {found!r}, expected {FORMAT!r}")
        if data.get("version") not in KNOWN_VERSIONS:
            raise ValueError(
                f"unknown tokenizer version {data.get('version')!r}; known: {list(KNOWN_VERSIONS)}"
            )
        tokens = data.get("tokens")
        if not isinstance(tokens, list):
            raise ValueError(f"saved tokenizer has no token list (got {type(tokens).__name__})")
        if _hash(tokens) != data.get("hash"):
            raise ValueError(
                f"tokenizer hash mismatch: the file says {data.get('hash')!r} but its tokens hash to "
                f"{_hash(tokens)!r}; the vocabulary was edited or corrupted"
            )
        return cls(tokens)

    def save(self, path: str | os.PathLike) -> Path:
        """Writes :meth:`to_dict` as JSON, atomically.

        Args:
            path: the file to write (folders are created).

        Returns:
            The path written.
        """
        return write_json_atomic(path, self.to_dict())

    @classmethod
    def load(cls, path: str | os.PathLike) -> Tokenizer:
        """Reads a file written by :meth:`save`, checking format, version and hash.

        Args:
            path: the file.

        Returns:
            The tokenizer.

        Raises:
            ValueError: if the file is not valid JSON or fails the checks of :meth:`from_dict`.
        """
        path = Path(path)
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except json.JSONDecodeError as err:
            raise ValueError(f"{path} is not a valid tokenizer file: {err}") from err
        try:
            return cls.from_dict(data)
        except ValueError as err:
            raise ValueError(f"{path}: {err}") from err
