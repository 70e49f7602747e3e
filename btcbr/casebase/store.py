"""Where cases persist: the `Store` protocol, its SQL shared by both backends, and `SqliteStore`.

Retrieval never sees SQL: it asks a store for the packed features (`features()`, one read at
open), the rows changed since a revision (`changes()`, to follow other processes' writes), one
full record when a case is retrieved, and writes through one transaction at a time
(`with store.write() as tx: ...`). SQLite (one file, the embedded default) and PostgreSQL
(`pgstore.PostgresStore`, a fleet's shared base) implement the same methods with the same SQL.

Writers are serialised: a write transaction starts by bumping the revision (SQLite: `BEGIN
IMMEDIATE`; PostgreSQL: the revision row's lock), so the index it syncs inside the transaction is
the whole truth, and a free id it picks cannot be taken meanwhile (the id is also the primary
key). Each row carries the revision that last wrote it and each removal leaves a tombstone, so a
reader catches up with `changes(since)` instead of re-reading everything.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import threading
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import AbstractContextManager, contextmanager, nullcontext
from dataclasses import dataclass
from functools import cached_property
from operator import itemgetter
from pathlib import Path
from typing import Any, Protocol

from btcbr.casebase.packed import (
    FEATURE_COLUMNS,
    Features,
    build,
    joined,
    pack,
    unpack,
    updated,
)
from btcbr.core.errors import CaseBaseError

SCHEMA_VERSION = 2
APPLICATION_ID = 0x62744342  # "btCB": marks the file as a btcbr case base
BUSY_TIMEOUT_MS = 15000
BATCH = 2000  # rows per executemany / IN (...) list
STALE = 0.1  # a snapshot older than this share of changed rows is rebuilt at open

_COLUMNS = ", ".join(f'"{c}"' if c == "user" else c for c in FEATURE_COLUMNS)
_RECORD = f"id, document, {_COLUMNS}, signature, source, usage, created"
INSERTED = f"{_RECORD}, rev, content"  # the columns an insert writes
_ENTRY = f"id, {_COLUMNS}, usage"

# Version 1 (SQLite only) is the base table; each later version is what the migration adds.
SCHEMA_V1 = """
CREATE TABLE btcbr_schema (version INTEGER NOT NULL);
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE cases (
    id TEXT PRIMARY KEY,
    document {blob} NOT NULL,          -- the RTDL document: the source of truth
    category TEXT NOT NULL, object TEXT NOT NULL, object_state TEXT NOT NULL,
    container TEXT NOT NULL, location TEXT NOT NULL, "user" TEXT NOT NULL, time TEXT NOT NULL,
    num_subtasks INTEGER NOT NULL,     -- the feature row (derived from the document)
    signature TEXT NOT NULL,           -- the action sequence, one token a line (retain)
    source TEXT NOT NULL,              -- hand-made | adapted | taught
    usage BIGINT NOT NULL DEFAULT 0,   -- times retain found this case again
    created TEXT NOT NULL              -- ISO 8601 UTC
)
"""
SCHEMA_V2 = """
ALTER TABLE cases ADD COLUMN rev BIGINT NOT NULL DEFAULT 0;       -- revision of its last write
ALTER TABLE cases ADD COLUMN content TEXT NOT NULL DEFAULT '';    -- features + actions, hashed
CREATE INDEX cases_rev ON cases (rev);
CREATE INDEX cases_content ON cases (content);
CREATE TABLE removed (id TEXT NOT NULL, rev BIGINT NOT NULL);      -- tombstones, for changes()
CREATE INDEX removed_rev ON removed (rev);
CREATE TABLE snapshot (one INTEGER PRIMARY KEY CHECK (one = 1), revision BIGINT NOT NULL,
                       data {blob} NOT NULL)                       -- packed.Features
"""
# Rows on their way in (an import's, a copy's): this connection's own table, outside any lock,
# numbered in the order they came (`n`: the first of two with the same content is the one kept)
STAGING = """
CREATE {temp}TABLE {schema}btcbr_staged (
    n {serial} PRIMARY KEY, id TEXT NOT NULL, document {blob} NOT NULL,
    category TEXT NOT NULL, object TEXT NOT NULL, object_state TEXT NOT NULL,
    container TEXT NOT NULL, location TEXT NOT NULL, "user" TEXT NOT NULL, time TEXT NOT NULL,
    num_subtasks INTEGER NOT NULL, signature TEXT NOT NULL, source TEXT NOT NULL,
    usage BIGINT NOT NULL, created TEXT NOT NULL, content TEXT NOT NULL)
