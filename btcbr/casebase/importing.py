"""`cases import`: many RTDL files checked once each, staged as they pass, merged at once.

Every file is read, parsed and validated (libxml2, the schema compiled once per process) and
checked exactly as `btcbr cases validate` checks it, in worker processes when there are many
files and more than one CPU. A file first takes the fast path (`rtdl.fast`: one walk over the
tree applies `check_case`'s rules and reads the row, no model built; a chunk's files are read
first, then most of them parsed and validated together, `fast.vouch_all`: a third less CPU
than reading and parsing one file after the other, for about as many instructions - the
CPU's caches stay warm); one it does not vouch for
(a broken rule, a CASEREF, no CREATED time) takes the full path (`rtdl.io`, `rtdl.checks`),
which gives the message, or the case when the rule was only the fast path's limit.
tests/test_rtdl_fast.py shows both accept the same files and make the same rows.

A file that passes becomes a row: its own bytes are the document (nothing is re-serialised; a
file without a CREATED time is the exception), with its features and action signature. Each
chunk's rows go to the store's staging table as the chunk comes back (`Store.staging`: no lock
taken, so this overlaps the workers' checking and other robots keep writing), so a million files
never sit in memory; what stays is what the checks across files need: each id's file (an id
given twice is an error) and the cases that refer to other cases.

The caller's one write transaction merges the staged rows (INSERT ... SELECT), beginning while
the last chunks are checked (`casebase._Merge`); it commits only when every file passed: a bad
file means nothing is written.
"""

from __future__ import annotations

import gc
import multiprocessing
import os
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from itertools import starmap
from operator import itemgetter
from pathlib import Path

from btcbr.casebase.casebase import Progress, _now, action_token, signature
from btcbr.casebase.features import case_values
from btcbr.casebase.packed import FEATURE_COLUMNS
from btcbr.casebase.store import Row, Staging, content_key
from btcbr.core.errors import RtdlError
from btcbr.rtdl.checks import check_case, check_references
from btcbr.rtdl.fast import Vouched, vouch, vouch_all
from btcbr.rtdl.io import dump, load_with_source, read_document
from btcbr.rtdl.model import Case, Source
from btcbr.rtdl.multierror import RtdlErrors, flatten
from btcbr.rtdl.source import SourceMap

CHUNK = 500  # files checked together, by one worker (the last ones fewer: see `_chunks`)
PARALLEL = 2000  # from this many files, worker processes check them (one per CPU)
READ_AHEAD = 8 << 20  # bytes of a chunk's files read before they are checked

Problem = tuple[int, str, str, str | None, int | None]  # file number, what, todo, path, line


@dataclass
class _Checked:
    """What checking one chunk of files tells the importer."""

    start: int  # the chunk's first file number
    ids: list[tuple[str, int | None] | None] = field(default_factory=list)  # (id, line) a file
    problems: list[Problem] = field(default_factory=list)
    referring: list[tuple[int, Case, SourceMap]] = field(default_factory=list)  # with CASEREFs
    rows: list[Row] = field(default_factory=list)  # of the files that passed, in file order


def check_chunk(job: tuple[int, Sequence[str]]) -> _Checked:
    """Check the files of one chunk (in a worker process, or in this one); their rows."""
    start, paths = job
    done = _Checked(start)
    for group in _read(paths, start):
        fast = fast_rows([read for _, read in group if not isinstance(read, RtdlError)])
        taken = iter(fast)
        for number, read in group:
            if isinstance(read, RtdlError):
                done.ids.append(None)
                done.problems += [(number, e.what, e.todo, e.path, e.line)
                                  for e in flatten(read)]
            elif (good := next(taken)) is not None:
                done.ids.append(good[:2])
                done.rows.append(good[2])
            else:
                _check_full(number, *read, done)
    return done


_Read = tuple[bytes, str] | RtdlError  # a file's bytes and name, or why it was not read


