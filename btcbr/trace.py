"""The run trace: every step of a run as a typed record, written as JSON lines, said in words.

One frozen dataclass per kind (`Command`, `Retrieve`, `Plan`, `Adapt`, `Compile`, `Ask`,
`Answer`, `Say`, `Action`, `Recover`, `Teach`, `Verify`, `Retain`, `Done`), each with
`describe()`: the one readable line that `btcbr run`'s log and the dashboard's event log both
show (`line`). A record is also a read-only mapping (`record["kind"]`, `record.get("reason")`,
`dict(record)`), which is its JSON form: `t` (simulated seconds), `kind`, then its fields; a
field whose default is None is left out while it is None. The first record of a trace carries
`schema` (`SCHEMA`); a trace without one is schema 1 (the same records, written before the
version was).

Build records with `Trace.add(t, kind, **fields)`. A new kind is a new dataclass declared with
`@kind("name")`; `Trace.add` refuses a kind nobody declared (`UnknownKind`), and `load` refuses
a trace with one (a one-line error), so nothing is dropped or guessed silently.
"""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import IO, Any, ClassVar, TypeVar, dataclass_transform

from btcbr.core.errors import BtcbrError, printable

SCHEMA = 2  # 1: the traces written before the version was (the same kinds and fields)

RECORD_TYPES: dict[str, type[TraceRecord]] = {}
T = TypeVar("T", bound="TraceRecord")


class UnknownKind(ValueError):
    """A record kind no dataclass declares (a programming error: declare it with `@kind`)."""


def kind(name: str) -> Callable[[type[T]], type[T]]:
    """Declare `cls` (a `@record` dataclass) as the records of kind `name`."""
    def register(cls: type[T]) -> type[T]:
        cls.kind = name
        RECORD_TYPES[name] = cls
        return cls
    return register


@dataclass_transform(frozen_default=True, kw_only_default=True, eq_default=False)
def record(cls: type[T]) -> type[T]:
    """A frozen, keyword-only dataclass; eq is the mapping's (a record equals its dict)."""
    return dataclass(frozen=True, kw_only=True, eq=False)(cls)


@record
class TraceRecord(Mapping[str, Any]):
    """What every record has: its time and kind (and, on a trace's first, the schema)."""

    kind: ClassVar[str] = ""
    t: float
    schema: int | None = None

    def describe(self) -> str:
        """The readable line (no step number, no time)."""
        raise NotImplementedError

    @cached_property
    def _json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"t": self.t, "kind": self.kind}
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if f.name != "t" and not (value is None and f.default is None):
                out[f.name] = value
        return out

    def __getitem__(self, key: str) -> Any:
        return self._json[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._json)

    def __len__(self) -> int:
        return len(self._json)


Record = TraceRecord


@kind("command")
@record
class Command(TraceRecord):
    text: str
    user: str = ""

    def describe(self) -> str:
        return f'command "{self.text}" from {self.user or "the user"}'


@kind("retrieve")
@record
class Retrieve(TraceRecord):
    case: str | None  # None: the case base had no case at all
    distance: float | None = None
    similar: bool = True
    query: dict[str, Any] = field(default_factory=dict)
    top: list[dict[str, Any]] = field(default_factory=list)

    def describe(self) -> str:
        if self.case is None:
            return "no case in the case base"
        note = "" if self.similar else " — not similar enough"
        return f"retrieved {self.case} (distance {self.distance:.3f}){note}"


@kind("plan")
@record
class Plan(TraceRecord):
    case: str
    subtasks: int
    actions: int
    taught: bool = False

    def describe(self) -> str:
        return (f"starting case {self.case}: {self.subtasks} sub-tasks, "
                f"{self.actions} atomic actions")


@kind("adapt")
@record
class Adapt(TraceRecord):
    model: str
    rule: str
    change: str
    reason: str

    def describe(self) -> str:
        return f"{self.model} model, {self.rule}: {self.change} — {self.reason}"


@kind("compile")
@record
class Compile(TraceRecord):
    case: str
    nodes: int

    def describe(self) -> str:
        return f"compiled {self.case} into {self.nodes} behaviour-tree nodes"


@kind("ask")
@record
class Ask(TraceRecord):
    question: str
    question_id: int | None = None

    def describe(self) -> str:
        return f'robot asks: "{self.question}"'


@kind("answer")
@record
class Answer(TraceRecord):
    text: str
    question_id: int | None = None

    def describe(self) -> str:  # a demonstration spans lines: keep the log one line per step
        return f'user answers: "{"; ".join(self.text.splitlines())}"'


@kind("say")
@record
class Say(TraceRecord):
    text: str

    def describe(self) -> str:
        return f'robot says: "{self.text}"'