"""
STAGED = f"{_RECORD}, content"  # the columns a staged row fills (`Row`)
_FROM_STAGED = ", ".join(f"s.{c}" for c in _RECORD.split(", "))
_NEW = ("NOT EXISTS (SELECT 1 FROM cases c WHERE c.id = s.id) "  # a staged row s is new
        "AND NOT EXISTS (SELECT 1 FROM cases c WHERE c.content = s.content) "
        "AND NOT EXISTS (SELECT 1 FROM btcbr_staged t WHERE t.content = s.content AND t.n < s.n)")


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

    @cached_property
    def content(self) -> str:
        """What makes two cases the same case whatever their ids (import skips those)."""
        return content_key(self.values, self.signature)


_JSON = json.JSONEncoder(ensure_ascii=False).encode  # as json.dumps(…, ensure_ascii=False)
_QUOTE = json.encoder.encode_basestring  # a string as `_JSON` writes it (C)
_SCALAR: dict[type, Callable[[Any], str]] = {str: _QUOTE, int: int.__repr__}  # as `_JSON` writes
Row = tuple  # a record as written: the `_RECORD` columns, then its content key
# a row's (id, *FEATURE_COLUMNS, usage): as `packed.build` takes it
row_entry = itemgetter(0, *range(2, 2 + len(FEATURE_COLUMNS)), 4 + len(FEATURE_COLUMNS))


def row_of(record: Record) -> Row:
    return (record.id, record.document, *(record.values.get(c, "") for c in FEATURE_COLUMNS),
            record.signature, record.source, record.usage, record.created, record.content)


def content_key(values: dict[str, str | int], signature: str) -> str:
    """The SHA-1 of `[sorted(values.items()), signature]` as JSON (ensure_ascii off). The text
    is written here as `_JSON` would write it, strings and ints directly (a million rows:
    the encoder's own set-up costs more than the writing); any other value by `_JSON`. The
    usual values (the feature columns, num_subtasks an int) fill one template (`_USUAL`):
    a third of the cost of writing each pair."""
    if values.keys() == _USUAL_KEYS and type(count := values["num_subtasks"]) is int:
        quoted: list[str | int] = [*map(_QUOTE, _USUAL_TEXTS(values))]
        quoted.insert(_USUAL_COUNT, count)
        text = _USUAL % (*quoted, _QUOTE(signature))
    else:
        pairs = ", ".join([f"[{_QUOTE(k)}, {_SCALAR.get(type(v), _JSON)(v)}]"
                           for k, v in sorted(values.items())])
        text = f"[[{pairs}], {_QUOTE(signature)}]"
    return hashlib.sha1(text.encode()).hexdigest()


_USUAL_ORDER = sorted(FEATURE_COLUMNS)  # (the pairs in `content_key`'s sorted order)
_USUAL_KEYS = frozenset(FEATURE_COLUMNS)
_USUAL_COUNT = _USUAL_ORDER.index("num_subtasks")
_USUAL_TEXTS = itemgetter(*(k for k in _USUAL_ORDER if k != "num_subtasks"))
_USUAL = "[[" + ", ".join(f"[{_QUOTE(k)}, %s]" for k in _USUAL_ORDER) + "], %s]"


@dataclass(frozen=True)
class Entry:
    """A case as the index sees it: id, feature values, usage."""

    id: str
    values: dict[str, str | int]
    usage: int


@dataclass(frozen=True)
class Changes:
    """What was written after revision `since`, up to `revision`: tombstones first."""

    revision: int
    removed: tuple[str, ...]
    entries: tuple[Entry, ...]


class Unavailable(CaseBaseError):
    """The store cannot be reached now (a server went away); what was read stays usable."""


class Transaction(Protocol):
    """The writes allowed inside `Store.write()`; all commit together or not at all."""

    revision: int  # the revision this transaction commits as

    def insert(self, record: Record) -> None: ...
    def insert_many(self, records: Sequence[Record]) -> None: ...
    def clash(self) -> str | None: ...
    def merge_staged(self) -> int: ...
    def keep_features(self, added: Features) -> Features | None: ...
    def add_usage(self, case_id: str, delta: int = 1) -> int: ...
    def delete(self, case_id: str) -> bool: ...
    def changes(self, since: int) -> Changes: ...
    def signatures(self, ids: Iterable[str]) -> dict[str, str]: ...
    def referrers(self, case_id: str) -> list[str]: ...


class Store(Protocol):
    """The storage interface the case base needs (SQLite and PostgreSQL)."""

    location: str  # for messages: a path, or a URL without its password

    def revision(self) -> int: ...
    def features(self) -> Features: ...
    def changes(self, since: int) -> Changes: ...
    def behind(self, since: int) -> int: ...
    def records(self) -> Iterator[Record]: ...
    def record(self, case_id: str) -> Record | None: ...
    def write(self) -> AbstractContextManager[Transaction]: ...
    def staging(self) -> AbstractContextManager[Staging]: ...
    def snapshot(self, kept: Features | None = None) -> Features: ...
    def close(self) -> None: ...


class Staging(Protocol):
    """Rows waiting to be written (`Store.staging()`), in the order they are added; a write
    transaction then merges them (`Transaction.merge_staged`), and may go on adding and merging
    more before it commits. Adding takes no lock. No id comes twice (the callers' rule: an
    import refuses an id given twice, a copy reads a store's rows)."""

    def add(self, rows: Sequence[Row]) -> None: ...


Seed = Callable[[], Sequence[Record]]


class SqlStore:
    """What SQLite and PostgreSQL share: the queries (written with `?`), the snapshot policy.

    A backend gives a connection (`execute`-able), its placeholder, its transactions and its
    error mapping (`_reading`, `_write_error`)."""

    placeholder = "?"
    _bump = ("UPDATE meta SET value = CAST(CAST(value AS BIGINT) + 1 AS TEXT) "
             "WHERE key = 'revision' RETURNING value")

    def __init__(self, conn: Any, location: str) -> None:
        self._conn, self.location = conn, location

    def _sql(self, sql: str) -> str:
        return sql if self.placeholder == "?" else sql.replace("?", self.placeholder)

    def _execute(self, sql: str, params: Sequence = ()) -> Any:
        return self._conn.execute(self._sql(sql), params)

    def _executemany(self, sql: str, rows: Sequence[Sequence]) -> None:
        self._conn.executemany(sql, rows)

    def _stream(self, sql: str, params: Sequence = ()) -> Iterator[tuple]:
        return iter(self._execute(sql, params))

    def _fetch_blob(self, sql: str) -> tuple | None:
        """One row holding a large binary value (the packed features)."""
        return self._execute(sql).fetchone()

    def _insert(self, rows: Sequence[Sequence]) -> None:
        """Rows of (`_RECORD` columns, rev, content) into `cases`, in one batch."""
        self._executemany(self._sql(f"INSERT INTO cases ({INSERTED}) VALUES "
                                    f"({', '.join('?' * (len(FEATURE_COLUMNS) + 8))})"), rows)

    def _stage(self, rows: Sequence[Row]) -> None:
        """Rows (`STAGED` columns) into the staging table, in one batch."""
        self._executemany(self._sql(f"INSERT INTO btcbr_staged ({STAGED}) VALUES "
                                    f"({', '.join('?' * (len(FEATURE_COLUMNS) + 7))})"), rows)

    # ------------------------------------------------------------------ schema
    def _create(self, seeds: Sequence[Record]) -> None:
        """Inside a write lock on an empty database: every version's tables, then the seeds."""
        blob = self._blob
        for statement in (SCHEMA_V1 + ";" + SCHEMA_V2).format(blob=blob).split(";"):
            statement = "\n".join(line.split("--")[0] for line in statement.splitlines())
            if statement.strip():
                self._execute(statement)
        self._execute("INSERT INTO btcbr_schema VALUES (?)", (SCHEMA_VERSION,))
        self._execute("INSERT INTO meta VALUES ('revision', '1')")
        _SqlTransaction(self, 1).insert_many(seeds)

    def _migrate(self, version: int) -> None:
        """Bring a version-`version` schema to `SCHEMA_VERSION` (inside a write lock)."""
        if version < 2:
            for statement in SCHEMA_V2.format(blob=self._blob).split(";"):
                statement = "\n".join(line.split("--")[0] for line in statement.splitlines())
                if statement.strip():
                    self._execute(statement)
            rows = self._execute(f"SELECT id, {_COLUMNS}, signature FROM cases").fetchall()
            keyed = [(content_key(dict(zip(FEATURE_COLUMNS, r[1:-1], strict=True)), r[-1]),
                      r[0]) for r in rows]
            self._executemany(self._sql("UPDATE cases SET content = ? WHERE id = ?"), keyed)
        self._execute("UPDATE btcbr_schema SET version = ?", (SCHEMA_VERSION,))

    def _check_version(self, version: int | None) -> None:
        if version is None or version < 1:
            raise CaseBaseError("not a btcbr case base (no schema version)",
                                "give another --db", path=self.location)
        if version > SCHEMA_VERSION:
            raise CaseBaseError(f"written by a newer btcbr (schema {version}, this btcbr "
                                f"reads {SCHEMA_VERSION})", "upgrade btcbr",
                                path=self.location)

    # ------------------------------------------------------------------ reading
    def revision(self) -> int:
        with self._reading():
            return _revision(self)

    def records(self) -> Iterator[Record]:
        with self._reading():
            rows = self._execute(f"SELECT {_RECORD} FROM cases ORDER BY id").fetchall()
            return iter([self._record_of(row) for row in rows])

    def record(self, case_id: str) -> Record | None:
        with self._reading():
            row = self._execute(f"SELECT {_RECORD} FROM cases WHERE id = ?",
                                (case_id,)).fetchone()
            return self._record_of(row) if row else None

    def changes(self, since: int) -> Changes:
        with self._reading():
            return _changes(self, since)

    def behind(self, since: int) -> int:
        """How many rows were written or removed after revision `since` (index counts)."""
        with self._reading():
            return _behind(self, since)

    def features(self) -> Features:
        """The packed features, taken at some revision ≤ now (apply `changes` from there).

        A missing snapshot, or one older than `STALE` of the rows, is rebuilt and kept."""
        with self._reading():
            packed = self._kept()
            if packed is not None and _behind(self, packed.revision) <= max(
                    1000, STALE * len(packed)):
                return packed
        return self.snapshot(packed)

    def snapshot(self, kept: Features | None = None) -> Features:
        """Pack every feature row at one revision and keep it (best effort: a read-only base
        still opens, from its rows). From the snapshot kept (`kept`: one just read, not read
        again), when fewer rows changed since than it holds, only the changed rows are read
        (`packed.updated`): an import of a few thousand cases into a million does not re-read
        the million."""
        self._analyze()
        with self._reading(), self._consistent():
            revision = _revision(self)
            if kept is None:
                kept = self._kept()
            try:
                if kept is not None and _behind(self, kept.revision) <= len(kept):
                    since = (kept.revision,)
                    removed = [r[0] for r in self._execute(
                        "SELECT id FROM removed WHERE rev > ?", since).fetchall()]
                    features = updated(kept, revision, removed, list(self._stream(
                        f"SELECT {_ENTRY} FROM cases WHERE rev > ?", since)))
                else:
                    features = build(revision, self._stream(f"SELECT {_ENTRY} FROM cases"))
            except (TypeError, ValueError, OverflowError) as error:  # a row edited by hand
                raise CaseBaseError(f"the case base is damaged (a feature row: {error})",
                                    "restore it from a backup, or give another --db",
                                    path=self.location) from None
        try:
            with self._transaction():
                self._keep(features)
        except CaseBaseError:
            pass
        return features

    def _keep(self, features: Features) -> None:
        """Store `features` as the snapshot (unless a newer one is kept already)."""
        self._execute("INSERT INTO snapshot (one, revision, data) VALUES (1, ?, ?) "
                      "ON CONFLICT (one) DO UPDATE SET revision = excluded.revision, "
                      "data = excluded.data WHERE excluded.revision >= snapshot.revision",
                      (features.revision, pack(features)))

    def _kept(self) -> Features | None:
        row = self._fetch_blob("SELECT data FROM snapshot")
        return unpack(row[0]) if row else None

    # ------------------------------------------------------------------ writing
    @contextmanager
    def write(self) -> Iterator[_SqlTransaction]:
        """One write transaction, committed as the next revision."""
        with self._transaction():
            row = self._execute(self._bump).fetchone()
            yield _SqlTransaction(self, int(row[0]))

    @contextmanager
    def staging(self) -> Iterator[_Staging]:
        """A staging table for rows on their way in (dropped on exit, merged or not). It is
        this connection's own (a temporary table) and filling it takes no lock, so an import
        stages each file's row while it checks the others, and only the merge waits for the
        other writers."""
        with self._staging_errors():
            self._unstage()
            self._stage_table()
        try:
            with self._bulk():
                try:
                    yield _Staging(self)
                finally:  # (dropped while the backend's bulk work ends: SQLite's checkpoint)
                    self._unstage()
        finally:
            self._unstage()  # (`_bulk` itself failed)

    # backend hooks -------------------------------------------------------------
    def _stage_table(self) -> None:
        """Create the staging table (a temporary one: this connection's own)."""
        self._execute(STAGING.format(temp="TEMP ", schema="", blob=self._blob,
                                     serial=self._serial))

    def _unstage(self) -> None:
        """Drop the staging table, if there is one."""
        try:
            self._execute("DROP TABLE IF EXISTS btcbr_staged")
        except Exception:  # noqa: BLE001 - the connection is gone: so is its table
            pass

    _staged_index = "btcbr_staged_content"  # the staging table's index, as CREATE INDEX names it
    _insert_new = "INSERT INTO"  # how the merge inserts rows that conflict with none
    _count_first = False  # whether the merge counts the new rows first (`merge_staged`)
    _blob = "BLOB"
    _serial = "INTEGER"  # SQLite: INTEGER PRIMARY KEY numbers the rows as they come

    _error: type[Exception] = Exception  # what the backend's driver raises

    def _bulk(self) -> AbstractContextManager[None]:
        """While rows are staged (and merged): how the backend writes many rows at once."""
        return nullcontext()

    def _analyze(self) -> None:
        """After many rows were written (before a snapshot): the planner's statistics."""

    @contextmanager
    def _staging_errors(self) -> Iterator[None]:
        """A refused write into the staging table: the backend's one-line write error."""
        try:
            yield
        except self._error as error:
            raise self._write_error(error) from None

    def _write_error(self, error: Any) -> CaseBaseError:
        raise NotImplementedError

    def _transaction(self) -> AbstractContextManager[None]:
        raise NotImplementedError

    def _consistent(self) -> AbstractContextManager[None]:
        raise NotImplementedError

    def _reading(self) -> AbstractContextManager[None]:
        raise NotImplementedError

    def _record_of(self, row: Sequence) -> Record:
        n = len(FEATURE_COLUMNS)
        values = dict(zip(FEATURE_COLUMNS, row[2:2 + n], strict=True))
        return Record(row[0], bytes(row[1]), values, row[2 + n], row[3 + n], row[4 + n],
                      row[5 + n])

    def close(self) -> None:
        self._conn.close()


class _SqlTransaction:
    def __init__(self, store: SqlStore, revision: int) -> None:
        self._store, self.revision = store, revision
        self._execute = store._execute
        self._merged = 0  # the staged rows numbered up to this one are merged

    def insert(self, record: Record) -> None:
        self.insert_many([record])

    def insert_many(self, records: Sequence[Record]) -> None:
        self.insert_rows([row_of(r) for r in records])

    def insert_rows(self, rows: Sequence[Row]) -> None:
        for start in range(0, len(rows), BATCH):
            self._store._insert([(*r[:-1], self.revision, r[-1])
                                 for r in rows[start:start + BATCH]])

    def clash(self) -> str | None:
        """The first staged id not merged yet that is stored with other content (an error for
        the caller)."""
        row = self._execute("SELECT s.id FROM btcbr_staged s JOIN cases c ON c.id = s.id "
                            "WHERE s.n > ? AND c.content <> s.content ORDER BY s.n LIMIT 1",
                            (self._merged,)).fetchone()
        return row[0] if row else None

    def merge_staged(self) -> int:
        """Write the rows staged since the last merge of this transaction that are new (neither
        their id nor their content stored, and no earlier staged row with their content), in
        the order staged; how many. (The index that finds an earlier one is built by the first
        merge: at once, cheaper than as rows come; rows staged after it are indexed as added.)

        SQLite (`_count_first`) counts the new ones first: when all are new (an import of cases
        not stored yet), the range is copied as it is, because its INSERT ... SELECT that reads
        `cases` writes the selected rows to a temporary table first, every document moved
        twice. (PostgreSQL reads its snapshot: counting first would cost a pass more.)"""
        upto = self._execute("SELECT coalesce(max(n), 0) FROM btcbr_staged").fetchone()[0]
        if upto == self._merged:
            return 0
        self._execute(f"CREATE INDEX IF NOT EXISTS {self._store._staged_index} "
                      "ON btcbr_staged (content)")
        span = (self._merged, upto)
        all_new = False
        if self._store._count_first:
            staged, new = self._execute(
                f"SELECT count(*), coalesce(sum(CASE WHEN {_NEW} THEN 1 ELSE 0 END), 0) "
                "FROM btcbr_staged s WHERE s.n > ? AND s.n <= ?", span).fetchone()
            all_new = new == staged
        written = self._execute(
            f"{self._store._insert_new} cases ({INSERTED}) SELECT {_FROM_STAGED}, ?, s.content "
            "FROM btcbr_staged s WHERE s.n > ? AND s.n <= ? "
            f"{'' if all_new else f'AND {_NEW} '}ORDER BY s.n", (self.revision, *span)).rowcount
        self._merged = upto
        return written

    def keep_features(self, added: Features) -> Features | None:
        """The features at this transaction's revision, kept as the snapshot in it: the
        snapshot stored plus `added`, those of the rows this transaction inserted (in the
        order inserted, and nothing else written): what `Store.snapshot` would pack after
        the commit, without reading the rows back. None when the stored snapshot misses
        other writes too (then `Store.snapshot` after the commit reads what changed)."""
        store = self._store
        kept = store._kept()
        if kept is None or _behind(store, kept.revision) != len(added):
            return None
        store._analyze()
        features = joined(kept, added, self.revision)
        store._keep(features)
        return features

    def add_usage(self, case_id: str, delta: int = 1) -> int:
        row = self._execute("UPDATE cases SET usage = usage + ?, rev = ? WHERE id = ? "
                            "RETURNING usage", (delta, self.revision, case_id)).fetchone()
        return int(row[0]) if row else 0

    def delete(self, case_id: str) -> bool:
        gone = self._execute("DELETE FROM cases WHERE id = ? RETURNING id",
                             (case_id,)).fetchone() is not None
        if gone:
            self._execute("INSERT INTO removed VALUES (?, ?)", (case_id, self.revision))
        return gone

    def changes(self, since: int) -> Changes:
        return _changes(self._store, since)

    def signatures(self, ids: Iterable[str]) -> dict[str, str]:
        return dict(self._where_in("SELECT id, signature FROM cases", "id", ids))

    def referrers(self, case_id: str) -> list[str]:
        """The cases whose sub-tasks refer to `case_id` (a 'name->id' token in the signature)."""
        rows = self._execute("SELECT id, signature FROM cases WHERE id <> ? AND signature LIKE ? "
                             "ESCAPE '\\'", (case_id, f"%->{_like(case_id)}%")).fetchall()
        return sorted(cid for cid, sig in rows if f"->{case_id}\n" in sig + "\n")

    def _where_in(self, select: str, column: str, keys: Iterable[str]) -> list[tuple]:
        keys, out = list(dict.fromkeys(keys)), []
        for start in range(0, len(keys), BATCH):
            chunk = keys[start:start + BATCH]
            out += self._execute(f"{select} WHERE {column} IN ({', '.join('?' * len(chunk))})",
                                 chunk).fetchall()
        return out


class _Staging:
    def __init__(self, store: SqlStore) -> None:
        self._store = store

    def add(self, rows: Sequence[Row]) -> None:
        with self._store._staging_errors():
            for start in range(0, len(rows), BATCH):
                self._store._stage(rows[start:start + BATCH])


def _checkpoint(path: str) -> None:
    """Copy the WAL's pages into the database file, from a connection of its own (best
    effort: a later commit's checkpoint does what this one could not)."""
    try:
        conn = sqlite3.connect(path, timeout=BUSY_TIMEOUT_MS / 1000)
        try:
            conn.execute("PRAGMA wal_checkpoint(PASSIVE)")
        finally:
            conn.close()
    except sqlite3.Error:
        pass


def _like(text: str) -> str:
    return text.replace("\\", "\\\\").replace("%", "\\%").replace("_", "\\_")


def _revision(store: SqlStore) -> int:
    row = store._execute("SELECT value FROM meta WHERE key = 'revision'").fetchone()
    try:
        return int(row[0]) if row else 0
    except (TypeError, ValueError):
        raise sqlite3.DatabaseError(f"its revision is {row[0]!r}, not a number") from None


def _behind(store: SqlStore, since: int) -> int:
    return int(store._execute("SELECT (SELECT count(*) FROM cases WHERE rev > ?) + "
                              "(SELECT count(*) FROM removed WHERE rev > ?)",
                              (since, since)).fetchone()[0])


def _changes(store: SqlStore, since: int) -> Changes:
    revision = _revision(store)
    removed = store._execute("SELECT id FROM removed WHERE rev > ? ORDER BY rev",
                             (since,)).fetchall()
    rows = store._execute(f"SELECT {_ENTRY} FROM cases WHERE rev > ? ORDER BY rev, id",
                          (since,)).fetchall()
    n = len(FEATURE_COLUMNS)
    return Changes(revision, tuple(r[0] for r in removed),
                   tuple(Entry(r[0], dict(zip(FEATURE_COLUMNS, r[1:1 + n], strict=True)),
                               int(r[1 + n])) for r in rows))


# ---------------------------------------------------------------------- SQLite
class SqliteStore(SqlStore):
    """A single SQLite file in WAL mode; each write is one `BEGIN IMMEDIATE` transaction."""

    _error = sqlite3.DatabaseError
    # The merge's NOT EXISTS leave no row that conflicts; saying OR IGNORE tells SQLite the
    # statement cannot fail half-way, so it keeps no statement journal of the pages it changes
    # (a temporary file that took a write of every page the merge touched)
    _insert_new = "INSERT OR IGNORE INTO"
    _count_first = True

    @classmethod
    def open(cls, path: str | Path, seed: Seed | None = None, *,
             readonly: bool = False) -> SqliteStore:
        """Open (or create and seed) the case base at `path`; bad files raise `CaseBaseError`.
        `readonly`: for a command that only reads, an existing file is opened read-only, so a
        case base in a read-only file and folder still lists and shows."""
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
        if readonly and path.is_file():
            found = cls._open_readonly(path)
            if found is not None:
                return found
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
            if "readonly" in str(error):
                raise CaseBaseError("the case base is read-only (the file or its folder), "
                                    "and this command writes", "make them writable or give "
                                    "another --db path", path=where) from None
            raise CaseBaseError(f"cannot open the case base ({error})",
                                "check the path and its permissions", path=where) from None
        except BaseException:
            conn.close()
            raise
        return store

    @classmethod
    def _open_readonly(cls, path: Path) -> SqliteStore | None:
        """`mode=ro`: SQLite writes nothing. A WAL file in a read-only folder cannot get its
        shared-memory index (-shm) there: then `immutable=1`, which reads the file as it is
        (nothing can write in that folder meanwhile). None: no btcbr tables or an older schema
        (the writable open creates, migrates or explains)."""
        where, uri = str(path), path.resolve().as_uri()
        for flags in ("mode=ro", "mode=ro&immutable=1"):
            conn = sqlite3.connect(f"{uri}?{flags}", uri=True, isolation_level=None,
                                   timeout=BUSY_TIMEOUT_MS / 1000, check_same_thread=False)
            store = cls(conn, where)
            try:
                version = store._version()
            except sqlite3.OperationalError as error:
                conn.close()
                if "readonly" in str(error) or "unable to open" in str(error):
                    continue  # no -shm can be made here: read it immutable
                raise CaseBaseError(f"cannot open the case base ({error})",
                                    "check the path and its permissions", path=where) from None
            except sqlite3.DatabaseError:
                conn.close()
                raise CaseBaseError("not a btcbr case base (not an SQLite database)",
                                    "give another --db path", path=where) from None
            if version is None or version < SCHEMA_VERSION:
                conn.close()
                return None
            try:
                store._check_version(version)
            except BaseException:
                conn.close()
                raise
            return store
        raise CaseBaseError("cannot read the case base read-only",
                            "check the file's permissions", path=where)

    def _check_or_create(self, seed: Seed | None) -> None:
        version = self._version()
        if version is not None:
            self._check_version(version)
            if version < SCHEMA_VERSION:
                with self._transaction():
                    if (self._version() or 0) < SCHEMA_VERSION:  # not migrated meanwhile
                        self._migrate(self._version() or 0)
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
            self._create(seeds)
            self._conn.execute(f"PRAGMA application_id = {APPLICATION_ID}")

    def _version(self) -> int | None:
        row = self._conn.execute(
            "SELECT 1 FROM sqlite_master WHERE type = 'table' AND name = 'btcbr_schema'"
        ).fetchone()
        if row is None:
            return None
        got = self._conn.execute("SELECT max(version) FROM btcbr_schema").fetchone()[0]
        return int(got) if got is not None else 0

    _seen: tuple[int, int] | None = None  # (data_version, total_changes) of `_seen_revision`
    _seen_revision = 0

    def revision(self) -> int:
        """The revision, read again only after a commit: SQLite's `data_version` changes with
        every other connection's commit (another process's too), `total_changes` with this
        connection's writes. One PRAGMA, not a query of `meta`: every retrieve asks."""
        with self._reading():
            seen = (self._conn.execute("PRAGMA data_version").fetchone()[0],
                    self._conn.total_changes)
            if seen != self._seen:
                self._seen_revision, self._seen = _revision(self), seen
            return self._seen_revision

    @contextmanager
    def _reading(self) -> Iterator[None]:
        """A read SQLite refuses (a damaged file) becomes one line, not a traceback."""
        try:
            yield
        except sqlite3.DatabaseError as error:
            raise CaseBaseError(f"the case base is damaged ({error})",
                                "restore it from a backup, or give another --db path (a new "
                                "file is seeded from cases/)", path=self.location) from None

    @contextmanager
    def _consistent(self) -> Iterator[None]:
        self._conn.execute("BEGIN")
        try:
            yield
        finally:
            self._conn.execute("COMMIT")

    def integrity(self) -> str:
        return self._conn.execute("PRAGMA integrity_check").fetchone()[0]

    # The staging table lives in a private temporary database of its own (SQLite deletes its
    # file when it is detached), not among the connection's TEMP tables: detaching it costs
    # milliseconds where dropping a temporary table of 20,000 rows walked and freed each of
    # its pages (~60 ms at the end of an import). Its rollback journal is kept in memory, not
    # in a file written at every batch staged.
    _staged_index = "btcbr_staging.btcbr_staged_content"

    def _stage_table(self) -> None:
        self._conn.execute("ATTACH '' AS btcbr_staging")
        self._conn.execute("PRAGMA btcbr_staging.journal_mode = MEMORY")
        self._execute(STAGING.format(temp="", schema="btcbr_staging.", blob=self._blob,
                                     serial=self._serial))

    def _unstage(self) -> None:
        try:
            self._conn.execute("DETACH btcbr_staging")
        except sqlite3.Error:  # none attached (or the connection is gone)
            pass

    @contextmanager
    def _bulk(self) -> Iterator[None]:
        """An import's merge commits tens of megabytes to the WAL; copying them into the file
        (the checkpoint a commit does past 1000 pages) would make the import wait on the
        disk (fsyncs: ~200 ms for 20,000 cases here). While staging, this connection does not
        checkpoint; after each commit a thread of its own connection does (`PASSIVE`: readers
        and writers go on), which `close` waits for: the import returns once its commit is in
        the WAL, as durable as any commit (`synchronous = NORMAL`), and a robot goes on
        working while the file catches up."""
        (pages,) = self._conn.execute("PRAGMA wal_autocheckpoint").fetchone()
        self._conn.execute("PRAGMA wal_autocheckpoint = 0")
        self._bulk_writes = True
        try:
            yield
        finally:
            self._bulk_writes = False
            try:
                self._conn.execute(f"PRAGMA wal_autocheckpoint = {int(pages)}")
            except sqlite3.Error:
                pass

    def _committed(self) -> None:
        if self._bulk_writes:
            thread = threading.Thread(target=_checkpoint, args=(self.location,), daemon=True)
            thread.start()
            self._checkpoints = [*(t for t in self._checkpoints if t.is_alive()), thread]

    _bulk_writes = False  # while staging (`_bulk`): each commit checkpoints in a thread
    _checkpoints: list[threading.Thread] = []  # those threads (`close` waits for them)

    def settle(self) -> None:
        """Wait for the checkpoints the bulk writes started (their file copies are done)."""
        for thread in self._checkpoints:
            thread.join()
        self._checkpoints = []

    def close(self) -> None:
        self.settle()
        self._conn.close()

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
            self._committed()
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

    def _record_of(self, row: Sequence) -> Record:
        """A row as a `Record`, or `sqlite3.DatabaseError` for a row edited by hand into
        nonsense (a number column holding text, text where the document belongs …)."""
        n = len(FEATURE_COLUMNS)
        for column, value in zip(FEATURE_COLUMNS, row[2:2 + n], strict=True):
            wanted = int if column == "num_subtasks" else str
            if not isinstance(value, wanted) or isinstance(value, bool):
                raise sqlite3.DatabaseError(f"case {row[0]!r}: {column} is {value!r}")
        if not isinstance(row[1], bytes) or not isinstance(row[4 + n], int):
            raise sqlite3.DatabaseError(f"case {row[0]!r}: its document or usage has the "
                                        "wrong type")
        if not all(isinstance(v, str) for v in (row[0], row[2 + n], row[3 + n], row[5 + n])):
            raise sqlite3.DatabaseError(f"case {row[0]!r}: a text column holds something else")
        return super()._record_of(row)


def is_url(location: str | Path) -> bool:
    """Whether `--db` names a PostgreSQL server rather than a file."""
    return isinstance(location, str) and location.split("://", 1)[0] in ("postgresql",
                                                                          "postgres")


def open_store(location: str | Path, seed: Seed | None = None, *,
               readonly: bool = False) -> Store:
    """The store `location` names: a PostgreSQL URL, else an SQLite file (`readonly`: only
    reads, see `SqliteStore.open`; a server's permissions are its own)."""
    if is_url(location):
        from btcbr.casebase.pgstore import PostgresStore

        return PostgresStore.open(str(location), seed)
    return SqliteStore.open(location, seed, readonly=readonly)
