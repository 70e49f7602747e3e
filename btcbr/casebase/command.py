"""Command text → `Query`: canonical words placed into the case features, typos forgiven.

The rules live in `btcbr/cases/synonyms.toml` (its header lists the pipeline); this module is the
pipeline. Every word ends up either in a feature, dropped as filler, or in `Query.unknown`, so
a command the robot half understood says so instead of silently losing words.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import replace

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
    """Parse one command. Never raises on odd text: what it cannot place is in `unknown`, and
    a place the house does not have (with a house vocabulary, `Vocabulary.for_house`) is in
    `absent`."""
    vocab = vocabulary or load_vocabulary()
    schema = schema or load_schema()
    tokens, time = _take_time(words_of(text), vocab)
    tokens = _rewrite_phrases(_thrown_by_putting(_owners_dropped(
        [_spelled(t, vocab, schema) for t in tokens], vocab), vocab), vocab)
    tokens, then = _first_task(_excepted_dropped(tokens, vocab), vocab)
    placed: list[tuple[str, str, str]] = []  # (canonical, as written, preposition before)
    unknown: list[str] = []
    absent: list[str] = []
    preposition = ""  # the last one since the last word placed ("to" in "to the kitchen")
    for i, token in enumerate(tokens):
        if token in vocab.drop or token in _MODALS and tokens[i + 1:i + 2] in _ASKER:
            preposition = token if token in _PREPOSITIONS else preposition
            continue  # ("can I have a coke": no can)
        word = _canonical(token, vocab)
        after = tokens[i + 1] if i + 1 < len(tokens) else ""
        before = tokens[i - 1] if i else ""
        if (word is None and vocab.here and after in _PLACE_NOUNS and token.isalpha()
                and token not in _PLACE_NOUNS):
            absent.append(f"{token}_{after}")  # "the music room", "the pantry door"
        elif word is None and not (token in _PLACE_NOUNS and before and
                                   f"{before}_{token}" in absent):
            unknown.append(token)
        elif word is not None and word != _DROPPED:
            placed.append((word, token, preposition))
            preposition = ""
    recipient = not _RECIPIENTS.isdisjoint(tokens)  # "me"/"us" after "to" or a verb: the
    # thing is handed to them ("toss the newspaper to me", "throw me the book")
    to_me = recipient and any(b in _RECIPIENTS and (a == "to" or a in vocab.slots["categories"])
                              for a, b in zip(tokens, tokens[1:], strict=False))
    query = _assign(text, placed, unknown, time, vocab, recipient=recipient, to_me=to_me)
    absent.extend(w for w, _, _ in placed if vocab.absent(w) and w not in absent)
    if then:
        query = replace(query, then=then)
    return replace(query, absent=tuple(absent)) if absent else query


AT_HAND = frozenset({"this", "that", "it", "these", "those"})  # a thing at hand, unnamed
_AT_HAND_OR_TO = AT_HAND | {"to"}
_LED = "guide"  # the category of the phrases that lead a person ("take guest" = "guide guest")


_EXCEPT = frozenset({"except", "without"})


def _excepted_dropped(tokens: list[str], vocab: Vocabulary) -> list[str]:
    """The tokens before what the command excepts ('bring me the book but not the cup', 'the
    book, not the cup': the cup was read as what the book comes in), once a word came before
    it: 'please do not bring the book' says no task, which is not dropped here."""
    for i in range(2, len(tokens)):
        if tokens[i] in _EXCEPT:
            return tokens[:i]
        if tokens[i] == "not" and tokens[i - 1] in ("but", "and"):  # 'the book but not the cup'
            return tokens[:i - 1]
        if tokens[i] == "not" and tokens[i - 1] not in vocab.drop:  # 'the book, not the cup'
            return tokens[:i]
    return tokens


def _takes_a_thing(text: str) -> bool:
    """'take this to mia', 'take it to the guest': a verb of taking before a thing at hand."""
    return _verb_before(words_of(text), _TAKING)


def names_a_thing_at_hand(words: Sequence[str]) -> bool:
    """'bring this to the guest', 'take it to mia', 'throw this away': a verb of carrying or
    throwing before a thing at hand, which the robot cannot see (which thing is asked)."""
    return _verb_before(words, _HANDLING)


def _verb_before(words: Sequence[str], verbs: frozenset[str]) -> bool:
    return any(a in verbs and b in AT_HAND for a, b in zip(words, words[1:], strict=False))


def _owners_dropped(tokens: list[str], vocab: Vocabulary) -> list[str]:
    """The tokens without a person whose thing follows ("put mia's teddy in the toy box":
    mia named no receiver, and the toy box became where the teddy was)."""
    out: list[str] = []
    for i, token in enumerate(tokens):
        if token == "s" and out and out[-1] == tokens[i - 1] and \
                "people" in vocab.slot_of(_canonical(out[-1], vocab) or ""):
            out.pop()
            continue
        out.append(token)
    return out


_THEN = frozenset({"and", "then", "afterwards", "after", "next"})  # may start a second task


def _first_task(tokens: list[str], vocab: Vocabulary) -> tuple[list[str], str]:
    """The words of the command's first task, and those of a second one it asks for after a
    verb of its own ("bring me a coke and then vacuum the lounge"): the lounge is not where
    the coke is. "A coke and a book" is one task (no second verb). Only a word of `_THEN`
    starts a second task: a command without one is one task."""
    if _THEN.isdisjoint(tokens):
        return tokens, ""
    verbs = [i for i, token in enumerate(tokens) if _is_verb(token, vocab)]
    if len(verbs) > 1 and _canonical(tokens[verbs[0]], vocab) == WEAK_VERB and \
            all(t in _THEN for t in tokens[verbs[0] + 1:verbs[1]]):
        verbs = verbs[1:]  # "go and get me a coke": one task, the getting
    for i in verbs[1:]:
        if tokens[i + 1:i + 2] in (["it"], ["them"]) and (
                tokens[i] in _TAKING or _canonical(tokens[i], vocab) in _CARRIED):
            continue  # "take the book and put it on the desk", "pick up the book and bring it
            # to me": one thing, what is done with it ("and then vacuum it": another task)
        j = i
        while j > 0 and (tokens[j - 1] in _THEN or tokens[j - 1] in ("that", "please")):
            j -= 1
        if j < i and tokens[j] in _THEN and verbs[0] < j:
            return tokens[:j], " ".join(tokens[i:])
    return tokens, ""


_CARRIED = frozenset({"bring", "throw", "place"})  # verbs whose "it" is a thing carried


def _is_verb(token: str, vocab: Vocabulary) -> bool:
    word = _canonical(token, vocab)
    return token in _TAKING or word is not None and "categories" in vocab.slot_of(word)


_PLACE_NOUNS = ("room", "door")  # an unknown word before one of these names a place
_MODALS = frozenset({"can"})  # a word that is a thing but for a question ("can you ...")
_ASKER = (["i"], ["you"], ["we"], ["u"], ["someone"], ["somebody"])
# A room or piece of furniture after one of these is where a carried thing goes ("bring the
# coke to the kitchen", "put the cup on the desk"), not where the task happens ("the coke in
# the kitchen", "from the kitchen"): "on" and "in" say so only after a verb of putting.
_TO = frozenset({"to", "into", "onto", "toward", "towards"})
_PUT_ON = frozenset({"on", "in", "inside"})
_PUTTING = frozenset({"put", "place", "set", "leave", "drop"})
_TAKING = _PUTTING | {"take", "move"}  # verbs that bring a thing only where they say where to
_HANDLING = _TAKING | {"bring", "carry", "give", "hand", "pass", "get", "fetch", "throw", "toss",
                       "chuck", "discard", "dump", "bin"}  # verbs that carry or throw a thing
_PREPOSITIONS = _TO | _PUT_ON | {"from", "at", "of"}
_INTO = frozenset({"in", "into", "inside"})
_BINS = frozenset({"wastebasket", "bin", "trash", "garbage", "rubbish", "dustbin"})
_RECIPIENTS = frozenset({"me", "us"})  # "bring me a coke in the kitchen": the user's hand
DELIVERED = ("bring", "fetch", "push", "pull")  # the categories that take a thing somewhere
WEAK_VERB = "go"  # the robot moves: a task of its own only when no other verb says why


def _spelled(token: str, vocab: Vocabulary, schema: Schema) -> str:
    """The vocabulary spelling a written word stands for: itself when known, else an inflected
    form's stem ('bringing', 'tossed', 'vacuumed'), else the one word a typo is clearly of."""
    if token in vocab.choices or not token.isalpha() or _canonical(token, vocab) is not None:
        return token
    return _stem(token, vocab) or _typo(token, vocab, schema) or token


def _stem(token: str, vocab: Vocabulary) -> str | None:
    """'closed' → close, 'dropped' → drop, 'carried' → carry: the first stem the vocabulary
    knows as a word or an alias."""
    for suffix in ("ing", "ed", "es", "s", "d"):
        base = token[: -len(suffix)]
        if not token.endswith(suffix) or len(base) < 3:
            continue
        stems = [base, base + "e"]
        if base[-1] == base[-2]:
            stems.append(base[:-1])
        if base.endswith("i"):
            stems.append(base[:-1] + "y")
        for stem in stems:
            if stem in vocab.known or stem in vocab.aliases:
                return stem
    return None


def _typo(token: str, vocab: Vocabulary, schema: Schema) -> str | None:
    """The vocabulary spelling within the edits a typo makes (optimal string alignment: one
    dropped, doubled, wrong or swapped letter; two from `long_word` letters), starting with
    the same letter. None when the word is too short, an ordinary word (`plain`), or as close
    to two different words. A four-letter word needs a dropped, added or swapped letter:
    one wrong letter of four turns ordinary words ('pill', 'toes') into task words."""
    if len(token) < schema.min_length or token in vocab.plain:
        return None
    from rapidfuzz import process  # only a word the vocabulary lacks needs it
    from rapidfuzz.distance import OSA

    limit = 2 if len(token) >= schema.long_word else 1
    found = process.extract(token, list(vocab.choices), scorer=OSA.distance,
                            score_cutoff=limit, limit=None)
    swaps = [w for w in _swaps(token) if w in vocab.choices]
    scored = [(1 if w in swaps else d, w) for w, d, _ in found] + [(1, w) for w in swaps]
    scored = [(d, w) for d, w in scored if _plausible(token, w, d)]
    if not scored:
        return None
    best = min(d for d, _ in scored)
    meanings = {vocab.choices[w] for d, w in scored if d == best}
    if len(meanings) != 1:
        return None  # as close to two words: do not guess
    return min(w for d, w in scored if d == best)


def _swaps(word: str) -> set[str]:
    """Every spelling with two of the word's letters changed places ('bnirg' → 'bring', …)."""
    out = set()
    for i in range(len(word)):
        for j in range(i + 1, len(word)):
            if word[i] != word[j]:
                out.add(word[:i] + word[j] + word[i + 1:j] + word[i] + word[j + 1:])
    return out


def _swapped(a: str, b: str) -> bool:
    """Two letters of `a` change places to give `b` ('bnirg' → 'bring')."""
    if len(a) != len(b) or a == b:
        return False
    diff = [i for i in range(len(a)) if a[i] != b[i]]
    return len(diff) == 2 and a[diff[0]] == b[diff[1]] and a[diff[1]] == b[diff[0]]


def _plausible(token: str, word: str, distance: int) -> bool:
    if token[0] != word[0] and token[:2] != word[1::-1]:
        return False  # a typo keeps the first letter (or swaps the first two)
    return not (len(token) <= 4 and distance == 1 and len(word) == len(token)
                and not _swapped(token, word))


def _take_time(tokens: list[str], vocab: Vocabulary) -> tuple[list[str], str]:
    """Pull a clock time ('18:00', 'at 6 pm', '7am') or a named time ('evening') out."""
    times = vocab.times
    rest, found = [], ""
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        nxt = tokens[i + 1] if i + 1 < len(tokens) else ""
        digits = not found and tok[:1].isdigit()  # how a clock time and an hour start
        if digits and (m := _CLOCK.match(tok)):
            found = f"{int(m.group(1)):02d}:{m.group(2)}"
        elif digits and (m := _HOUR.match(tok)) and (m.group(2) or nxt in ("am", "pm")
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


def _thrown_by_putting(tokens: list[str], vocab: Vocabulary) -> list[str]:
    """'put the book in the bin' is 'throw the book in the bin': a verb of putting becomes
    "throw" when what follows "in"/"into" is a bin (the bin phrases are dropped later, as
    throwing implies the bin)."""
    if _PUTTING.isdisjoint(tokens):
        return tokens
    binned = False
    for i, token in enumerate(tokens):
        if token in _INTO:
            after = next((t for t in tokens[i + 1:] if t not in vocab.drop), "")
            binned = binned or after in _BINS
    return ["throw" if t in _PUTTING else t for t in tokens] if binned else tokens


def _rewrite_phrases(tokens: list[str], vocab: Vocabulary) -> list[str]:
    """Replace the longest phrase at each position; dropped words may sit inside a phrase. A
    phrase that says nothing ("in the trash": throwing implies the bin) does not take the
    first word of a longer one ("in the trash can", the house's trash_can). A phrase that
    leads someone ("take guest": guide the guest) does not reach past "to" or a thing at hand:
    "take this to the guest", "bring it to the guest" hand something to them."""
    out: list[str] = []
    by_first = vocab.phrases_by_first
    i = 0
    while i < len(tokens):
        for key, value in by_first.get(tokens[i], ()):
            end = _match_at(tokens, i, key, vocab)
            if end and not value and any(
                    _match_at(tokens, end - 1, longer, vocab) > end
                    for longer, _ in by_first.get(tokens[end - 1], ())):
                continue
            if end and value[:1] == (_LED,) and not _AT_HAND_OR_TO.isdisjoint(tokens[i:end]):
                continue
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
    if token in known:
        return token  # (the first candidate's answer, without making the others)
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


def _assign(text: str, placed: list[tuple[str, str, str]], unknown: list[str], time: str,
            vocab: Vocabulary, recipient: bool = False, to_me: bool = False) -> Query:
    """Put canonical words into the Query's features, by slot, first come first served. A
    place after "to" (after "on"/"in" with a verb of putting) is where a carried thing goes
    when nobody is named to receive it."""
    slot = {"category": "", "object": "", "object_state": "", "location": "", "user": ""}
    containers: list[str] = []
    room, furniture = "", ""
    goes: list[str] = []  # places a carried thing is brought to
    carried = ""  # a thing named in a command read as guiding someone
    led = False  # the person named goes along (not whom the robot goes to)
    said = {w for _, w, _ in placed} | set(unknown)  # the words as written
    putting = not _PUTTING.isdisjoint(said)
    taking = not _TAKING.isdisjoint(said)
    by_taking = False  # a verb of taking gave the category: it is no unknown word then
    for word, written, before in placed:
        slots = vocab.slot_of(word)
        if "categories" in slots and slot["category"] in ("", WEAK_VERB):
            slot["category"] = word  # ("go and get me a coke", "go to the dock": not going)
            continue
        kinds = [s for s in slots if s != "categories"]
        kind = kinds[0] if kinds else ""
        if kind == "objects" and slot["category"] == "guide" and not carried:
            carried = word  # "bring the guest a coke": a thing for the person, not guiding
        elif kind == "objects" and not slot["object"]:
            slot["object"] = word
        elif kind == "objects" and before == "of" and not containers:
            containers.append(slot["object"])  # "a mug of coke": the mug holds the coke
            slot["object"] = word
        elif kind == "containers":
            containers.append(word)
        elif kind == "states" and not slot["object_state"]:
            slot["object_state"] = word
        elif kind in ("rooms", "furniture") and (before in _TO or putting and before in _PUT_ON):
            goes.append(word)
        elif kind == "rooms" and not room:
            room = word
        elif kind == "furniture" and not furniture:
            furniture = word
        elif kind == "people" and slot["category"] == "guide" and not slot["object"]:
            slot["object"] = word
        elif kind == "people" and not slot["user"]:
            slot["user"] = word
            led = before not in _TO  # "go with the guest", "walk the guest": not "go to" them
        else:
            unknown.append(written)  # a second object, a second verb …: not placed
    if containers and slot["category"] == "guide" and not carried:
        carried = containers.pop(0)  # "bring the guest a cup" (a cup of nothing said)
    if containers and not slot["object"]:
        slot["object"] = containers.pop(0)  # "throw this can", "take the cup to the guest"
    if carried:
        slot["category"], slot["user"], slot["object"] = "bring", slot["object"], carried
    if slot["category"] == WEAK_VERB and led and (room or furniture or goes):
        # "go with the guest to the kitchen", "walk the nurse to the den": guiding them
        slot["category"], slot["object"], slot["user"] = "guide", slot["user"], ""
    if slot["category"] == "throw" and (to_me or slot["user"]):
        slot["category"] = "bring"  # "toss the newspaper to me", "throw dad the keys": handed
    if taking and not slot["category"] and recipient and (slot["object"] or _takes_a_thing(text)):
        slot["category"] = "bring"  # "take the book to me", "take it to me"
        by_taking = True
    if taking and not slot["category"] and slot["user"]:  # "take the nurse to the den" (a
        # person the house knows is guided), "take the book to the nurse" (brought to them)
        if slot["object"] or _takes_a_thing(text):  # ("take this to mia": not guiding her)
            slot["category"] = "bring"
        else:
            slot["category"], slot["object"], slot["user"] = "guide", slot["user"], ""
        by_taking = True
    if slot["category"] == "place" and putting and goes:
        slot["category"] = ""  # "place the book on the desk": put there, as "put" says
    container = containers.pop(0) if containers else ""
    unknown.extend(containers)
    destination = ""
    delivered = (slot["category"] in DELIVERED or taking and not slot["category"]
                 and (bool(slot["object"]) or _takes_a_thing(text)))
    if goes and delivered and not slot["user"] and not recipient:
        destination = goes.pop(0)
        if not slot["category"]:  # "put the book on the desk", "take it to the kitchen"
            slot["category"], by_taking = "bring", True
    elif goes and not (room or furniture):  # "guide the guest to the bedroom": the place
        room = goes.pop(0)
    if by_taking:
        unknown = [w for w in unknown if w not in _TAKING]
    unknown.extend(goes)
    return Query(text=text, category=slot["category"], object=slot["object"],
                 object_state=slot["object_state"], container=container,
                 location=room or furniture, destination=destination, user=slot["user"],
                 time=time, unknown=tuple(unknown))
