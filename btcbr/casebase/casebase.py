"""The Robot Task Case Database: retrieve similar cases, retain novel ones, learn taught ones.

`CaseBase` ties a `Store` (persistence, one transaction per write) to a `FeatureIndex`
(the in-memory arrays retrieval scans). The store is the truth. The index opens from the
store's packed features in one read and follows it: every call that reads checks the store's
revision (one small query) and applies the rows other processes changed since; this process's
own writes update it in place. Documents are parsed only when a case is retrieved.

On a shared server (PostgreSQL) that goes away, the robot keeps retrieving from what it has,
and a retain waits in a local outbox (`outbox.py`) until the server is back.
"""

from __future__ import annotations

import datetime as dt
import os
import re
import unicodedata
from collections.abc import Callable, Container, Iterator, Mapping, Sequence
from contextlib import ExitStack
from dataclasses import dataclass, field, replace
from functools import cached_property
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from btcbr.casebase.features import Schema, case_values, load_schema, query_values
from btcbr.casebase.outbox import Outbox, default_outbox
from btcbr.casebase.packed import STRINGS, Features, Packer, code_type
from btcbr.casebase.query import Query
from btcbr.casebase.store import (
    Changes,
    Record,
    Row,
    Staging,
    Store,
    Transaction,
    Unavailable,
    is_url,
    open_store,
    row_entry,
    row_of,
)
from btcbr.casebase.vocabulary import Vocabulary, canonical_value, load_vocabulary
from btcbr.core.errors import CaseBaseError, CommandError, RtdlError
from btcbr.paths import CASES_DIR
from btcbr.rtdl.model import Case, Context, Metadata, Source
from btcbr.rtdl.multierror import flatten

if TYPE_CHECKING:
    import numpy as np

    from btcbr.casebase.index import FeatureIndex, Scored

_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")  # rtdl.xsd IdType
DB_ENV = "BTCBR_DB"
CATEGORY_POOL = 50  # cases ranked to find the nearest of the query's category
TIE = 1e-9  # distances closer than this are equal
DB_NAME = "cases.db"
BULK = 2_000  # an import adding more (and an eighth of the base) re-packs and reloads
CACHED = 10_000  # parsed cases kept in memory (a million-case base retrieves a few)

Progress = Callable[[str, int, int], None]  # (stage "validate" | "store", done, total)
V = TypeVar("V")  # a feature value: str, int, or None for what a query did not say


class UnknownCase(CaseBaseError, KeyError):
    """No case with that id. Also a KeyError, so `rtdl.expand(case, resolve=cb.get)` works."""

    def __str__(self) -> str:
        return self.message


@dataclass(frozen=True)
class Match:
    """A retrieved case, its distance in [0, 1], and each feature's share (they sum to it),
    worked out when first read: a plan reads only its best match's, and only when it is shown."""

    case: Case
    distance: float
    scored: Scored = field(repr=False, compare=False)

    @cached_property
    def contributions(self) -> dict[str, float]:
        return self.scored.contributions


@dataclass(frozen=True)
class Stored:
    case_id: str


@dataclass(frozen=True)
class Queued:
    """The server was unreachable: the case waits in the outbox (sent when it is back)."""

    case_id: str


@dataclass(frozen=True)
class Duplicate:
    nearest_id: str
    distance: float


@dataclass(frozen=True)
class ImportReport:
    imported: int
    skipped: int


@dataclass(frozen=True)
class CaseInfo:
    """Bookkeeping of a stored case (for `cases list`)."""

    id: str
    category: str
    object: str
    source: str
    usage: int
    created: str
    num_subtasks: int


def default_path() -> Path | str:
    """$BTCBR_DB (a file, or a postgresql:// URL), else `cases.db` in the user's data
    directory (created when missing)."""
    env = os.environ.get(DB_ENV)
    if env:
        return env if is_url(env) else Path(env)
    import platformdirs

    folder = Path(platformdirs.user_data_dir("btcbr", appauthor=False))
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise CaseBaseError(f"cannot create the case base folder ({error.strerror})",
                            f"set {DB_ENV} or give --db PATH", path=str(folder)) from None
    return folder / DB_NAME


