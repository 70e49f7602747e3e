"""A parsed command: the problem features retrieval compares against each case."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Query:
    """What the user asked for, in canonical words (see `btcbr/cases/synonyms.toml`).

    Empty strings mean "not said". `unknown` holds the command words that could not be placed,
    so they can be reported instead of silently dropped; `absent` the places and doors it names
that the robot's house does not have (a question or a refusal, never a silent substitute).
    """

    text: str
    category: str = ""  # bring, throw, vacuum, guide, open, close, push, pull, wait, ...
    object: str = ""  # coke, book, can, guest, bedroom_door, ...
    object_state: str = ""  # liquid, hot, empty, ...
    container: str = ""  # glass, can, cup, wastebasket, ...
    location: str = ""  # the place named: kitchen, living_room, ...
    destination: str = ""  # where to bring the object: "to the kitchen", "on the desk"
    user: str = ""
    time: str = ""  # "HH:MM"
    unknown: tuple[str, ...] = ()
    absent: tuple[str, ...] = ()  # places/doors the command names that this house lacks
    then: str = ""  # a second task the command asks for ("... and then vacuum the lounge")
