"""A fleet's case base: PostgreSQL through psycopg 3, behind the same `Store` as SQLite.

`--db postgresql://user:password@host/dbname` (or `BTCBR_DB`). The tables and queries are the
SQLite ones (`store.SqlStore`); what is PostgreSQL's own is here: connecting (and reconnecting
when the server comes back), one advisory lock while the schema is created or migrated, writers
serialised on the revision row, streaming reads, and errors that never show the password.

A server that goes away raises `Unavailable` on the next call; the connection is made again on
the call after that, so a robot picks up where it was once the server is back.
"""

from __future__ import annotations

import re
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from urllib.parse import unquote, urlsplit

import psycopg

from btcbr.casebase.store import (
    INSERTED,
    SCHEMA_VERSION,
    STAGED,
    Row,
    Seed,
    SqlStore,
    Unavailable,
)
from btcbr.core.errors import CaseBaseError

CONNECT_TIMEOUT_S = 5
_LOCK = 0x62744342  # the advisory lock taken while creating or migrating the schema
_USERINFO = re.compile(r"(://[^/@:]*:)[^/@]*@")
_PASSWORD_PARAM = re.compile(r"(password=)[^&\s]*", re.IGNORECASE)
_TYPES = {"document": "bytea", "num_subtasks": "integer", "usage": "bigint", "rev": "bigint"}
# (the columns a COPY writes that are not text, as `store.SCHEMA_V1` and `SCHEMA_V2` make them)


def mask(url: str) -> str:
    """`url` with its password (user info or `password=` parameter) shown as ***."""
    return _PASSWORD_PARAM.sub(r"\1***", _USERINFO.sub(r"\1***@", url))


