"""The run trace: every step of a run as a JSON record, and the one way to say it in words.

Records are plain dicts with `t` (simulated seconds), `kind` and the kind's fields:
command, retrieve, adapt, ask, answer, action, recover, retain, done (plus say, teach, plan,
compile). The same record list feeds the JSON-lines file (`--trace`), the readable log that
`btcbr run` prints (one numbered line per step, like the paper's Fig. 7), the dashboard's event
log, tests and replays.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import IO, Any

from btcbr.errors import BtcbrError, printable

Record = dict[str, Any]

KINDS = ("command", "retrieve", "plan", "adapt", "compile", "ask", "answer", "say", "action",
         "recover", "teach", "retain", "done")


class Trace:
    """Collects records in order, tells listeners, optionally writes JSON lines as it goes."""

    def __init__(self, path: Path | None = None) -> None:
        self.records: list[Record] = []
        self.listeners: list[Callable[[Record], None]] = []
        self._file: IO[str] | None = None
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
            self._file.write(json.dumps(record, sort_keys=False, default=str) + "\n")
            self._file.flush()
        for listener in self.listeners:
            listener(record)
        return record

    def of_kind(self, *kinds: str) -> list[Record]:
        return [r for r in self.records if r["kind"] in kinds]

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None


def load(path: Path) -> list[Record]:
    """Read a JSON-lines trace (for replay), with a one-line error for a bad file."""
    records: list[Record] = []
    try:
        lines = Path(path).read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise BtcbrError(f"cannot read the trace: {error}", "give a trace written by --trace",
                         path=str(path)) from None
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError:
            raise BtcbrError("not a JSON record", "give a trace written by btcbr run --trace",
                             path=str(path), line=number) from None
        if not isinstance(record, dict) or "kind" not in record or "t" not in record:
            raise BtcbrError("a record without `t` and `kind`",
                             "give a trace written by btcbr run --trace",
                             path=str(path), line=number)
        records.append(record)
    return records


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
    if kind == "recover" and "alternative_id" in record:
        return (f'recovery: {record["step"]} failed ({record.get("reason", "")}), running the '
                f'alternative {record["alternative_id"]} instead')
    if kind == "recover":
        return (f'recovery: {record["from_step"]} failed ({record.get("reason", "")}), back to '
                f'{record["back_to"]}, attempt {record["attempt"]} of {record["max_attempts"]}')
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