def signature(case: Case) -> str:
    """The action sequence as text, one 'SubTask/Action=VALUE' token a line (sub-case refs too)."""
    tokens = []
    for st in case.subtasks:
        if st.case_ref is not None:
            tokens.append(f"{st.name}->{st.case_ref}")
        tokens.extend(action_token(st.name, a.name, a.value) for a in st.actions)
    return "\n".join(tokens)


def action_token(subtask: str, action: str, value: str) -> str:
    """One step of a `signature`: 'SubTask/Action=VALUE'."""
    return f"{subtask}/{action}={value}"


class CaseBase:
    """See the module docstring. Open with `CaseBase.open(path)`; close when done."""

    def __init__(self, store: Store, schema: Schema | None = None,
                 vocabulary: Vocabulary | None = None, outbox: Outbox | None = None) -> None:
        self.store = store
        self.schema = schema or load_schema()
        self.vocabulary = vocabulary or load_vocabulary()
        self.outbox = outbox
        self._loaded: FeatureIndex | None = None  # built on first use: `cases list` needs none
        self._cases: dict[str, Case] = {}  # parsed documents, by id
        self._revision = -1
        self._queued = outbox is not None and len(outbox) > 0

    @classmethod
    def open(cls, path: str | Path | None = None, *, seed_dir: Path | None = CASES_DIR,
             schema: Schema | None = None, outbox: str | Path | None = None,
             readonly: bool = False) -> CaseBase:
        """Open the case base at `path` (a file or a postgresql:// URL; None: `default_path()`),
        creating and seeding it from `seed_dir`'s RTDL files on first use. A server's case
        base gets an outbox (`outbox`, else `default_outbox()`) for retains made while it is
        unreachable. `readonly`: the caller only reads (list, show, search, export), so an
        existing file opens read-only and may sit in a read-only folder."""
        target = path if path is not None else default_path()

        seeded = []

        def seed() -> list[Record]:
            seeded.append(True)
            if seed_dir is None:
                return []
            from btcbr.rtdl.validate import validate_paths

            return [_record(c, c.metadata.usage) for c in validate_paths([seed_dir])]

        store = open_store(target, seed, readonly=readonly)
        try:
            if seeded:  # pack the features once now: every later open reads them in one go
                store.snapshot()
            box = Outbox(outbox or default_outbox()) if is_url(target) else None
            return cls(store, schema, outbox=box)
        except BaseException:
            store.close()
            raise

    @property
    def location(self) -> str:
        return self.store.location

    def close(self) -> None:
        self.store.close()
        if self.outbox is not None:
            self.outbox.close()

    def __enter__(self) -> CaseBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ reading
    @property
    def _index(self) -> FeatureIndex:
        """The in-memory index, read from the store the first time a command needs it (listing
        or exporting the cases reads the store alone, without numpy or the arrays)."""
        if self._loaded is None:
            self._reload()
        assert self._loaded is not None
        return self._loaded

    def _refresh(self) -> None:
        """Follow the store: apply what other processes wrote since our revision (many rows,
        say another robot's import: reload the features it packed, rather than add each). A
        server that cannot be reached leaves the index as it is (the robot goes on with it)."""
        try:
            if self._revision < 0:
                self._reload()
            elif self.store.revision() != self._revision:
                if self.store.behind(self._revision) > self._few():
                    self._reload()
                else:
                    self._apply(self.store.changes(self._revision))
        except Unavailable:
            return
        if self._queued:
            self._send_queued()

    def _few(self) -> int:
        """Up to this many changed rows are added to the index one by one; more: reloaded."""
        return max(BULK, len(self._index) // 8)

    def _reload(self, features: Features | None = None) -> None:
        """The whole index from the store's packed features (or `features`, just packed), then
        the rows changed since."""
        self._bulk(features or self.store.features())
        self._apply(self.store.changes(self._revision))

    def _bulk(self, features: Features) -> None:
        """Load `features` into a fresh index. The blob is let go (the caller passed it on)
        before the index builds its id lookup: the peak of an open."""
        import numpy as np

        from btcbr.casebase.index import FeatureIndex, scale_numbers

        index = FeatureIndex(self.schema, self.vocabulary)
        ids, revision = features.ids, features.revision
        terms, codes = self._folded(index, features)
        numbers = scale_numbers(index, {"time": features.minutes,
                                        "num_subtasks": features.num_subtasks})
        usage = np.array(features.usage, dtype=np.int64)
        del features
        index.bulk(ids, terms, codes, numbers, usage)
        self._loaded, self._revision = index, revision
        self._cases = {cid: c for cid, c in self._cases.items() if cid in index}

    def _folded(self, index: FeatureIndex, features: Features
                ) -> tuple[list[list[str]], np.ndarray]:
        """The index's string terms (words folded to their canonical spelling) and codes: the
        blob's arrays as they are, remapped only where folding merged two words."""
        import numpy as np

        terms = []
        codes: np.ndarray = np.empty((len(index.strings), len(features)), code_type(max(
            (len(features.terms[STRINGS.index(f.name)]) for f in index.strings), default=1)))
        for row, f in enumerate(index.strings):
            raw = features.terms[STRINGS.index(f.name)]
            folded = [canonical_value(t, self.vocabulary) for t in raw]
            words = list(dict.fromkeys(folded))  # "" stays first: canonical("") is ""
            if len(words) == len(raw):  # nothing merged: the codes are the words' already
                codes[row] = features.codes[STRINGS.index(f.name)]
            else:
                at = {w: i for i, w in enumerate(words)}
                np.take(np.asarray([at[w] for w in folded], dtype=codes.dtype),
                        features.codes[STRINGS.index(f.name)], out=codes[row])
            terms.append(words)
        return terms, codes

    def _apply(self, changes: Changes) -> None:
        """Tombstones first (a removed id may be stored again later), then the written rows:
        a known id only changed its usage (features never change in place)."""
        removed = set(changes.removed)
        for case_id in changes.removed:
            if case_id in self._index:
                self._index.remove(case_id)
            self._cases.pop(case_id, None)
        for e in changes.entries:
            if e.id in self._index and e.id not in removed:
                self._index.set_usage(e.id, e.usage)
            elif e.id not in self._index:
                self._index.add(e.id, self._canonical(e.values), e.usage)
        self._revision = changes.revision

    def _canonical(self, values: Mapping[str, V]) -> dict[str, V | str]:
        """Strings in their canonical spelling (synonyms folded); a case's or a query's values."""
        return {k: canonical_value(v, self.vocabulary) if isinstance(v, str) else v
                for k, v in values.items()}

    def ids(self) -> list[str]:
        self._refresh()
        return sorted(self._index.ids)

    def __len__(self) -> int:
        self._refresh()
        return len(self._index)

    def __contains__(self, case_id: object) -> bool:
        self._refresh()
        return isinstance(case_id, str) and case_id in self._index

    def get(self, case_id: str) -> Case:
        """The stored case (its usage count as now), or `CaseBaseError` naming close ids."""
        self._refresh()
        return self._get(case_id)

    def _get(self, case_id: str) -> Case:
        """The case as the index knows it (refreshed by the caller): its document is read and
        parsed once, its usage count is the index's (which follows the store's)."""
        if case_id not in self._index:
            from btcbr.core.names import did_you_mean

            hint = did_you_mean(case_id, self._index.ids)
            raise UnknownCase(f"no case '{case_id}' in the case base",
                              hint or "see `btcbr cases list`", path=self.location)
        return self._indexed(case_id)

    def _indexed(self, case_id: str) -> Case:
        """`_get` of a case the index holds."""
        case = self._cases.get(case_id)
        if case is None:
            from btcbr.rtdl.io import load

            record = self.store.record(case_id)
            if record is None:  # removed after our last look: the next refresh drops it
                raise UnknownCase(f"no case '{case_id}' in the case base", "see `btcbr cases "
                                  "list`", path=self.location)
            case = load(record.document, source_name=f"{self.location}#{case_id}", check=False)
            if len(self._cases) >= CACHED:
                del self._cases[next(iter(self._cases))]  # the oldest parsed case
        usage = self._index.usage_of(case_id)
        if case.metadata.usage != usage:
            case = replace(case, metadata=replace(case.metadata, usage=usage))
        self._cases[case_id] = case
        return case

    def copy_to(self, other: CaseBase) -> ImportReport:
        """Every case of this base into `other` (another --db): one transaction there, all or
        nothing, cases it already has skipped. Sub-cases go before the cases using them."""
        return other.store_records(_referenced_first(list(self.store.records())))

    def info(self) -> list[CaseInfo]:
        """One line per stored case, read from the store's rows (the index is not needed)."""
        self.store.revision()  # a damaged base fails here as it would for any other read
        return [CaseInfo(r.id, str(r.values["category"]), str(r.values["object"]), r.source,
                         r.usage, r.created, int(r.values["num_subtasks"]))
                for r in self.store.records()]

    # ------------------------------------------------------------------ retrieval
    def retrieve(self, query: Query, k: int = 5) -> list[Match]:
        """The k nearest cases, best first (ties: more used, then smaller id)."""
        self._refresh()
        query = self._with_learned_words(query)
        probe = self._canonical(query_values(query))
        index = self._index
        return [Match(self._indexed(index.ids[s.row]), s.distance, s)
                for s in index.rank(probe, k)]

    def similar_enough(self, match: Match | None, query: Query | None = None) -> bool:
        """Is this match close enough to reuse? The task verb dominates: while the query names a
        category, only a case of that category is, up to `category_distance`; else up to
        `max_distance` (features.toml [thresholds])."""
        if match is None:
            return False
        if query is not None and query.category:
            return (self._category(match.case) == self._category_of(query)
                    and match.distance <= self.schema.category_distance)
        return match.distance <= self.schema.max_distance

    def choose(self, query: Query, k: int = 5
               ) -> tuple[list[Match], Match | None, tuple[str, tuple[str, ...]] | None]:
        """(the k nearest cases, the one to reuse or None, a tie). The case to reuse is the
        nearest of the query's category when it names one (the verb dominates); a tie is the
        feature the command left open in which equally near cases differ, with their values,
        so the profile or the user decides instead of the cases' ids."""
        matches = self.retrieve(query, k)
        pool = matches
        if query.category:
            wanted = self._category_of(query)
            pool = [m for m in self.retrieve(query, max(k, CATEGORY_POOL))
                    if self._category(m.case) == wanted]
        best = pool[0] if pool and self.similar_enough(pool[0], query) else None
        return matches, best, (self._tie(query, pool) if best is not None else None)

    def _category(self, case: Case) -> str:
        return canonical_value(case.category, self.vocabulary)

    def _category_of(self, query: Query) -> str:
        return canonical_value(self._with_learned_words(query).category, self.vocabulary)

    @staticmethod
    def _tie(query: Query, pool: list[Match]) -> tuple[str, tuple[str, ...]] | None:
        tied = [m for m in pool if abs(m.distance - pool[0].distance) < TIE]
        if len(tied) < 2:
            return None
        for feature in ("object", "container", "location"):
            if getattr(query, feature):
                continue
            values = [_feature(m.case, feature) for m in tied]
            if len(set(values)) > 1:
                return feature, tuple(dict.fromkeys(v for v in values if v))
        return None

    def _with_learned_words(self, query: Query) -> Query:
        """Re-read the command with the words the case base has learned (taught categories,
        objects): 'water the plants' finds the taught watering case on the second run."""
        if not query.text or not (query.unknown or not query.category):
            return query
        learned = {"categories": self._terms("category", "categories"),
                   "objects": self._terms("object", "objects")}
        from btcbr.casebase.command import parse

        again = parse(query.text, self.vocabulary.extended(learned), self.schema)
        if len(again.unknown) >= len(query.unknown) and again.category == query.category:
            return query
        fields = ("category", "object", "object_state", "container", "location", "user", "time")
        merged = {f: getattr(query, f) or getattr(again, f) for f in fields}
        if again.category and again.category != query.category and not query.category:
            merged["category"] = again.category
            if query.object == again.category:  # the word was read as an object before
                merged["object"] = again.object
        return replace(query, **merged, unknown=again.unknown)

    def _terms(self, feature: str, slot: str) -> list[str]:
        """Words the cases use for `feature` that the vocabulary's `slot` list lacks."""
        i = [f.name for f in self._index.strings].index(feature)
        listed = self.vocabulary.slots[slot]
        return [t for t in self._index.terms[i] if t and t not in listed]

    # ------------------------------------------------------------------ writing
    def retain(self, case: Case) -> Stored | Duplicate | Queued:
        """Store `case` if it is novel; else count one more use of its nearest duplicate.

        Novel means: farther than `novelty` from every stored case, or as near but with an
        action sequence more than `sequence_novelty` apart (features.toml [thresholds]).
        A server that cannot be reached: the case waits in the outbox (`Queued`).
        """
        from btcbr.rtdl.io import dump, load

        document = dump(case)
        load(document, source_name=f"case {case.id}")  # the RTDL checks, before any write
        self._check_refs(case)
        self._refresh()
        try:
            return self._retain(case)
        except Unavailable:
            if self.outbox is None:
                raise
            self.outbox.put(case.id, document)
            self._queued = True
            return Queued(case.id)

    def _retain(self, case: Case) -> Stored | Duplicate:
        with self.store.write() as tx:
            self._sync(tx)
            duplicate = self._duplicate_of(case, tx)
            if duplicate is not None:
                usage = tx.add_usage(duplicate.nearest_id)
            else:
                record = _record(self._fresh(case), 0)
                tx.insert(record)
        # committed: now the index may show it
        if duplicate is not None:
            self._index.set_usage(duplicate.nearest_id, usage)
        else:
            self._index.add(record.id, self._canonical(record.values), 0)
        self._revision = tx.revision
        return duplicate or Stored(record.id)

    def _send_queued(self) -> None:
        """Retain what waited in the outbox, oldest first; stop at the first that cannot go."""
        from btcbr.rtdl.io import load

        outbox = self.outbox
        if outbox is None:
            return
        for seq, case_id, document in outbox.pending():
            try:
                case = load(document, source_name=f"{outbox.path}#{case_id}")
                self._check_refs(case)
                self._retain(case)
            except Unavailable:
                return
            except (CaseBaseError, RtdlError):
                pass  # it can no longer be stored (its sub-case was removed meanwhile)
            outbox.done(seq)
        self._queued = False

    def _sync(self, tx: Transaction) -> None:
        """Inside a write: catch up with every write committed before it (writers are
        serialised, so the index is then the whole truth until this one commits)."""
        if self._revision < 0:  # a failed write left the index unknown: from scratch
            from btcbr.casebase.index import FeatureIndex

            self._loaded = FeatureIndex(self.schema, self.vocabulary)
            self._revision = 0
        if self._revision != tx.revision - 1:
            self._apply(tx.changes(self._revision))
            self._revision = tx.revision - 1  # if this write rolls back, that is where we are

    def _duplicate_of(self, case: Case, tx: Transaction) -> Duplicate | None:
        from rapidfuzz.distance import Levenshtein

        probe = self._canonical(case_values(case))
        sig = signature(case).split("\n")
        near = [(self._index.ids[s.row], s.distance)
                for s in self._index.within(probe, self.schema.novelty)]
        signatures = tx.signatures(cid for cid, _ in near)
        for other, distance in near:
            apart = Levenshtein.normalized_distance(sig, signatures[other].split("\n"))
            if apart <= self.schema.sequence_novelty:
                return Duplicate(other, distance)
        return None

    def _fresh(self, case: Case) -> Case:
        """The case as stored: a free id, a creation time."""
        case_id = _unused(case.id, self._index)
        created = case.metadata.created or _now()
        return replace(case, id=case_id, metadata=replace(case.metadata, created=created))

    def _check_refs(self, case: Case) -> None:
        known = self._index  # membership by its id dict: no set of every id per retain
        for st in case.subtasks:
            if st.case_ref is not None and st.case_ref not in known and st.case_ref != case.id:
                raise CaseBaseError(f"case {case.id}: sub-task {st.id} refers to case "
                                    f"'{st.case_ref}', which is not in the case base",
                                    "import that case first", path=self.location)

    def teach(self, command_text: str, steps_text: str, *, case_id: str | None = None) -> Case:
        """Build a case (source taught) from the command and the demonstrated steps; retain it.

        Returns the case as stored, or the stored case it duplicates.
        """
        from btcbr.casebase.command import check_command, parse
        from btcbr.casebase.teach import parse_steps

        check_command(command_text)
        if case_id is not None and not _ID.match(case_id):
            raise CommandError(f"'{case_id}' is not a case id",
                               "use up to 100 letters, digits, '.', '_' and '-', starting with a "
                               "letter or digit (e.g. patrol-kitchen)")
        self._refresh()
        if case_id is not None and case_id in self._index:
            raise CommandError(f"case '{case_id}' is already in the case base",
                               "give another --id, or `btcbr cases remove` it first")
        query = self._with_learned_words(parse(command_text, self.vocabulary, self.schema))
        subtasks = parse_steps(steps_text)
        category, obj = query.category, query.object
        if not category:  # a task the vocabulary has no verb for: its first word is the verb
            words = [w for w in re.findall(r"[^\W\d]+", command_text.lower())
                     if w not in self.vocabulary.drop]
            if not words:
                raise CommandError("the command names no task", "say what to do, e.g. "
                                   "'water the plants'")
            category = _slug(words[0])
            if obj == category or not obj:
                rest = [canonical_value(_singular(w), self.vocabulary) for w in query.unknown
                        if _slug(w) != category]
                obj = _slug(rest[0]) if rest else ""
        case = Case(
            id=case_id or self.free_id("-".join(p for p in (category, obj) if p) + "-taught"),
            category=category, object=obj, object_state=query.object_state,
            container=query.container,
            context=Context(location=query.location, user=query.user or "user",
                            time=query.time),
            subtasks=subtasks,
            metadata=Metadata(Source.TAUGHT, 0, _now(),
                              f'taught by demonstration for "{command_text.strip()}"'))
        try:
            result = self.retain(case)
        except RtdlError as error:  # its path:line would point into a document nobody wrote
            first = flatten(error)[0]
            raise CommandError(f"the demonstration does not make a valid case: {first.what}",
                               first.todo) from None
        if isinstance(result, Queued):
            return case
        return self.get(result.case_id if isinstance(result, Stored) else result.nearest_id)

    def free_id(self, base: str, fallback: str = "taught") -> str:
        """An unused id from `base`, folded to the ASCII an RTDL id allows ('gieß' → 'giess'),
        then -2, -3 … (taught cases; adapted cases the manager retains)."""
        self._refresh()
        folded = unicodedata.normalize("NFKD", base.replace("ß", "ss"))
        base = _slug(folded.encode("ascii", "ignore").decode())[:80].strip("-") or fallback
        return _unused(base, self._index)

    def remove(self, case_id: str) -> None:
        self.get(case_id)  # unknown ids: the error with a did-you-mean
        with self.store.write() as tx:
            self._sync(tx)
            users = tx.referrers(case_id)
            gone = not users and tx.delete(case_id)
        if gone:
            self._index.remove(case_id)
            self._cases.pop(case_id, None)
        self._revision = tx.revision
        if users:
            raise CaseBaseError(f"case '{case_id}' is a sub-case of {', '.join(users)}",
                                "remove those first", path=self.location)

    def import_paths(self, paths: Sequence[str | Path],
                     progress: Progress | None = None) -> ImportReport:
        """Import RTDL files/folders: every file checked (`importing`, its row staged), all
        merged in one transaction (all or none), which begins while the last files are still
        being checked (`_Merge`).

        A case already stored (same id, same features and actions, or another id with exactly
        the same features and actions) is skipped; the same id with other content is an error.
        """
        from btcbr.casebase.importing import check_into

        with self.store.staging() as staged, ExitStack() as writing:
            merge = _Merge(self, writing, staged)
            total = check_into(merge, paths, _StoredCases(self), progress, merge.staged)
            return merge.finish(total, progress)

    def store_records(self, records: Sequence[Record],
                      progress: Progress | None = None) -> ImportReport:
        """Store validated records in one transaction (all or none), as `import_paths` does."""
        with self.store.staging() as staged, ExitStack() as writing:
            merge = _Merge(self, writing, staged)
            merge.add([row_of(r) for r in records])
            return merge.finish(len(records), progress)

    def export(self, directory: str | Path) -> int:
        """Write every case as `<id>.xml` into `directory` (created if missing); the count."""
        from btcbr.rtdl.io import dump

        folder = Path(directory)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise CaseBaseError(f"cannot create the folder ({error.strerror})",
                                "give another folder", path=str(folder)) from None
        ids = self.ids()
        for case_id in ids:
            target = folder / f"{case_id}.xml"
            try:
                target.write_bytes(dump(self.get(case_id)))
            except OSError as error:
                raise CaseBaseError(f"cannot write {target.name} ({error.strerror})",
                                    "give a folder you can write to", path=str(folder)) from None
        return len(ids)


MERGE_AHEAD = 3  # an import's merge begins when the files left are a third of the rows staged


class _Merge:
    """An import's one write transaction. It begins when few files are left to check
    (`MERGE_AHEAD`: checking them takes about as long as merging what was staged, ~14 µs of
    CPU a row for SQLite against ~45 µs a file on two CPUs since a chunk's files are parsed
    together, so the lock is held about as long as the merge alone would hold it, and the
    merge does not go on alone after the last file), and then merges each chunk as it is
    staged, while the workers check the next; `finish` commits. An error meanwhile (a bad
    file, a clash) rolls it back: nothing is written. Many new rows: the features are
    re-packed (the next open is one read) and a loaded index reloaded from them (cheaper than
    adding each); an index not loaded yet stays so (`cases import` needs none). The rows'
    features are packed as they are staged (it is the `Staging` the import adds to), so when
    every row is new and the stored snapshot was current, the new one is kept in the same
    transaction, nothing read back after it."""

    def __init__(self, casebase: CaseBase, writing: ExitStack, staging: Staging) -> None:
        self._casebase, self._writing, self._staging = casebase, writing, staging
        self._packer = Packer()
        self._loaded = casebase._loaded is not None
        self._tx: Transaction | None = None
        self._imported = 0
        self._clash: str | None = None  # the first staged id stored with other content

    def add(self, rows: Sequence[Row]) -> None:
        self._staging.add(rows)
        self._packer.add(map(row_entry, rows))

    def staged(self, rows: int, files_left: int) -> None:
        """A chunk was staged (`rows` in all so far): merge once few files are left."""
        if self._tx is not None or files_left * MERGE_AHEAD <= rows:
            self._merge()

    def _merge(self) -> None:
        cb = self._casebase
        if self._tx is None:
            if self._loaded:
                cb._refresh()
            self._tx = self._writing.enter_context(cb.store.write())
            if self._loaded:
                cb._sync(self._tx)
        if self._clash is None:  # (after one, nothing more is merged: it is rolled back)
            self._clash = self._tx.clash()
        if self._clash is None:
            self._imported += self._tx.merge_staged()

    def finish(self, total: int, progress: Progress | None = None) -> ImportReport:
        """Merge what is left of the `total` staged rows and commit. (A clash is raised here,
        after every file was checked: a bad file's errors, raised by the checking, come
        first, as when nothing was merged early.)"""
        cb = self._casebase
        self._merge()
        if self._clash is not None:
            raise CaseBaseError(f"case '{self._clash}' is already stored with other content",
                                "remove it first (`btcbr cases remove`) or give the file "
                                "another ID", path=cb.location)
        tx, imported = self._tx, self._imported
        assert tx is not None
        few = self._loaded and imported <= cb._few()
        added = tx.changes(tx.revision - 1).entries if few else ()
        features = None  # pack the features now (many rows): the next open is one read
        if not few and (imported > BULK or self._loaded) and imported == len(self._packer):
            features = tx.keep_features(self._packer.features(tx.revision))
        if progress:
            progress("store", total, total)
        self._writing.close()  # commit
        if few:
            for e in added:
                cb._index.add(e.id, cb._canonical(e.values), e.usage)
            cb._revision = tx.revision
        elif imported > BULK or self._loaded:
            features = features or cb.store.snapshot()
            if self._loaded:
                cb._reload(features)
        return ImportReport(imported, total - imported)


class _StoredCases(Mapping[str, Case]):
    """The stored cases as a read-only mapping that parses a case only when asked for it
    (import checks a file's CASEREFs against the case base without loading every case)."""

    def __init__(self, casebase: CaseBase) -> None:
        self._cb = casebase

    def __getitem__(self, case_id: str) -> Case:
        if case_id not in self._cb:
            raise KeyError(case_id)
        return self._cb.get(case_id)

    def __contains__(self, case_id: object) -> bool:
        return case_id in self._cb

    def __iter__(self) -> Iterator[str]:
        return iter(self._cb.ids())

    def __len__(self) -> int:
        return len(self._cb)


def _record(case: Case, usage: int) -> Record:
    from btcbr.rtdl.io import dump

    created = case.metadata.created or _now()
    if created != case.metadata.created:
        case = replace(case, metadata=replace(case.metadata, created=created))
    return Record(case.id, dump(case), case_values(case), signature(case),
                  Source(case.metadata.source).value, usage, created)


def _feature(case: Case, name: str) -> str:
    return case.context.location if name == "location" else str(getattr(case, name))


def _referenced_first(records: list[Record]) -> list[Record]:
    """`records` ordered so that a case comes after the cases its sub-tasks refer to."""
    by_id = {r.id: r for r in records}
    done: dict[str, Record] = {}

    def visit(r: Record, path: frozenset[str]) -> None:
        if r.id in done or r.id in path:
            return
        for line in r.signature.split("\n"):
            ref = line.split("->", 1)[1] if "->" in line and "/" not in line else None
            if ref in by_id:
                visit(by_id[ref], path | {r.id})
        done[r.id] = r

    for r in records:
        visit(r, frozenset())
    return list(done.values())


def _unused(base: str, existing: Container[str]) -> str:
    """`base`, else the first of `base-2`, `base-3` … not in `existing`."""
    case_id, n = base, 2
    while case_id in existing:
        case_id, n = f"{base}-{n}", n + 1
    return case_id


def _now() -> str:
    return dt.datetime.now(dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _slug(text: str) -> str:
    """Lower-case words joined by '-' (letters of any script kept: a category is text)."""
    return re.sub(r"[\W_]+", "-", text.lower()).strip("-")


def _singular(word: str) -> str:
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith("s") and not word.endswith("ss") and len(word) > 3:
        return word[:-1]
    return word