class PostgresStore(SqlStore):
    """One PostgreSQL database (its `btcbr_schema`, `meta`, `cases`, `removed`, `snapshot`)."""

    placeholder = "%s"
    _blob = "BYTEA"
    _serial = "SERIAL"
    _error = psycopg.Error

    def __init__(self, url: str) -> None:
        super().__init__(None, mask(url))
        self._url = url
        self._secrets = [s for s in _passwords(url) if s]

    @classmethod
    def open(cls, url: str, seed: Seed | None = None) -> PostgresStore:
        store = cls(url)
        store._connect()
        with store._reading():
            store._check_or_create(seed)
        return store

    # ------------------------------------------------------------------ connection
    def _connect(self) -> None:
        try:
            self._conn = psycopg.connect(self._url, autocommit=True,
                                         connect_timeout=CONNECT_TIMEOUT_S)
        except psycopg.Error as error:
            raise Unavailable(f"cannot connect to the case base server ({self._say(error)})",
                              "check that the server runs and the URL is right",
                              path=self.location) from None

    def _live(self) -> psycopg.Connection:
        if self._conn is None or self._conn.closed or self._conn.broken:
            self._connect()
        return self._conn

    def _execute(self, sql: str, params: Sequence = ()):
        return self._live().execute(self._sql(sql), params, prepare=False)

    def _executemany(self, sql: str, rows: Sequence[Sequence]) -> None:
        with self._live().cursor() as cursor:
            cursor.executemany(sql, rows)

    def _insert(self, rows: Sequence[Sequence]) -> None:
        self._copy("cases", INSERTED, rows)

    def _stage(self, rows: Sequence[Row]) -> None:
        self._copy("btcbr_staged", STAGED, rows)

    def _copy(self, table: str, columns: str, rows: Sequence[Sequence]) -> None:
        """COPY, binary: several times faster than INSERTs for an import's batches, and a
        third of text COPY's cost on both sides (as text a document travels as hex, escaped
        by this process and decoded by the server)."""
        with self._live().cursor() as cursor, cursor.copy(
                f"COPY {table} ({columns}) FROM STDIN (FORMAT BINARY)") as copy:
            copy.set_types([_TYPES.get(c.strip().strip('"'), "text")
                            for c in columns.split(",")])
            for row in rows:
                copy.write_row(row)

    def _fetch_blob(self, sql: str) -> tuple | None:
        """In binary: as text a bytea travels as hex, twice its size, decoded on arrival."""
        return self._live().execute(self._sql(sql), binary=True).fetchone()

    def _create(self, seeds: Sequence) -> None:
        super()._create(seeds)
        # the packed features are read whole at every open: stored uncompressed, a read
        # is a copy (pglz would cost a decompression of tens of MB per open at 1M cases)
        self._execute("ALTER TABLE snapshot ALTER COLUMN data SET STORAGE EXTERNAL")

    def _analyze(self) -> None:
        """The planner's statistics refreshed (best effort: the table's owner may be another
        role). A snapshot follows a bulk write, after which the server has none yet: without
        them it plans the next open's few-row `rev > ?` queries as scans of every row (a
        parallel scan of 1.5 GB, JIT-compiled, at 1M cases). Only the columns queries pick
        rows by (`rev`; `id` and `content`, which the merge's anti-joins match): the
        documents' and signatures' statistics, which no plan reads, were 60 % of its time,
        at the end of an import. A sample of 3,000 rows (statistics target 10, not 100):
        these plans need the row count, the revisions' range and that ids and content keys
        are unique, not a fine histogram; sorting 30,000 keys was most of what was left
        (20,000 rows: ~75 -> ~20 ms, inside the import's lock). Inside a write
        (`keep_features`: it counts the rows the transaction wrote) in a savepoint: a refusal
        does not end the transaction."""
        try:
            with self._live().transaction():  # (a savepoint when inside one)
                self._live().execute("SET LOCAL default_statistics_target = 10")
                self._live().execute("ANALYZE cases (id, rev, content)")
        except psycopg.Error:
            pass

    def _stream(self, sql: str, params: Sequence = ()) -> Iterator[tuple]:
        """Rows from a server-side cursor, a batch at a time (a million rows never sit in
        memory as one result). Inside `_consistent()`, which holds the transaction."""
        cursor = self._live().cursor(name="btcbr_stream")
        cursor.itersize = 20_000
        cursor.execute(self._sql(sql), params)
        try:
            yield from cursor
        finally:
            cursor.close()

    def _say(self, error: BaseException) -> str:
        """The error's first line without any password in it."""
        text = (str(error).strip().splitlines() or [type(error).__name__])[0]
        for secret in self._secrets:
            text = text.replace(secret, "***")
        return mask(text)

    # ------------------------------------------------------------------ schema
    def _check_or_create(self, seed: Seed | None) -> None:
        version = self._version()
        if version is not None:
            self._check_version(version)
            if version == SCHEMA_VERSION:
                return
        seeds = list(seed()) if seed and version is None else []
        with self._transaction():
            self._execute("SELECT pg_advisory_xact_lock(?)", (_LOCK,))
            version = self._version()
            if version is None:
                if self._execute("SELECT to_regclass('cases')").fetchone()[0] is not None:
                    raise CaseBaseError("not a btcbr case base (a database with other "
                                        "tables)", "give another --db", path=self.location)
                self._create(seeds)
            elif version < SCHEMA_VERSION:
                self._migrate(version)
        self._check_version(self._version())

    def _version(self) -> int | None:
        if self._execute("SELECT to_regclass('btcbr_schema')").fetchone()[0] is None:
            return None
        got = self._execute("SELECT max(version) FROM btcbr_schema").fetchone()[0]
        return int(got) if got is not None else 0

    # ------------------------------------------------------------------ transactions
    @contextmanager
    def _reading(self) -> Iterator[None]:
        try:
            yield
        except psycopg.OperationalError as error:  # the server went away, or refuses us
            raise Unavailable(f"the case base server is unreachable ({self._say(error)})",
                              "the robot goes on with what it has; check the server",
                              path=self.location) from None
        except psycopg.Error as error:
            raise CaseBaseError(f"the case base server refused a read ({self._say(error)})",
                                "check the database", path=self.location) from None

    @contextmanager
    def _consistent(self) -> Iterator[None]:
        self._execute("BEGIN ISOLATION LEVEL REPEATABLE READ READ ONLY")
        try:
            yield
        finally:
            self._end("COMMIT")

    @contextmanager
    def _transaction(self) -> Iterator[None]:
        try:
            self._execute("BEGIN")
        except psycopg.Error as error:
            raise self._write_error(error) from None
        try:
            yield
            self._execute("COMMIT")
        except psycopg.Error as error:
            self._end("ROLLBACK")
            raise self._write_error(error) from None
        except BaseException:
            self._end("ROLLBACK")
            raise

    def _end(self, statement: str) -> None:
        if self._conn is not None and not self._conn.closed and not self._conn.broken:
            try:
                self._conn.execute(statement)
            except psycopg.Error:
                pass  # the connection broke meanwhile: the server rolled back

    def _write_error(self, error: psycopg.Error) -> CaseBaseError:
        if isinstance(error, psycopg.OperationalError | psycopg.InterfaceError):
            return Unavailable(f"the case base server is unreachable ({self._say(error)}), "
                               "nothing was changed", "check the server",
                               path=self.location)
        return CaseBaseError(f"cannot write the case base ({self._say(error)}), nothing was "
                             "changed", "check the database and its permissions",
                             path=self.location)

    def close(self) -> None:
        if self._conn is not None:
            self._conn.close()


def _passwords(url: str) -> list[str]:
    """The password of `url` as written and decoded (so neither form is ever shown)."""
    found = []
    try:
        raw = urlsplit(url).password
    except ValueError:
        raw = None
    if raw:
        found += [raw, unquote(raw)]
    for m in re.finditer(r"password=([^&\s]*)", url, re.IGNORECASE):
        found += [m.group(1), unquote(m.group(1))]
    return sorted(set(found), key=len, reverse=True)
