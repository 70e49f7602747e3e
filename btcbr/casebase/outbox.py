"""Retains waiting for the fleet's server: a small SQLite file beside the robot.

A robot on a shared PostgreSQL case base must not fail a task, nor forget what it learned,
because the server is away. `CaseBase.retain` puts the executed case here when the server is
unreachable, and sends the queue (oldest first, each entry deleted once its retain committed) on
the next call that reaches the server. A crash between that commit and the delete sends the case
again; retain finds it stored and counts one more use of it: nothing lost, nothing stored twice.
"""

from __future__ import annotations

import os
import sqlite3
from collections.abc import Iterator
from pathlib import Path

from btcbr.core.errors import CaseBaseError

OUTBOX_ENV = "BTCBR_OUTBOX"
OUTBOX_NAME = "outbox.db"


def default_outbox() -> Path:
    """$BTCBR_OUTBOX, else `outbox.db` in the user's data directory."""
    env = os.environ.get(OUTBOX_ENV)
    if env:
        return Path(env)
    import platformdirs

    return Path(platformdirs.user_data_dir("btcbr", appauthor=False)) / OUTBOX_NAME


class Outbox:
    """Documents of cases to retain, in the order they were queued."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._conn = sqlite3.connect(str(self.path), timeout=15, isolation_level=None,
                                         check_same_thread=False)
            self._conn.execute("CREATE TABLE IF NOT EXISTS outbox (seq INTEGER PRIMARY KEY "
                               "AUTOINCREMENT, case_id TEXT NOT NULL, document BLOB NOT NULL)")
        except (OSError, sqlite3.Error) as error:
            raise CaseBaseError(f"cannot open the outbox ({error})",
                                f"set {OUTBOX_ENV} to a file you can write", path=str(path)
                                ) from None

    def put(self, case_id: str, document: bytes) -> None:
        self._conn.execute("INSERT INTO outbox (case_id, document) VALUES (?, ?)",
                           (case_id, document))

    def __len__(self) -> int:
        return self._conn.execute("SELECT count(*) FROM outbox").fetchone()[0]

    def pending(self) -> Iterator[tuple[int, str, bytes]]:
        """(seq, case id, document), oldest first."""
        return iter(self._conn.execute(
            "SELECT seq, case_id, document FROM outbox ORDER BY seq").fetchall())

    def done(self, seq: int) -> None:
        self._conn.execute("DELETE FROM outbox WHERE seq = ?", (seq,))

    def close(self) -> None:
        self._conn.close()
