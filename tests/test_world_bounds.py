"""Every number in a house file is bounded: a huge but finite one is a one-line error."""

from __future__ import annotations

import re

import pytest

from btcbr.core.errors import WorldError
from btcbr.sim.world import DEFAULT_WORLD, MAX_MAGNITUDE, load_world

HOME = DEFAULT_WORLD.read_text(encoding="utf-8")


@pytest.mark.parametrize("edit, key", [
    (lambda t: re.sub(r"^wall_height = .*$", "wall_height = 1e308", t, count=1, flags=re.M),
     "wall_height"),
    (lambda t: re.sub(r"^yaw = .*$", "yaw = 1e300", t, count=1, flags=re.M), "yaw"),
    (lambda t: re.sub(r"^at = \[[^\]]*\]", "at = [1e20, 0.0]", t, count=1, flags=re.M), "at"),
])
def test_huge_numbers_are_rejected_in_one_line(tmp_path, edit, key):
    house = tmp_path / "house.toml"
    house.write_text(edit(HOME), encoding="utf-8")
    assert house.read_text() != HOME
    with pytest.raises(WorldError) as error:
        load_world(house)
    message = str(error.value)
    assert message.startswith(f"{house}:") and "\n" not in message
    assert f"'{key}'" in message and "out of range" in message
    assert f"{MAX_MAGNITUDE:g}" in message
