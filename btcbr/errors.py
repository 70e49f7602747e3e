"""Moved to `btcbr.core.errors`; this name stays while other branches still import it."""

from btcbr.core.errors import *  # noqa: F403
from btcbr.core.errors import BtcbrError, printable  # noqa: F401
