"""Where cases persist: the `Store` interface and its embedded default, `SqliteStore`.

Retrieval never sees SQL: it asks a store for records and writes through one transaction at a
time (`with store.write() as tx: ...`). A PostgreSQL store for a fleet of robots implements the
same few methods. Every write transaction bumps a revision number, so a process notices that
another one wrote (and reloads its in-memory index) without watching files.
"""

from __future__ import annotations

import sqlite3
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from btcbr.core.errors import CaseBaseError

SCHEMA_VERSION = 1
APPLICATION_ID = 0x62744342  # "btCB": marks the file as a btcbr case base
BUSY_TIMEOUT_MS = 15000
FEATURE_COLUMNS = ("category", "object", "object_state", "container", "location", "user", "time",
                   "num_subtasks")

_SCHEMA = """
CREATE TABLE btcbr_schema (version INTEGER NOT NULL);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE cases (
    id TEXT PRIMARY KEY,
    document BLOB NOT NULL,            -- the RTDL document: the source of truth
    category TEXT NOT NULL, object TEXT NOT NULL, object_state TEXT NOT NULL,
    container TEXT NOT NULL, location TEXT NOT NULL, user TEXT NOT NULL, time TEXT NOT NULL,
    num_subtasks INTEGER NOT NULL,     -- the feature row (derived from the document)
    signature TEXT NOT NULL,           -- the action sequence, one token a line (retain)
    source TEXT NOT NULL,              -- hand-made | adapted | taught
    usage INTEGER NOT NULL DEFAULT 0,  -- times retain found this case again
    created TEXT NOT NULL              -- ISO 8601 UTC
);
"""


@dataclass(frozen=True)
class Record:
    """One stored case: its document, feature values and bookkeeping."""

    id: str
    document: bytes
    values: dict[str, str | int]
    signature: str
    source: str
    usage: int
    created: str


class Transaction(Protocol):
    """The writes allowed inside `Store.write()`; all commit together or not at all."""

    def insert(self, record: Record) -> None: ...
    def add_usage(self, case_id: str, delta: int = 1) -> int: ...
    def delete(self, case_id: str) -> bool: ...
    def records(self) -> Iterator[Record]: ...
    def revision(self) -> int: ...


class Store(Protocol):
    """The storage interface the case base needs (SQLite here; PostgreSQL could follow)."""

    location: str

    def revision(self) -> int: ...
    def records(self) -> Iterator[Record]: ...
    def record(self, case_id: str) -> Record | None: ...
    def write(self) -> AbstractContextManager[Transaction]: ...
    def close(self) -> None: ...


