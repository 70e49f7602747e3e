"""Moved to `btcbr.core.robot`; this name stays while other branches still import it."""

from btcbr.core.robot import *  # noqa: F403
from btcbr.core.robot import REASONS, SKILLS, TICK_SECONDS, State  # noqa: F401
