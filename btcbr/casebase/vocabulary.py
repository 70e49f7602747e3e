"""The command vocabulary (`btcbr/cases/synonyms.toml`): canonical words, aliases, phrases,
relations.

Loaded once per file; both the parser (text → canonical words) and retrieval (how close two
different canonical words are) read it, so the two always agree on what a word means.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, replace
from functools import cache, cached_property
from pathlib import Path
from typing import Any

from btcbr.core.errors import CaseBaseError
from btcbr.core.tomlfile import read_toml
from btcbr.paths import CASES_DIR

SYNONYMS_FILE = CASES_DIR / "synonyms.toml"

SLOTS = ("categories", "objects", "containers", "states", "rooms", "furniture", "people")

_WORD = re.compile(r"[\w:']+")  # letters of any script: "cöke" is one (unknown) word


def words_of(text: str) -> list[str]:
    """Lower-case word tokens; punctuation goes, underscores and HH:MM times stay."""
    return _WORD.findall(text.lower().replace("'", " "))


@dataclass(frozen=True)
class Vocabulary:
    drop: frozenset[str]
    phrases: tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]  # longest first
    plurals: dict[str, str]
    aliases: dict[str, str]
    slots: dict[str, tuple[str, ...]]  # slot -> canonical words
    related: tuple[frozenset[str], ...]  # close for retrieval: [related] and [near] groups
    times: dict[str, str]  # named time of day -> "HH:MM"
    known: frozenset[str]  # every canonical word
    choices: dict[str, str]  # every spelling a typo may stand for -> canonical ('' = filler)
    plain: frozenset[str] = frozenset()  # ordinary words that are never read as typos
    here: frozenset[str] = frozenset()  # names and types of this house ("" house: no check)
    alike: tuple[frozenset[str], ...] = ()  # [related] alone: words that serve alike

    @cached_property
    def phrases_by_first(self) -> dict[str, tuple[tuple[tuple[str, ...], tuple[str, ...]], ...]]:
        """`phrases` grouped by their first word, each group longest first as in `phrases`: a
        command's word is tried only against the phrases that start with it."""
        groups: dict[str, list] = {}
        for phrase in self.phrases:
            groups.setdefault(phrase[0][0], []).append(phrase)
        return {word: tuple(group) for word, group in groups.items()}

    @cached_property
    def slots_by_word(self) -> dict[str, tuple[str, ...]]:
        """Canonical word -> its slots in `slots` order (made once per vocabulary: a command's
        every word asks, and the slots hold hundreds of words)."""
        table: dict[str, list[str]] = {}
        for slot, words in self.slots.items():
            for word in words:
                of = table.setdefault(word, [])
                if slot not in of:
                    of.append(slot)
        return {word: tuple(of) for word, of in table.items()}

    def slot_of(self, word: str) -> list[str]:
        """The slots a canonical word belongs to (usually one; `dock` is a category and a place)."""
        return list(self.slots_by_word.get(word, ()))

    def is_related(self, a: str, b: str) -> bool:
        return any(a in group and b in group for group in self.related)

    def serves_alike(self, a: str, b: str) -> bool:
        """Whether one may stand in for the other (a bin for a wastebasket); a room and its
        furniture are related, being near each other, but never stand-ins."""
        return any(a in group and b in group for group in self.alike)

    def extended(self, learned: dict[str, list[str]]) -> Vocabulary:
        """This vocabulary plus words learned from the case base (slot -> words)."""
        slots = {slot: words + tuple(w for w in learned.get(slot, ()) if w not in words)
                 for slot, words in self.slots.items()}
        known = frozenset(w for ws in slots.values() for w in ws)
        choices = dict(self.choices)
        choices.update({w: w for w in known})
        return replace(self, slots=slots, known=known, choices=choices)

    def for_house(self, knowledge: Mapping[str, Mapping[str, Any]]) -> Vocabulary:
        """This vocabulary merged with the house the robot is in (its knowledge base: name ->
        {kind, type, container, ...}). Every room, door, piece of furniture, object and person
        becomes a word of its slot, a multi-word name a phrase ("laundry room" → laundry_room,
        before the shipped phrases), and a shipped alias that would turn a house name into
        something else (a room called "hall") gives way. `here` then lets the parser tell a
        place this house has from one it does not."""
        slots = {slot: list(words) for slot, words in self.slots.items()}
        aliases = dict(self.aliases)
        house_phrases: list[tuple[tuple[str, ...], tuple[str, ...]]] = []
        here = {"floor"}  # every house has a floor
        for raw, info in knowledge.items():
            kind = str(info.get("kind", ""))
            slot = _HOUSE_SLOTS.get(kind)
            if slot is None:
                continue
            name = raw.lower()
            kind_type = str(info.get("type", "") or "")
            here.add(name)
            if kind == "object":
                holder = str(info.get("container", "") or "")
                here.update(w for w in (kind_type, holder) if w)
                if kind_type and kind_type not in self.known:
                    slots["objects"].append(kind_type)
                if holder and holder not in self.known:  # this house's mug is a mug, not a cup
                    aliases.pop(holder, None)
                    if holder not in slots["containers"]:
                        slots["containers"].append(holder)
            elif kind == "door":
                here.add("door")
            elif kind_type in self.known:  # a table, a shelf, a bed: the generic word fits
                here.add(kind_type)
            aliases.pop(name, None)
            if not any(name in words for words in slots.values()):
                slots[slot].append(name)
            parts = tuple(name.split("_"))
            spelled = all(p in self.known or p in self.aliases for p in parts)
            if len(parts) > 1 and not (kind in ("object", "door") and spelled):
                house_phrases.append((parts, (name,)))
            if kind == "room" and len(parts) == 2 and parts[1] == "room" and \
                    parts[0] not in self.known and parts[0] not in self.aliases:
                aliases[parts[0]] = name  # "the laundry" is the laundry room
        house_phrases += [((head,), (name,)) for head, name in
                          _heads(knowledge, here, self.slot_of).items()]
        names = {parts for parts, _ in house_phrases} | {(w,) for w in here}
        # a shipped phrase spelling a house name ("lounge" -> living_room) gives way to it
        phrases = house_phrases + [ph for ph in self.phrases if ph[0] not in names]
        phrases.sort(key=lambda ph: -len(ph[0]))  # stable: the house's phrases first
        frozen = {slot: tuple(words) for slot, words in slots.items()}
        known = frozenset(w for ws in frozen.values() for w in ws)
        choices = dict(self.choices)
        choices.update(aliases)
        choices.update({w: w for key, _ in house_phrases for w in key
                        if len(w) >= 4 and w not in choices})
        choices.update({w: w for w in known})
        return replace(self, phrases=tuple(phrases), aliases=aliases, slots=frozen, known=known,
                       choices=choices, here=frozenset(here))

    def absent(self, word: str) -> bool:
        """A place or door the command names that this house does not have (False when the
        vocabulary knows no house)."""
        if not self.here or word in self.here:
            return False
        slots = self.slot_of(word)
        return "rooms" in slots or "furniture" in slots or word.endswith("_door")