class SqliteStore:
    """A single SQLite file in WAL mode; each write is one `BEGIN IMMEDIATE` transaction."""

    def __init__(self, conn: sqlite3.Connection, location: str) -> None:
        self._conn, self.location = conn, location

    # ------------------------------------------------------------------ opening
    @classmethod
    def open(cls, path: str | Path,
             seed: Callable[[], Sequence[Record]] | None = None) -> SqliteStore:
        """Open (or create and seed) the case base at `path`; bad files raise `CaseBaseError`."""
        path = Path(path).expanduser()
        where = str(path)
        try:
            path.is_dir()
        except OSError as error:  # a name too long for the file system, …
            raise CaseBaseError(f"cannot use this path ({error.strerror})",
                                "give another --db path", path=where) from None
        if path.is_dir():
            raise CaseBaseError("is a folder, not a case base file",
                                "give a file path (e.g. cases.db)", path=where)
        if not path.parent.is_dir():
            raise CaseBaseError("its folder does not exist",
                                "create the folder or give another --db path", path=where)
        try:
            conn = sqlite3.connect(str(path), timeout=BUSY_TIMEOUT_MS / 1000,
                                   isolation_level=None, check_same_thread=False)
        except sqlite3.Error as error:
            raise CaseBaseError(f"cannot open the case base ({error})",
                                "check the path and its permissions", path=where) from None
        store = cls(conn, where)
        try:
            conn.execute(f"PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}")
            store._check_or_create(seed)
            try:
                conn.execute("PRAGMA journal_mode = WAL")
            except sqlite3.OperationalError:
                pass  # a read-only file still reads; its writes say so (`_write_error`)
            conn.execute("PRAGMA synchronous = NORMAL")
        except sqlite3.DatabaseError as error:
            conn.close()
            if "not a database" in str(error) or "malformed" in str(error):
                raise CaseBaseError("not a btcbr case base (not an SQLite database)",
                                    "give another --db path", path=where) from None
            raise CaseBaseError(f"cannot open the case base ({error})",
                                "check the path and its permissions", path=where) from None
        except BaseException:
            conn.close()
            raise
        return store

    def _check_or_create(self, seed: Callable[[], Sequence[Record]] | None) -> None:
        if self._version() is not None:
            self._check_version()
            return
        seeds = list(seed()) if seed else []  # read the files before taking the write lock
        with self._transaction():
            if self._version() is not None:  # another process created it meanwhile
                return
            tables = self._conn.execute(
                "SELECT count(*) FROM sqlite_master WHERE type = 'table'").fetchone()[0]
            if tables:
                raise CaseBaseError("not a btcbr case base (an SQLite file with other tables)",
                                    "give another --db path", path=self.location)
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    self._conn.execute(statement)
            self._conn.execute("INSERT INTO btcbr_schema VALUES (?)", (SCHEMA_VERSION,))
            self._conn.execute("INSERT INTO meta VALUES ('revision', '0')")
            self._conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")
            for record in seeds:
                _insert(self._conn, record)
        self._check_version()

    def _version(self) -> int | None:
        row = self._conn.execute(
            "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'btcbr_schema'"
        ).fetchone()
        if row is None:
            return None
        got = self._conn.execute("SELECT max(version) FROM btcbr_schema").fetchone()[0]
        return int(got) if got is not None else 0

    def _check_version(self) -> None:
        version = self._version()
        if version is None or version < 1:
            raise CaseBaseError("not a btcbr case base (no schema version)",
                                "give another --db path", path=self.location)
        if version > SCHEMA_VERSION:
            raise CaseBaseError(f"written by a newer btcbr (schema {version}, this btcbr "
                                f"reads {SCHEMA_VERSION})", "upgrade btcbr",
                                path=self.location)

    # ------------------------------------------------------------------ reading
    def revision(self) -> int:
        with self._reading():
            return _revision(self._conn)

    def records(self) -> Iterator[Record]:
        with self._reading():
            return iter(list(_records(self._conn)))

    def record(self, case_id: str) -> Record | None:
        with self._reading():
            return next(_records(self._conn, case_id), None)

    @contextmanager
    def _reading(self) -> Iterator[None]:
        """A read SQLite refuses (a damaged file) becomes one line, not a traceback."""
        try:
            yield
        except sqlite3.DatabaseError as error:
            raise CaseBaseError(f"the case base is damaged ({error})",
                                "restore it from a backup, or give another --db path (a new "
                                "file is seeded from cases/)", path=self.location) from None

    def integrity(self) -> str:
        return self._conn.execute("PRAGMA integrity_check").fetchone()[0]

    # ------------------------------------------------------------------ writing
    @contextmanager
    def write(self) -> Iterator[_SqliteTransaction]:
        """One write transaction; the revision goes up by one when it commits."""
        with self._transaction():
            tx = _SqliteTransaction(self._conn)
            yield tx
            self._conn.execute(
                "UPDATE meta SET value = CAST(value AS INTEGER) + 1 WHERE key = 'revision'")

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        for attempt in range(5):  # busy_timeout waits; retry if SQLite still says busy
            try:
                self._conn.execute("BEGIN IMMEDIATE")
                break
            except sqlite3.OperationalError as error:
                if "locked" not in str(error) and "busy" not in str(error) or attempt == 4:
                    raise self._write_error(error) from None
                time.sleep(0.05 * (attempt + 1))
        try:
            yield
            self._conn.execute("COMMIT")
        except sqlite3.DatabaseError as error:
            self._rollback()
            raise self._write_error(error) from None
        except BaseException:
            self._rollback()
            raise

    def _rollback(self) -> None:
        try:
            self._conn.execute("ROLLBACK")
        except sqlite3.Error:
            pass  # SQLite already rolled back (e.g. after a full disk)

    def _write_error(self, error: sqlite3.Error) -> CaseBaseError:
        """The one-line error for a write SQLite refused (read-only, busy, full, corrupt)."""
        text = str(error)
        if "readonly" in text or "read-only" in text:
            return CaseBaseError("the case base is read-only, nothing was changed",
                                 "make the file (and its folder) writable or give another "
                                 "--db path", path=self.location)
        if "locked" in text or "busy" in text:
            return CaseBaseError(f"the case base is busy ({text})",
                                 "try again when the other btcbr is done", path=self.location)
        return CaseBaseError(f"cannot write the case base ({text}), nothing was changed",
                             "check the disk and the file, or give another --db path",
                             path=self.location)

    def close(self) -> None:
        self._conn.close()


