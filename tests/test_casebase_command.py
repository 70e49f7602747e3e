"""Command text → Query: the issue's commands, typos, times, and words that could not be placed."""

import pytest

from btcbr.casebase import Query, parse
from btcbr.casebase.vocabulary import load_vocabulary


def features(q: Query) -> tuple:
    return (q.category, q.object, q.object_state, q.container, q.location, q.user, q.time)


@pytest.mark.parametrize("text, expected", [
    ("Bring me a coke", ("bring", "coke", "", "", "", "", "")),
    ("could you fetch me a cola?", ("bring", "coke", "", "", "", "", "")),
    ("get me a can of coke from the kitchen", ("bring", "coke", "", "can", "kitchen", "", "")),
    ("please throw this can into the wastebasket", ("throw", "can", "", "", "", "", "")),
    ("vacuum the living room", ("vacuum", "", "", "", "living_room", "", "")),
    ("take the guest to the kitchen", ("guide", "guest", "", "", "kitchen", "", "")),
    ("Hoover the bedroom, please.", ("vacuum", "", "", "", "bedroom", "", "")),
    ("Can you bring me hot tea in a cup at 6 pm?", ("bring", "tea", "hot", "cup", "", "", "18:00")),
    ("open the bedroom door", ("open", "door", "", "", "bedroom", "", "")),
    ("bring the books from the shelf to the guest", ("bring", "book", "", "", "shelf", "guest",
                                                    "")),
    ("push the box in the evening", ("push", "box", "", "", "", "", "18:00")),
    ("Bring me a glass of coke at 18:30", ("bring", "coke", "", "glass", "", "", "18:30")),
])
def test_issue_commands_parse_sensibly(text, expected):
    q = parse(text)
    assert features(q) == expected
    assert q.unknown == ()
    assert q.text == text


def test_typos_are_forgiven_when_one_word_clearly_fits():
    q = parse("vacum the kitchn")
    assert (q.category, q.location) == ("vacuum", "kitchen")
    q = parse("bring me a cokee from the livingroom")
    assert (q.category, q.object, q.location) == ("bring", "coke", "living_room")


def test_a_typo_close_to_two_words_is_not_guessed():
    # "chuld" is one letter from "child" and from "could": reported, not guessed
    q = parse("bring the chuld a coke")
    assert q.user == "" and q.unknown == ("chuld",)
    assert parse("vacuum the bedrom").location == "bedroom"  # one dropped letter: clear


def test_unknown_words_are_reported_not_dropped():
    q = parse("water the plants")
    assert q.category == ""
    assert "plants" in q.unknown
    q = parse("bring me the stapler")
    assert q.category == "bring" and q.object == "" and q.unknown == ("stapler",)


def test_a_second_object_is_reported():
    q = parse("bring the coke and the book")
    assert q.object == "coke"
    assert q.unknown == ("book",)


def test_words_too_short_or_ambiguous_are_not_guessed():
    assert parse("bring me a cok").object == ""  # 3 letters: below min_length
    assert "zzzz" in parse("bring zzzz").unknown


def test_odd_text_never_raises():
    for text in ["", "   ", "!!!", "the the the", "12:99", "bring 7 am pm", "ünïcödé ☕"]:
        assert isinstance(parse(text), Query)


def test_phrase_rewrite_by_first_word_equals_trying_every_phrase():
    """`phrases_by_first` only narrows the search: every token list rewrites as it would when
    each phrase, longest first, is tried at each position (dropped words inside included)."""
    import itertools
    import random

    from btcbr.casebase.command import _match_at, _rewrite_phrases
    from btcbr.casebase.vocabulary import load_vocabulary

    vocab = load_vocabulary().for_house({"laundry_room": {"kind": "room"},
                                         "big_red_box": {"kind": "object", "type": "box"}})

    def every_phrase(tokens):
        out, i = [], 0
        while i < len(tokens):
            for key, value in vocab.phrases:
                end = _match_at(tokens, i, key, vocab)
                if end and not value and any(_match_at(tokens, end - 1, longer, vocab) > end
                                             for longer, _ in vocab.phrases):
                    continue  # (a phrase that says nothing gives way to a longer one)
                if end:
                    out.extend(value)
                    i = end
                    break
            else:
                out.append(tokens[i])
                i += 1
        return out

    words = sorted({w for key, _ in vocab.phrases for w in key} | set(sorted(vocab.drop)[:5]))
    rng = random.Random(7)
    lists = [rng.choices(words, k=rng.randint(1, 8)) for _ in range(3000)]
    lists += [list(key) for key, _ in vocab.phrases]
    lists += [list(p) for p in itertools.product(words[:6], repeat=3)]
    rewritten = 0
    for tokens in lists:
        got = _rewrite_phrases(tokens, vocab)
        assert got == every_phrase(tokens), tokens
        rewritten += got != tokens
    assert rewritten > 300  # the lists do meet phrases


