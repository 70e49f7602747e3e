"""User profiles: the shipped file, and one-line errors for bad files and unknown ids."""

from __future__ import annotations

import pytest

from btcbr.cognition import load_profiles
from btcbr.cognition.profiles import USERS_FILE, ProfileError
from btcbr.core.errors import BtcbrError


def test_shipped_profiles():
    profiles = load_profiles()
    assert profiles.path == USERS_FILE
    assert {"young-adult", "elder", "child"} <= set(profiles)
    young, elder, child = (profiles.user(u) for u in ("young-adult", "elder", "child"))
    assert (young["age"], elder["age"], child["age"]) == (20, 78, 8)
    for p in (young, elder, child):
        assert p["name"] and p["language"] and p["preferred_drink"]
    assert "preferred_container" not in young  # must not pre-empt Fig. 7's question
    assert elder["preferred_container"] == "glass" and elder["handover"] == "politely"


def test_unknown_user_lists_the_known_ids():
    with pytest.raises(ProfileError) as e:
        load_profiles().user("grandpa")
    message = str(e.value)
    assert isinstance(e.value, BtcbrError) and "\n" not in message
    assert "no user profile 'grandpa'" in message
    assert "young-adult, elder, child" in message


@pytest.mark.parametrize("text, expected", [
    ("users = 3", "no [users.ID] tables"),
    ("[users.a]\nname = 'A'\n", "age missing"),
    ("[users.a]\nage = 'old'\n", "age missing"),
    ("[users.a]\nage = 200\n", "age missing"),
    ("[users.a]\nage = true\n", "age missing"),
    ("[users.a]\nage = 30\nhandover = 'rudely'\n", "handover 'rudely' is not a manner"),
    ("[users.a]\nage = 30\nforbidden = 'bedroom'\n", "forbidden is not a list"),
    ("[users.a]\nage = 30\nname = 4\n", "name is not text"),
    ("[users.a]\nage = 30\nfavourite = 'x'\n", "unknown key(s) favourite"),
    ("[users.a\nage = 30\n", "not valid TOML"),
])
def test_bad_profile_files(tmp_path, text, expected):
    path = tmp_path / "users.toml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ProfileError) as e:
        load_profiles(path)
    message = str(e.value)
    assert expected in message and message.startswith(str(path)) and "\n" not in message


def test_missing_and_unreadable_files(tmp_path):
    with pytest.raises(ProfileError, match="not found"):
        load_profiles(tmp_path / "nope.toml")
    bad = tmp_path / "latin1.toml"
    bad.write_bytes(b"[users.a]\nname = '\xe9'\nage = 3\n")
    with pytest.raises(ProfileError, match="UTF-8"):
        load_profiles(bad)


def test_another_file_via_path(tmp_path):
    path = tmp_path / "u.toml"
    path.write_text("[users.gran]\nage = 90\nforbidden = ['bedroom']\n", encoding="utf-8")
    gran = load_profiles(path).user("gran")
    assert gran == {"id": "gran", "name": "gran", "age": 90, "language": "en",
                    "forbidden": ("bedroom",)}


def test_the_user_is_the_house_person_the_profile_names_or_its_only_one():
    from btcbr.cognition.profiles import as_known

    alex = {"id": "young-adult", "name": "Alex"}
    person = {"kind": "person", "type": "person", "room": "hall"}
    named = {"alex": person, "dad": {**person, "room": "box_room"}}
    assert as_known(alex, named)["user"] == {**person, "alias_of": "alex"}
    assert as_known({"id": "gran", "name": "Gran"}, {"nina": person})["user"]["alias_of"] == "nina"
    assert "user" not in as_known({"id": "gran", "name": "Gran"}, named)  # two, neither
    house = {"user": person, "alex": person}
    assert as_known(alex, house) is house  # the house says who the user is