def _read(paths: Sequence[str], start: int) -> Iterator[list[tuple[int, _Read]]]:
    """The files numbered from `start`, read: (number, (bytes, name) or why not), in groups of
    at most `READ_AHEAD` bytes (a chunk of large files is not held at once)."""
    group: list[tuple[int, _Read]] = []
    size = 0
    for number, path in enumerate(paths, start):
        read: _Read
        try:
            read = read_document(path)
            size += len(read[0])
        except RtdlError as error:
            read = error
        group.append((number, read))
        if size >= READ_AHEAD:
            yield group
            group, size = [], 0
    if group:
        yield group


def _check_full(number: int, data: bytes, name: str, done: _Checked) -> None:
    """The full path for one file (the model built and checked): its row, or its problems."""
    try:
        case, where = load_with_source(data, source_name=name)
    except RtdlError as error:
        done.ids.append(None)
        done.problems += [(number, e.what, e.todo, e.path, e.line) for e in flatten(error)]
        return
    done.ids.append((case.id, where.line(())))
    problems = check_case(case, where)
    if problems:
        done.problems += [(number, e.what, e.todo, e.path, e.line) for e in problems]
        return
    if _refers(case):
        done.referring.append((number, case, where))
    done.rows.append(row(case, data))


def fast_rows(documents: Sequence[tuple[bytes, str]]) -> list[tuple[str, int, Row] | None]:
    """(id, line, row) of each document (bytes, name) the full path would accept, without
    building its model (`rtdl.fast`, most documents parsed together); None: take the full path
    (`load_with_source`, `check_case`, `row`)."""
    return [None if good is None else _vouched_row(good, data)
            for good, (data, _) in zip(vouch_all([d for d, _ in documents]), documents,
                                       strict=True)]


def fast_row(data: bytes, name: str) -> tuple[str, int, Row] | None:
    """`fast_rows` of one document (parsed alone)."""
    good = vouch(data, name)
    return None if good is None else _vouched_row(good, data)


def _vouched_row(good: Vouched, data: bytes) -> tuple[str, int, Row]:
    sig = "\n".join(starmap(action_token, good.steps))  # no CASEREF: as `signature`
    return good.id, good.line, _row(good.id, data, good.values, sig, good.source, good.usage,
                                    good.created)


def row(case: Case, document: bytes | None = None) -> Row:
    """The case as a row to insert (`document`: its file's bytes; None: written out)."""
    meta = case.metadata
    if not meta.created:
        case = replace(case, metadata=replace(meta, created=_now()))
        document = None
    return _row(case.id, document if document is not None else dump(case), case_values(case),
                signature(case), Source(meta.source).value, meta.usage, case.metadata.created)


def _row(case_id: str, document: bytes, values: dict[str, str | int], sig: str, source: str,
         usage: int, created: str) -> Row:
    return (case_id, document, *_features(values), sig, source, usage, created,
            content_key(values, sig))


_features = itemgetter(*FEATURE_COLUMNS)  # a row's feature columns of `case_values`


def _refers(case: Case) -> bool:
    return any(st.case_ref is not None or any(r.alternative is not None and
                                              r.alternative.case_ref is not None
                                              for r in st.recoveries)
               for st in case.subtasks) or any(
        r.alternative is not None and r.alternative.case_ref is not None
        for r in case.recoveries)