@pytest.mark.parametrize("text, location, destination", [
    ("bring the coke to the kitchen", "", "kitchen"),
    ("take the cup into the living room", "", "living_room"),
    ("carry the book over to the bedroom, please", "", "bedroom"),
    ("put the book on the desk", "", "desk"),  # "on" after a verb of putting
    ("put the cup in the kitchen", "", "kitchen"),
    ("bring the coke from the kitchen to the bedroom", "kitchen", "bedroom"),
    ("bring the coke from the kitchen", "kitchen", ""),  # where it is, not where it goes
    ("bring the coke on the counter", "counter", ""),  # no verb of putting: where it is
    ("bring me a coke to the living room", "living_room", ""),  # "me": into the user's hand
    ("bring the book to the guest", "", ""),  # a person receives it (Query.user)
    ("take the guest to the kitchen", "kitchen", ""),  # guiding: the room is the task's place
    ("vacuum the kitchen", "kitchen", ""),
    ("push the box to the bedroom", "", "bedroom"),
    ("take the book on the shelf to the bedroom", "shelf", "bedroom"),
    ("put the cup onto the desk", "", "desk"),
    ("move the book to the kitchen", "", "kitchen"),
    ("push the box towards the bedroom", "", "bedroom"),
    ("put the book inside the shelf", "", "shelf"),
])
def test_a_place_a_carried_thing_is_brought_to_is_its_destination(text, location, destination):
    q = parse(text)
    assert (q.location, q.destination) == (location, destination)
    assert q.unknown == ()


def test_take_and_put_bring_a_thing_only_where_they_say_where_to():
    assert parse("take the cup to the kitchen").category == "bring"
    assert parse("put the cup on the desk").category == "bring"
    assert parse("take a pill").category == ""
    assert parse("move the book onto the desk").category == "bring"
    for text in ("put the book in the bin", "place the can into the wastebasket",
                 "put the cup inside the trash"):
        assert parse(text).category == "throw", text  # into a bin: thrown away
    assert parse("put the book on the table by the bin").category == "bring"
    guests = parse("take the guest to the den")  # (a person the house knows, as the guest)
    assert (guests.category, guests.object, guests.user) == ("guide", "guest", "")
    for text in ("bring the guest a coke", "take the guest a coke"):  # ("bring guest" is a
        coke = parse(text)  # phrase for guiding them)
        assert (coke.category, coke.object, coke.user, coke.unknown) == (
            "bring", "coke", "guest", ()), text
    book = parse("take the book to the guest")
    assert (book.category, book.object, book.user, book.unknown) == ("bring", "book", "guest", ())
    assert parse("move to the kitchen").category == ""  # no thing to take: not a delivery
    assert parse("take to the kitchen").destination == ""
    house = load_vocabulary().for_house({"mia": {"kind": "person", "type": "person"},
                                         "den": {"kind": "room", "type": "room"}})
    for text in ("take this to mia", "take it to mia"):  # a thing at hand, for her (it
        this = parse(text, house)  # guided her)
        assert (this.category, this.object, this.user) == ("bring", "", "mia"), text
    assert parse("take mia to the den", house).category == "guide"
    # a phrase that leads someone ("take guest", "take user") reaches past no "to" and no
    # thing at hand: the person is who receives it (it guided the guest, or the user)
    for text in ("take this to the guest", "bring it to the guest", "take that to the guest"):
        given = parse(text)
        assert (given.category, given.object, given.user) == ("bring", "", "guest"), text
    for text in ("take it to me", "take this to me"):
        assert (parse(text).category, parse(text).object) == ("bring", ""), text
    assert (parse("take me to the kitchen").category, parse("take me").object) == (
        "guide", "user")
    assert parse("show the guest to the bathroom").category == "guide"
    # a thing at hand taken somewhere is brought there (it asked to be taught "take")
    for text in ("take it to the kitchen", "take these to the kitchen"):
        there = parse(text)
        assert (there.category, there.object, there.destination) == ("bring", "", "kitchen")
    assert (parse("pass me the book").category, parse("pass this to the guest").user) == (
        "bring", "guest")  # ("pass" was no word)
    for text in ("walk me to the kitchen", "lead me to the kitchen", "escort me to the kitchen"):
        led = parse(text)  # (the robot went to the kitchen alone)
        assert (led.category, led.object, led.location) == ("guide", "user", "kitchen"), text
    assert parse("walk to the kitchen").category == "go"
    for text in ("bring the guest his book", "bring the guest their book"):  # ("his" was
        his = parse(text)  # an unknown thing: "Sorry, I do not know any his")
        assert (his.object, his.user, his.unknown) == ("book", "guest", ()), text