@kind("action")
@record
class Action(TraceRecord):
    step: str
    name: str
    status: str  # SUCCESS | FAILURE (btcbr.core.status.State)
    value: str = ""
    subtask: str = ""
    reason: str = ""
    detail: str = ""
    summary: str = ""
    result: dict[str, Any] = field(default_factory=dict)

    def describe(self) -> str:
        head = f"{self.step} {self.name}" + (f" ({self.value})" if self.value else "")
        if self.status == "SUCCESS":
            return f"{head}: done" + (f" — {self.summary}" if self.summary else "")
        return f"{head}: FAILED, {self.reason} — {self.detail}"


@kind("recover")
@record
class Recover(TraceRecord):
    """A recovery fired: a retry edge (`from_step` … `max_attempts`), an alternative (`step`,
    `alternative_id`), a default recovery (`step`, `policy`, the diagnosed `cause` and its
    `subject`, `attempt` of `max_attempts`, `default`), or default recovery gave up (`step`,
    `why`); the fields of the other shapes are absent."""

    reason: str = ""
    detail: str = ""
    from_step: str | None = None
    back_to: str | None = None
    attempt: int | None = None
    max_attempts: int | None = None
    step: str | None = None
    alternative_id: str | None = None
    policy: str | None = None
    cause: str | None = None
    subject: str | None = None
    why: str | None = None
    default: bool | None = None

    def describe(self) -> str:
        if self.policy is not None:
            cause = f"{self.cause}" + (f" ({self.subject})" if self.subject else "")
            return (f"default recovery: {self.step} failed ({self.reason}), cause {cause}: "
                    f"{self.policy}, attempt {self.attempt} of {self.max_attempts}")
        if self.why is not None:
            return f"{self.step} failed ({self.reason}): {self.why}"
        if self.alternative_id is not None:
            return (f"recovery: {self.step} failed ({self.reason}), running the alternative "
                    f"{self.alternative_id} instead")
        if self.from_step is None:
            raise ValueError("a recover record is a retry (from_step) or an alternative")
        return (f"recovery: {self.from_step} failed ({self.reason}), back to {self.back_to}, "
                f"attempt {self.attempt} of {self.max_attempts}")


@kind("teach")
@record
class Teach(TraceRecord):
    case: str
    subtasks: int | None = None

    def describe(self) -> str:
        return f"taught case {self.case} from the demonstration"


@kind("verify")
@record
class Verify(TraceRecord):
    """The goal check after a run that ended well: `holds` is None when nothing could check it."""

    holds: bool | None
    asked: str
    done: str = ""
    sense: str = ""
    category: str = ""
    check: str = ""

    def describe(self) -> str:
        if self.holds is None:
            return f"goal not checked: {self.asked}"
        verdict = "holds" if self.holds else "does NOT hold"
        return f"goal {verdict} ({self.sense}): {self.done}; asked for {self.asked}"


@kind("retain")
@record
class Retain(TraceRecord):
    result: str  # stored | duplicate | queued | failed
    case: str | None = None
    distance: float | None = None
    why: str | None = None

    def describe(self) -> str:
        if self.result == "stored":
            return f"retained the executed case as {self.case} (novel)"
        if self.result == "duplicate":
            return (f"executed case not novel: same as {self.case} "
                    f"(distance {self.distance or 0:.3f}); usage counted")
        if self.result == "queued":
            return f"retained the executed case as {self.case} (queued for the fleet's server)"
        return f"executed case not retained: {self.why or ''}"


@kind("done")
@record
class Done(TraceRecord):
    status: str  # SUCCESS | FAILURE
    reason: str = ""
    ticks: int | None = None

    def describe(self) -> str:
        return f"task {self.status}" + (f": {self.reason}" if self.reason else "")


KINDS = tuple(RECORD_TYPES)


def make(t: float, kind: str, **fields: Any) -> TraceRecord:
    """The record of `kind` at time `t`; UnknownKind for a kind no dataclass declares."""
    cls = RECORD_TYPES.get(kind)
    if cls is None:
        raise UnknownKind(f"no trace record kind '{kind}' (known: {', '.join(RECORD_TYPES)})")
    return cls(t=round(t, 3), **fields)