class _SqliteTransaction:
    def __init__(self, conn: sqlite3.Connection) -> None:
        self._conn = conn

    def insert(self, record: Record) -> None:
        _insert(self._conn, record)

    def add_usage(self, case_id: str, delta: int = 1) -> int:
        self._conn.execute("UPDATE cases SET usage = usage + ? WHERE id = ?", (delta, case_id))
        row = self._conn.execute("SELECT usage FROM cases WHERE id = ?", (case_id,)).fetchone()
        return int(row[0]) if row else 0

    def delete(self, case_id: str) -> bool:
        return self._conn.execute("DELETE FROM cases WHERE id = ?", (case_id,)).rowcount > 0

    def records(self) -> Iterator[Record]:
        return _records(self._conn)

    def revision(self) -> int:
        return _revision(self._conn)


def _insert(conn: sqlite3.Connection, r: Record) -> None:
    values = [r.values.get(c, "") for c in FEATURE_COLUMNS]
    conn.execute(
        f"INSERT INTO cases (id, document, {', '.join(FEATURE_COLUMNS)}, signature, source, "
        f"usage, created) VALUES ({', '.join('?' * (len(FEATURE_COLUMNS) + 6))})",
        (r.id, r.document, *values, r.signature, r.source, r.usage, r.created))


def _revision(conn: sqlite3.Connection) -> int:
    row = conn.execute("SELECT value FROM meta WHERE key = 'revision'").fetchone()
    try:
        return int(row[0]) if row else 0
    except (TypeError, ValueError):
        raise sqlite3.DatabaseError(f"its revision is {row[0]!r}, not a number") from None


def _records(conn: sqlite3.Connection, case_id: str | None = None) -> Iterator[Record]:
    sql = (f"SELECT id, document, {', '.join(FEATURE_COLUMNS)}, signature, source, usage, "
           "created FROM cases")
    if case_id is not None:  # "" is an id like any other (it matches nothing)
        rows = conn.execute(sql + " WHERE id = ?", (case_id,))
    else:
        rows = conn.execute(sql + " ORDER BY id")
    for row in rows.fetchall():
        yield _record_of(row)


def _record_of(row: tuple) -> Record:
    """A row as a `Record`, or `sqlite3.DatabaseError` for a row edited by hand into nonsense
    (a number column holding text, text where the document belongs …)."""
    n = len(FEATURE_COLUMNS)
    values = dict(zip(FEATURE_COLUMNS, row[2:2 + n], strict=True))
    for column, value in values.items():
        wanted = int if column == "num_subtasks" else str
        if not isinstance(value, wanted) or isinstance(value, bool):
            raise sqlite3.DatabaseError(f"case {row[0]!r}: {column} is {value!r}")
    document, usage = row[1], row[4 + n]
    if not isinstance(document, bytes) or not isinstance(usage, int):
        raise sqlite3.DatabaseError(f"case {row[0]!r}: its document or usage has the wrong type")
    if not all(isinstance(v, str) for v in (row[0], row[2 + n], row[3 + n], row[5 + n])):
        raise sqlite3.DatabaseError(f"case {row[0]!r}: a text column holds something else")
    return Record(row[0], document, values, row[2 + n], row[3 + n], usage, row[5 + n])
