"""Command text → `Query`: canonical words placed into the case features, typos forgiven.

The rules live in `cases/synonyms.toml` (its header lists the pipeline); this module is the
pipeline. Every word ends up either in a feature, dropped as filler, or in `Query.unknown`, so
a command the robot half understood says so instead of silently losing words.
"""

from __future__ import annotations

import re

from rapidfuzz import fuzz, process

from btcbr.casebase.features import Schema, load_schema
from btcbr.casebase.query import Query
from btcbr.casebase.vocabulary import Vocabulary, load_vocabulary, words_of
from btcbr.core.errors import CommandError

_CLOCK = re.compile(r"^([01]?\d|2[0-3]):([0-5]\d)$")
_HOUR = re.compile(r"^(1[0-2]|0?\d)(am|pm)?$")
_DROPPED = ""  # the canonical form of a filler word found by fuzzy matching
_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")  # not tab, CR, LF
MAX_COMMAND = 500  # characters: a spoken household command is a sentence or two


def check_command(text: str) -> str:
    """The command as given, or `CommandError` when it cannot be a spoken command: empty, longer
    than `MAX_COMMAND` characters, over several lines, or holding control characters (ESC …)."""
    if not text.strip():
        raise CommandError("the command is empty", 'say what to do, e.g. "Bring me a coke"')
    if len(text) > MAX_COMMAND:
        raise CommandError(f"the command is {len(text)} characters long (at most {MAX_COMMAND})",
                           'say one task in a sentence, e.g. "Bring me a coke"')
    if "\n" in text.strip() or "\r" in text.strip():
        raise CommandError("the command spans several lines", "give it as one line")
    bad = _CONTROL.search(text)
    if bad is not None:
        raise CommandError(f"the command holds a control character (U+{ord(bad.group()):04X})",
                           "type the command as plain text")
    return text


def parse(text: str, vocabulary: Vocabulary | None = None, schema: Schema | None = None) -> Query:
    """Parse one command. Never raises on odd text: what it cannot place is in `unknown`."""
    vocab = vocabulary or load_vocabulary()
    schema = schema or load_schema()
    tokens, time = _take_time(words_of(text), vocab)
    tokens = _rewrite_phrases(tokens, vocab)
    placed: list[tuple[str, str]] = []  # (canonical, as written)
    unknown: list[str] = []
    for token in tokens:
        if token in vocab.drop:
            continue
        word = _canonical(token, vocab)
        if word is None:
            word = _fuzzy(token, vocab, schema)
        if word is None:
            unknown.append(token)
        elif word != _DROPPED:
            placed.append((word, token))
    return _assign(text, placed, unknown, time, vocab)


def _take_time(tokens: list[str], vocab: Vocabulary) -> tuple[list[str], str]:
    """Pull a clock time ('18:00', 'at 6 pm', '7am') or a named time ('evening') out."""
    times = vocab.times
    rest, found = [], ""
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ""
        if not found and (m := _CLOCK.match(tok)):
            found = f"{int(m.group(1)):02d}:{m.group(2)}"
        elif not found and (m := _HOUR.match(tok)) and (m.group(2) or nxt in ("am", "pm")
                                                         or nxt == "o"):
            hour = int(m.group(1)) % 12
            suffix = m.group(2) or (nxt if nxt in ("am", "pm") else "")
            if suffix == "pm":
                hour += 12
            found = f"{hour:02d}:00"
            if not m.group(2) and nxt in ("am", "pm", "o"):
                i += 1
                if nxt == "o" and i + 1 < len(tokens) and tokens[i + 1] == "clock":
                    i += 1
        elif not found and tok in times:
            found = times[tok]
        else:
            rest.append(tok)
        i += 1
    return rest, found


def _rewrite_phrases(tokens: list[str], vocab: Vocabulary) -> list[str]:
    """Replace the longest phrase at each position; dropped words may sit inside a phrase."""
    out: list[str] = []
    i = 0
    while i < len(tokens):
        for key, value in vocab.phrases:
            end = _match_at(tokens, i, key, vocab)
            if end:
                out.extend(value)
                i = end
                break
        else:
            out.append(tokens[i])
            i += 1
    return out


def _match_at(tokens: list[str], i: int, key: tuple[str, ...], vocab: Vocabulary) -> int:
    """End index when `key` matches at `i` (dropped words may come between its words), else 0."""
    if tokens[i] != key[0]:
        return 0
    j = i + 1
    for word in key[1:]:
        while j < len(tokens) and tokens[j] != word and tokens[j] in vocab.drop:
            j += 1
        if j >= len(tokens) or tokens[j] != word:
            return 0
        j += 1
    return j


def _canonical(token: str, vocab: Vocabulary) -> str | None:
    """Exact word, alias, or a plural of one; None when the vocabulary does not know it."""
    known = vocab.known
    candidates = [token]
    if token in vocab.plurals:
        candidates.append(vocab.plurals[token])
    if len(token) > 3 and token.endswith("ies"):
        candidates.append(token[:-3] + "y")
    if len(token) > 3 and token.endswith("es"):
        candidates.append(token[:-2])
    if len(token) > 2 and token.endswith("s") and not token.endswith("ss"):
        candidates.append(token[:-1])
    for word in candidates:
        if word in known:
            return word
        if word in vocab.aliases:
            return vocab.aliases[word]
        if word in vocab.drop:
            return _DROPPED
    return None


def _fuzzy(token: str, vocab: Vocabulary, schema: Schema) -> str | None:
    """The canonical word a typo most likely means: best WRatio ≥ cutoff, clear of the runner-up."""
    if len(token) < schema.min_length or not token.isalpha():
        return None
    choices = vocab.choices
    found = process.extract(token, list(choices), scorer=fuzz.WRatio, limit=8,
                            score_cutoff=schema.cutoff - schema.gap)
    if not found or found[0][1] < schema.cutoff:
        return None
    best_word = choices[found[0][0]]
    for choice, score, _ in found[1:]:
        if choices[choice] != best_word:
            if found[0][1] - score < schema.gap:
                return None  # two different words fit about as well: do not guess
            break
    return best_word


def _assign(text: str, placed: list[tuple[str, str]], unknown: list[str], time: str,
            vocab: Vocabulary) -> Query:
    """Put canonical words into the Query's features, by slot, first come first served."""
    slot = {"category": "", "object": "", "object_state": "", "location": "", "user": ""}
    containers: list[str] = []
    room, furniture = "", ""
    for word, written in placed:
        slots = vocab.slot_of(word)
        if "categories" in slots and not slot["category"]:
            slot["category"] = word
            continue
        kinds = [s for s in slots if s != "categories"]
        kind = kinds[0] if kinds else ""
        if kind == "objects" and not slot["object"]:
            slot["object"] = word
        elif kind == "containers":
            containers.append(word)
        elif kind == "states" and not slot["object_state"]:
            slot["object_state"] = word
        elif kind == "rooms" and not room:
            room = word
        elif kind == "furniture" and not furniture:
            furniture = word
        elif kind == "people" and slot["category"] == "guide" and not slot["object"]:
            slot["object"] = word
        elif kind == "people" and not slot["user"]:
            slot["user"] = word
        else:
            unknown.append(written)  # a second object, a second verb …: not placed
    if containers and not slot["object"]:
        slot["object"] = containers.pop(0)  # "throw this can": the can is the object
    container = containers.pop(0) if containers else ""
    unknown.extend(containers)
    return Query(text=text, category=slot["category"], object=slot["object"],
                 object_state=slot["object_state"], container=container,
                 location=room or furniture, user=slot["user"], time=time,
                 unknown=tuple(unknown))
