"""The run trace: every step of a run as a JSON record, and the one way to say it in words.

Records are plain dicts with `t` (simulated seconds), `kind` and the kind's fields:
command, retrieve, adapt, ask, answer, action, recover, verify, retain, done (plus say, teach,
plan, compile). The same record list feeds the JSON-lines file (`--trace`), the readable log that
`btcbr run` prints (one numbered line per step, like the paper's Fig. 7), the dashboard's event
log, tests and replays.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

from btcbr.core.errors import BtcbrError, printable

Record = dict[str, Any]

KINDS = ("command", "retrieve", "plan", "adapt", "compile", "ask", "answer", "say", "action",
         "recover", "teach", "verify", "retain", "done")


class Trace:
    """Collects records in order, tells listeners, optionally writes JSON lines as it goes."""

    def __init__(self, path: Path | None = None) -> None:
        self.records: list[Record] = []
        self.listeners: list[Callable[[Record], None]] = []
        self._file: IO[str] | None = None
        self.path = path
        if path is not None:
            try:
                self._file = Path(path).open("w", encoding="utf-8")
            except OSError as error:
                raise BtcbrError(f"cannot write the trace: {error.strerror}",
                                 "give --trace a writable file path", path=str(path)) from None

    def add(self, t: float, kind: str, **fields: Any) -> Record:
        assert kind in KINDS, kind
        record: Record = {"t": round(t, 3), "kind": kind, **fields}
        self.records.append(record)
        if self._file is not None:
            try:
                self._file.write(json.dumps(record, sort_keys=False, default=str) + "\n")
                self._file.flush()
            except OSError as error:
                self._drop()
                raise self._write_error(error) from None
        for listener in self.listeners:
            listener(record)
        return record

    def of_kind(self, *kinds: str) -> list[Record]:
        return [r for r in self.records if r["kind"] in kinds]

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
            file.close()  # type: ignore[union-attr]
        except OSError:
            pass

    def _write_error(self, error: OSError) -> BtcbrError:
        return BtcbrError(f"cannot write the trace ({error.strerror})",
                          "free some space or give --trace another file", path=str(self.path))


def load(path: Path) -> list[Record]:
    """Read a JSON-lines trace (for replay), with a one-line error for a bad file: every record
    must be one a replay can show (a known kind with its fields), so a replay never fails late."""
    records: list[tuple[int, Record]] = []
    todo = "give a trace written by btcbr run --trace"
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except UnicodeDecodeError:
        raise BtcbrError("cannot read the trace: it is not UTF-8 text", todo,
                         path=str(path)) from None
    except OSError as error:
        raise BtcbrError(f"cannot read the trace ({error.strerror})", todo,
                         path=str(path)) from None
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except (json.JSONDecodeError, RecursionError):
            raise BtcbrError("not a JSON record", todo, path=str(path), line=number) from None
        if not isinstance(record, dict) or "kind" not in record or "t" not in record:
            raise BtcbrError("a record without `t` and `kind`", todo, path=str(path), line=number)
        records.append((number, record))
    if not records:
        raise BtcbrError("the trace has no records", todo, path=str(path))
    for number, record in records:  # the whole file is JSON records: now their contents
        t = record["t"]
        if isinstance(t, bool) or not isinstance(t, int | float) or record["kind"] not in KINDS:
            raise BtcbrError(f"a record with a bad `t` ({t!r}) or an unknown kind "
                             f"({str(record['kind'])[:40]!r})", todo, path=str(path), line=number)
        try:
            _describe(record)
        except (KeyError, TypeError, ValueError, AttributeError) as error:
            raise BtcbrError(f"a '{record['kind']}' record that lacks or garbles a field "
                             f"({error.__class__.__name__}: {str(error)[:40]})", todo,
                             path=str(path), line=number) from None
    return [record for _, record in records]


def describe(record: Record) -> str:
    """One readable line for a record (no step number, no time); control characters a user
    typed (in a command or an answer) are shown escaped, never sent to the terminal."""
    return printable(_describe(record))


def _describe(record: Record) -> str:
    kind = record["kind"]
    if kind == "command":
        return f'command "{record["text"]}" from {record.get("user") or "the user"}'
    if kind == "retrieve":
        if record.get("case") is None:
            return "no case in the case base"
        note = "" if record.get("similar", True) else " — not similar enough"
        return f'retrieved {record["case"]} (distance {record["distance"]:.3f}){note}'
    if kind == "plan":
        return f'starting case {record["case"]}: {record["subtasks"]} sub-tasks, ' \
               f'{record["actions"]} atomic actions'
    if kind == "adapt":
        return f'{record["model"]} model, {record["rule"]}: {record["change"]} — {record["reason"]}'
    if kind == "compile":
        return f'compiled {record["case"]} into {record["nodes"]} behaviour-tree nodes'
    if kind == "ask":
        return f'robot asks: "{record["question"]}"'
    if kind == "answer":  # a demonstration spans lines: keep the log one line per step
        return f'user answers: "{"; ".join(record["text"].splitlines())}"'
    if kind == "say":
        return f'robot says: "{record["text"]}"'
    if kind == "action":
        head = f'{record["step"]} {record["name"]}'
        if record.get("value"):
            head += f' ({record["value"]})'
        if record["status"] == "SUCCESS":
            summary = record.get("summary")
            return f"{head}: done" + (f" — {summary}" if summary else "")
        return f'{head}: FAILED, {record.get("reason", "")} — {record.get("detail", "")}'
    if kind == "recover" and "policy" in record:
        cause = record["cause"] + (f' ({record["subject"]})' if record.get("subject") else "")
        return (f'default recovery: {record["step"]} failed ({record.get("reason", "")}), cause '
                f'{cause}: {record["policy"]}, attempt {record["attempt"]} of '
                f'{record["max_attempts"]}')
    if kind == "recover" and "why" in record:
        return f'{record["step"]} failed ({record.get("reason", "")}): {record["why"]}'
    if kind == "recover" and "alternative_id" in record:
        return (f'recovery: {record["step"]} failed ({record.get("reason", "")}), running the '
                f'alternative {record["alternative_id"]} instead')
    if kind == "recover":
        return (f'recovery: {record["from_step"]} failed ({record.get("reason", "")}), back to '
                f'{record["back_to"]}, attempt {record["attempt"]} of {record["max_attempts"]}')
    if kind == "verify":
        if record["holds"] is None:
            return f'goal not checked: {record["asked"]}'
        verdict = "holds" if record["holds"] else "does NOT hold"
        return (f'goal {verdict} ({record["sense"]}): {record["done"]}; '
                f'asked for {record["asked"]}')
    if kind == "teach":
        return f'taught case {record["case"]} from the demonstration'
    if kind == "retain":
        if record["result"] == "stored":
            return f'retained the executed case as {record["case"]} (novel)'
        if record["result"] == "duplicate":
            return (f'executed case not novel: same as {record["case"]} '
                    f'(distance {record.get("distance", 0):.3f}); usage counted')
        return f'executed case not retained: {record.get("why", "")}'
    if kind == "done":
        text = f'task {record["status"]}'
        return text + (f': {record["reason"]}' if record.get("reason") else "")
    return json.dumps(record)


def readable(records: Iterable[Record]) -> list[str]:
    """The numbered log, one line per step (Fig. 7 style)."""
    return [f"{n:>2}) [{r['t']:7.1f}s] {describe(r)}" for n, r in enumerate(records, 1)]