def check_into(staging: Staging, paths: Sequence[str | Path], stored: Mapping[str, Case],
               progress: Progress | None = None,
               staged: Callable[[int, int], None] | None = None) -> int:
    """Check every file under `paths` (CASEREFs resolve among them and `stored`, the case base
    imported into), staging the rows of the good ones as they come; how many. After each
    chunk staged, `staged(rows staged so far, files left to check)` (the caller may merge).
    `RtdlErrors` lists every problem (the staged rows are then the caller's to drop)."""
    from btcbr.rtdl.validate import rtdl_files

    files, errors = rtdl_files(paths)
    jobs = [(start, files[start:end]) for start, end in _chunks(len(files))]
    first: dict[str, int] = {}  # id -> the file that defines it
    referring: dict[str, Case] = {}
    sources: dict[str, SourceMap] = {}
    total = 0
    if progress:
        progress("validate", 0, len(files))
    for checked in _map(check_chunk, jobs, len(files)):
        by_file: dict[int, list[RtdlError]] = {}
        for number, what, todo, path, line in checked.problems:
            by_file.setdefault(number, []).append(RtdlError(what, todo, path=path, line=line))
        for number, found in enumerate(checked.ids, checked.start):
            errors += by_file.get(number, [])
            if found is None:
                continue
            case_id, line = found
            if case_id in first:
                errors.append(RtdlError(f"case id '{case_id}' is also used by "
                                        f"{files[first[case_id]]}", "give every case its "
                                        "own ID", path=str(files[number]), line=line))
            else:
                first[case_id] = number
        for number, case, where in checked.referring:
            if first.get(case.id) == number:  # not a second file with that id
                referring[case.id], sources[case.id] = case, where
        done = checked.start + len(checked.ids)
        if not errors:  # (after a bad file nothing is written: the rest is only checked)
            staging.add(checked.rows)
            total += len(checked.rows)
            if staged:
                staged(total, len(files) - done)
        if progress:
            progress("validate", done, len(files))
    known = _Known(referring, first, stored)
    errors += check_references(known, sources, roots=list(referring))
    if errors:
        raise RtdlErrors(errors)
    return total


def _chunks(files: int) -> Iterator[tuple[int, int]]:
    """(start, end) of each chunk: `CHUNK` files, then, near the end, a quarter of the files
    left (at least an eighth of `CHUNK`), so the workers run out of work at about the same
    time rather than one idling through the other's last full chunk."""
    start = 0
    while start < files:
        size = max(CHUNK // 8, 1, min(CHUNK, (files - start) // 4))
        yield start, min(files, start + size)
        start += size


class _Known(Mapping[str, Case]):
    """The cases a CASEREF may name: the imported ones, then the stored ones. An imported case
    that refers to no other is an empty stand-in (a reference to it resolves, a walk for
    cycles stops there): its sub-tasks are not kept in memory."""

    def __init__(self, referring: Mapping[str, Case], ids: Mapping[str, int],
                 stored: Mapping[str, Case]) -> None:
        self._referring, self._ids, self._stored = referring, ids, stored

    def __getitem__(self, case_id: str) -> Case:
        if case_id in self._referring:
            return self._referring[case_id]
        if case_id in self._ids:
            return Case(id=case_id, category="")
        return self._stored[case_id]

    def __contains__(self, case_id: object) -> bool:
        return case_id in self._ids or case_id in self._stored

    def __iter__(self) -> Iterator[str]:
        yield from self._ids
        yield from (i for i in self._stored if i not in self._ids)

    def __len__(self) -> int:
        return sum(1 for _ in self)


def _map(check, jobs: list, files: int) -> Iterator[_Checked]:
    """`map(check, jobs)` in order; over worker processes (one per CPU) for many files."""
    cpus = (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity")
            else os.cpu_count() or 1)
    if (files < PARALLEL or cpus < 2
            or "fork" not in multiprocessing.get_all_start_methods()):
        yield from map(check, jobs)
        return
    # fork: the workers start in milliseconds with btcbr already imported; they touch nothing
    # of this process's (open database connections included) and leave by os._exit. They
    # make no reference cycles worth collecting: without the collector, ~5 % less CPU
    try:
        pool = multiprocessing.get_context("fork").Pool(min(cpus, len(jobs)),
                                                        initializer=gc.disable)
    except OSError:  # no semaphores here (a sandbox without /dev/shm): in this process
        yield from map(check, jobs)
        return
    with pool:
        yield from pool.imap(check, jobs)