_HOUSE_SLOTS = {"room": "rooms", "door": "objects", "furniture": "furniture",
                "object": "objects", "person": "people"}
_VAGUE_HEADS = frozenset({"room", "area", "space", "corner", "side"})  # 'the room': which?


def _heads(knowledge: Mapping[str, Mapping[str, Any]], here: set[str],
           slot_of: Callable[[str], list[str]]) -> dict[str, str]:
    """'the desk' for the office_desk, 'the bedroom' for the master_bedroom, 'the hamper' for
    the laundry_hamper: the last word of a room's or a piece of furniture's compound name, read
    as that name (a phrase: before a shipped word), when it is the only name ending so, the
    house has nothing else by that word (several tables: 'the table' stays a kind) and the word
    names no other kind of thing ('box' is a container)."""
    ends: dict[str, list[tuple[str, str]]] = {}
    for raw, info in knowledge.items():
        slot = {"room": "rooms", "furniture": "furniture"}.get(str(info.get("kind", "")))
        parts = raw.lower().split("_")
        if slot and len(parts) > 1:
            ends.setdefault(parts[-1], []).append((raw.lower(), slot))
    return {head: named[0][0] for head, named in ends.items()
            if len(named) == 1 and len(head) >= 3 and head not in here
            and head not in _VAGUE_HEADS and set(slot_of(head)) <= {named[0][1]}}


@cache
def load_vocabulary(path: Path = SYNONYMS_FILE) -> Vocabulary:
    raw, _ = read_toml(path, CaseBaseError, "synonyms file", "restore btcbr/cases/synonyms.toml")
    _check_shape(raw, str(path))
    drop = frozenset(raw.get("drop", ()))
    phrases = [(tuple(words_of(key)), tuple(words_of(value)))
               for key, value in raw.get("phrases", {}).items() if words_of(key)]
    phrases.sort(key=lambda p: -len(p[0]))
    words = raw.get("words", {})
    slots = {slot: tuple(words.get(slot, ())) for slot in SLOTS}
    alike = tuple(frozenset(group) for group in raw.get("related", {}).values())
    related = alike + tuple(frozenset(group) for group in raw.get("near", {}).values())
    aliases = dict(raw.get("aliases", {}))
    known = frozenset(w for ws in slots.values() for w in ws)
    choices = {word: "" for word in drop if len(word) >= 4}
    choices.update({w: w for key, _ in phrases for w in key if len(w) >= 4})  # "livng room"
    choices.update(aliases)
    choices.update({word: word for word in known})
    return Vocabulary(drop, tuple(phrases), dict(raw.get("plurals", {})), aliases, slots,
                      related, dict(raw.get("times", {})), known, choices,
                      frozenset(raw.get("plain", ())), alike=alike)


# Each key of synonyms.toml: a list of words, or a table of word -> word / word -> list of words.
_SHAPES = {"drop": "list", "plain": "list", "phrases": "text", "plurals": "text", "aliases": "text",
           "times": "text", "words": "lists", "related": "lists",
           "near": "lists"}


def _check_shape(raw: dict, where: str) -> None:
    """A synonyms file edited into the wrong shape fails here, in one line, not deep inside."""
    def words(value: object) -> bool:
        return isinstance(value, list) and all(isinstance(w, str) for w in value)

    for key, shape in _SHAPES.items():
        if key not in raw:
            continue
        value = raw[key]
        ok = (words(value) if shape == "list" else isinstance(value, dict) and all(
            isinstance(v, str) if shape == "text" else words(v) for v in value.values()))
        if not ok:
            example = {"list": f'{key} = ["a", "the"]', "text": f'[{key}] word = "word"',
                       "lists": f'[{key}] name = ["word", "word"]'}[shape]
            raise CaseBaseError(f"'{key}' has the wrong shape", f"write it as {example}",
                                path=where)


def canonical_value(word: str, vocab: Vocabulary) -> str:
    """A stored case's word in canonical form ('fetch' → 'bring'); unknown words unchanged."""
    if not word or word in vocab.known:
        return word
    return vocab.aliases.get(word, word)
