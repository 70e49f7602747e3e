"""User profiles (the user model's data): `btcbr/cases/users.toml`, or another file via `--users`.

Profiles are data, not code, so a household adds a person without touching the rules. Each is a
plain dict (id, name, age, language, and optional preferred_drink, preferred_container,
handover, forbidden); `load_profiles` checks the types so a rule never meets a bad value.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from btcbr import paths
from btcbr.core.errors import BtcbrError
from btcbr.core.tomlfile import read_toml

USERS_FILE = paths.CASES_DIR / "users.toml"
MANNERS = ("normally", "politely")
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]*$")
_TEXT_KEYS = ("name", "language", "preferred_drink", "preferred_container", "handover")


class ProfileError(BtcbrError):
    """A profile file that cannot be used, or a user id it does not hold."""


class Profiles(Mapping[str, Mapping[str, Any]]):
    """The profiles of one file, by user id, in file order."""

    def __init__(self, users: dict[str, dict[str, Any]], path: Path) -> None:
        self._users, self.path = users, path

    def __getitem__(self, uid: str) -> Mapping[str, Any]:
        return self._users[uid]

    def __iter__(self) -> Iterator[str]:
        return iter(self._users)

    def __len__(self) -> int:
        return len(self._users)

    def user(self, uid: str) -> dict[str, Any]:
        """The profile of `uid` (a copy), or a one-line error that lists the known ids."""
        if uid not in self._users:
            raise ProfileError(f"no user profile '{uid}'",
                               f"use one of: {', '.join(self._users)}", path=str(self.path))
        return dict(self._users[uid])


def load_profiles(path: str | Path | None = None) -> Profiles:
    """Read and check a profile file (default `btcbr/cases/users.toml`)."""
    file = Path(path) if path is not None else USERS_FILE
    raw, text = read_toml(file, ProfileError, "user profile file",
                          "give an existing file with --users", "user profile file not found")
    users = raw.get("users")
    if not isinstance(users, dict) or not users:
        raise ProfileError("no [users.ID] tables", "add at least one [users.ID] table",
                           path=str(file))
    checked = {uid: _check(uid, row, file, _header_line(text, uid))
               for uid, row in users.items()}
    return Profiles(checked, file)


def _header_line(text: str, uid: str) -> int | None:
    """The line of `[users.UID]` (tomllib gives no line numbers); None if written otherwise."""
    quoted = f"(?:{re.escape(uid)}|\"{re.escape(uid)}\"|'{re.escape(uid)}')"
    found = re.search(rf"^[ \t]*\[\s*users\s*\.\s*{quoted}\s*\]", text, re.MULTILINE)
    return text.count("\n", 0, found.start()) + 1 if found else None


def _check(uid: str, row: Any, file: Path, line: int | None = None) -> dict[str, Any]:
    def bad(what: str, todo: str) -> ProfileError:
        return ProfileError(f"user '{uid}': {what}", todo, path=str(file), line=line)

    if not _ID.match(uid):
        raise bad("is not a usable user id", "use letters, digits, '-' and '_' (e.g. "
                  "[users.young-adult])")
    if not isinstance(row, dict):
        raise bad("is not a table", f"write it as [users.{uid}]")
    age = row.get("age")
    wrong = "age missing or not a whole number of years"
    if age is None:
        raise bad(f"{wrong} (there is no age)", "add age = <years> (0..130)")
    if isinstance(age, str):
        raise bad(f"{wrong} (it is the text '{age}')", "write the years without quotes, "
                  "e.g. age = 20")
    if isinstance(age, bool) or not isinstance(age, int) or not 0 <= age <= 130:
        raise bad(f"{wrong} (it is {age!r})", "set age = 0..130")
    for key in _TEXT_KEYS:
        if key in row and not isinstance(row[key], str):
            raise bad(f"{key} is not text", f'write {key} = "..."')
    if row.get("handover", "normally") not in MANNERS:
        raise bad(f"handover '{row['handover']}' is not a manner", "use normally or politely")
    forbidden = row.get("forbidden", [])
    if not isinstance(forbidden, list) or not all(isinstance(f, str) for f in forbidden):
        raise bad("forbidden is not a list of room names", 'write forbidden = ["bedroom"]')
    profile = {"id": uid, "name": row.get("name", uid), "age": age,
               "language": row.get("language", "en")}
    profile.update({k: row[k] for k in _TEXT_KEYS[2:] if k in row})
    profile["forbidden"] = tuple(forbidden)
    unknown = set(row) - set(profile) - {"forbidden"}
    if unknown:
        raise bad(f"unknown key(s) {', '.join(sorted(unknown))}",
                  "use name, age, language, preferred_drink, preferred_container, handover, "
                  "forbidden")
    return profile


def as_known(profile: Mapping[str, Any], knowledge: Mapping[str, Mapping[str, Any]]
             ) -> Mapping[str, Mapping[str, Any]]:
    """The house's knowledge with the commanding user under the name the cases use, "user":
    a house that calls its people by name ("alex", "dad") has no "user". The user is the
    person named as the profile names them (or by its id), else the house's only person; the
    entry says whose it is (`alias_of`). Unchanged when the house has a "user" or none fits."""
    if "user" in knowledge:
        return knowledge
    people = [n for n, i in knowledge.items() if i.get("kind") == "person"]
    names = {str(profile.get(k, "")).strip().lower().replace(" ", "_") for k in ("name", "id")}
    me = next((n for n in people if n.lower() in names), people[0] if len(people) == 1 else "")
    if not me:
        return knowledge
    return {**knowledge, "user": {**knowledge[me], "alias_of": me}}