class Trace:
    """Collects records in order, tells listeners, optionally writes JSON lines as it goes."""

    def __init__(self, path: Path | None = None) -> None:
        self.records: list[TraceRecord] = []
        self.listeners: list[Callable[[TraceRecord], None]] = []
        self._file: IO[str] | None = None
        self.path = path
        if path is not None:
            try:
                self._file = Path(path).open("w", encoding="utf-8")
            except OSError as error:
                raise BtcbrError(f"cannot write the trace: {error.strerror}",
                                 "give --trace a writable file path", path=str(path)) from None

    def add(self, t: float, kind: str, **fields: Any) -> TraceRecord:
        if not self.records:
            fields = {"schema": SCHEMA, **fields}
        record = make(t, kind, **fields)
        self.records.append(record)
        if self._file is not None:
            try:
                self._file.write(json.dumps(dict(record), sort_keys=False, default=str) + "\n")
                self._file.flush()
            except OSError as error:
                self._drop()
                raise self._write_error(error) from None
        for listener in self.listeners:
            listener(record)
        return record

    def of_kind(self, *kinds: str) -> list[TraceRecord]:
        return [r for r in self.records if r.kind in kinds]

    def close(self) -> None:
        if self._file is not None:
            try:
                self._file.close()
            except OSError as error:
                raise self._write_error(error) from None
            finally:
                self._file = None

    def _drop(self) -> None:
        """Stop writing after a failed write (closing may fail the same way)."""
        file, self._file = self._file, None
        try:
            if file is not None:
                file.close()
        except OSError:
            pass

    def _write_error(self, error: OSError) -> BtcbrError:
        return BtcbrError(f"cannot write the trace ({error.strerror})",
                          "free some space or give --trace another file", path=str(self.path))


def from_json(data: Mapping[str, Any]) -> TraceRecord:
    """The record a JSON object (of any schema up to `SCHEMA`) describes. KeyError for an
    unknown kind; TypeError/ValueError for a missing, unknown or garbled field."""
    fields = {k: v for k, v in data.items() if k != "kind"}
    t = fields.get("t")
    if isinstance(t, bool) or not isinstance(t, int | float):
        raise ValueError(f"bad `t` ({t!r})")
    if data["kind"] not in RECORD_TYPES:
        raise KeyError(data["kind"])
    record = RECORD_TYPES[data["kind"]](**fields)
    record.describe()  # every field a reader needs is there and usable
    return record


def load(path: Path) -> list[TraceRecord]:
    """Read a JSON-lines trace (for replay), with a one-line error for a bad file: every record
    must be one a replay can show (a known kind with its fields), so a replay never fails late."""
    rows: list[tuple[int, dict[str, Any]]] = []
    todo = "give a trace written by btcbr run --trace"
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        raise BtcbrError("cannot read the trace: it is not UTF-8 text", todo,
                         path=str(path)) from None
    except OSError as error:
        raise BtcbrError(f"cannot read the trace ({error.strerror})", todo,
                         path=str(path)) from None
    for number, text in enumerate(lines, 1):
        if not text.strip():
            continue
        try:
            data = json.loads(text)
        except (json.JSONDecodeError, RecursionError):
            raise BtcbrError("not a JSON record", todo, path=str(path), line=number) from None
        if not isinstance(data, dict) or "kind" not in data or "t" not in data:
            raise BtcbrError("a record without `t` and `kind`", todo, path=str(path), line=number)
        rows.append((number, data))
    if not rows:
        raise BtcbrError("the trace has no records", todo, path=str(path))
    schema = rows[0][1].get("schema", 1)
    if not isinstance(schema, int) or isinstance(schema, bool) or schema > SCHEMA:
        raise BtcbrError(f"trace schema {schema!r} is newer than this btcbr reads ({SCHEMA})",
                         "replay it with the btcbr that wrote it", path=str(path), line=rows[0][0])
    records = []
    for number, data in rows:  # the whole file is JSON records: now their contents
        t, name = data["t"], data["kind"]
        if isinstance(t, bool) or not isinstance(t, int | float) or not isinstance(name, str) \
                or name not in RECORD_TYPES:
            raise BtcbrError(f"a record with a bad `t` ({t!r}) or an unknown kind "
                             f"({str(name)[:40]!r})", todo, path=str(path), line=number)
        try:
            records.append(from_json(data))
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            raise BtcbrError(f"a '{name}' record that lacks or garbles a field "
                             f"({error.__class__.__name__}: {str(error)[:40]})", todo,
                             path=str(path), line=number) from None
    return records


def as_record(record: Mapping[str, Any]) -> TraceRecord:
    """The typed record: itself if it is one, else the record its JSON form describes (what a
    reader of records, the dashboard, takes in, so it reads fields, never dict keys)."""
    return record if isinstance(record, TraceRecord) else from_json(record)


def describe(record: Mapping[str, Any]) -> str:
    """One readable line for a record (a `TraceRecord`, or its JSON form); control characters a
    user typed (in a command or an answer) are shown escaped, never sent to the terminal."""
    return printable(as_record(record).describe())


def line(number: int, record: Mapping[str, Any]) -> str:
    """The numbered log line of `btcbr run` (Fig. 7 style): ' 3) [    1.2s] …'."""
    return f"{number:>2}) [{record['t']:7.1f}s] {describe(record)}"


def readable(records: Iterable[Mapping[str, Any]]) -> list[str]:
    """The numbered log, one line per step."""
    return [line(n, r) for n, r in enumerate(records, 1)]