@pytest.mark.parametrize("text, obj, container, location", [
    ("bring me the book but not the cup", "book", "", ""),  # (a book in a cup)
    ("bring me the book, not the cup", "book", "", ""),
    ("bring me the book and not the cup", "book", "", ""),
    ("bring me a coke without the glass", "coke", "", ""),
    ("vacuum the bedroom, not the kitchen", "", "", "bedroom"),
    ("bring me a cup of tea, not the coke", "tea", "cup", ""),
])
def test_what_the_command_excepts_is_no_part_of_it(text, obj, container, location):
    q = parse(text)
    assert (q.object, q.container, q.location, q.unknown) == (obj, container, location, ())


def test_a_command_not_to_do_something_keeps_its_not():
    for text in ("do not bring the book", "please do not bring the book"):
        assert "not" in parse(text).unknown  # (the request rules say: nothing asked)


@pytest.mark.parametrize("text, then, location", [
    ("bring me a coke and then vacuum the bedroom", "vacuum the bedroom", ""),
    ("vacuum the kitchen, then bring me a coke", "bring me a coke", "kitchen"),
    ("open the kitchen door and close the bedroom door", "close the bedroom door", "kitchen"),
    ("bring me a coke and after that throw the can away", "throw the can away", ""),
    ("bring me a coke and a book", "", ""),  # one task, a second thing
    ("vacuum the bedroom and the kitchen", "", "bedroom"),  # one task, a second place
    ("take the book and put it on the desk", "", ""),  # one thing, where it goes
    ("pick up the book and bring it to me", "", ""),  # one thing, what is done with it
])
def test_a_second_task_is_apart_from_the_first(text, then, location):
    q = parse(text)
    assert q.then == then
    assert q.location == location  # the second task's place is not the first one's


@pytest.mark.parametrize("text, category, location, user", [
    ("go to the kitchen", "go", "kitchen", ""), ("go back to the bedroom", "go", "bedroom", ""),
    ("come to the kitchen", "go", "kitchen", ""), ("come here", "go", "", "user"),
    ("come to me", "go", "", "user"),
    ("go to the dock", "dock", "", ""), ("go to sleep", "dock", "", ""),  # docking
    ("go and get me a coke", "bring", "", ""), ("go get the book", "bring", "", ""),
    ("take me to the kitchen", "guide", "kitchen", ""),  # guiding the user, not going
    ("go with the guest to the kitchen", "guide", "kitchen", ""),  # they go along: guiding
    ("walk the guest to the bedroom", "guide", "bedroom", ""),
    ("walk to the kitchen", "go", "kitchen", ""), ("go to the guest", "go", "", "guest"),
    ("come with me to the kitchen", "go", "kitchen", ""),
])
def test_going_is_the_robots_own_move_unless_another_verb_says_why(text, category, location,
                                                                   user):
    q = parse(text)
    assert (q.category, q.location, q.user, q.then) == (category, location, user, "")


def test_place_puts_a_thing_where_it_says_as_put_does():
    q = parse("place the book on the desk")
    assert (q.category, q.object, q.destination) == ("bring", "book", "desk")


@pytest.mark.parametrize("text, container", [
    ("can I have a coke", ""), ("can you bring me a coke", ""),
    ("bring me a can of coke", "can"), ("throw the can away", ""),  # (the can is the object)
])
def test_can_asking_is_no_can(text, container):
    q = parse(text)
    assert q.container == container and q.object in ("coke", "can")


@pytest.mark.parametrize("text, category", [
    ("toss the newspaper to me", "bring"), ("throw me the book", "bring"),  # handed to me
    ("throw the ball to the guest", "bring"), ("take the book to me", "bring"),
    ("throw the can away", "throw"), ("throw away the can for me", "throw"),
    ("throw the coke can in the trash", "throw"),
])
def test_a_thing_thrown_to_someone_is_handed_to_them(text, category):
    assert parse(text).category == category
