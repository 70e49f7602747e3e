"""The import's fast path: one walk over a schema-valid tree that vouches for a good case.

`cases import` checks a million files; building each case's dataclasses and `SourceMap` costs
more than parsing and validating it. `vouch` walks the lxml tree once and applies the rules of
`check_case` to the usual shape (sub-tasks with their atomic actions; recovery edges are built
as the model and checked by `checks.recoveries_pass`, the same code `check_case` runs), reading
what a case base row needs. It never explains a problem: on a broken rule, a CASEREF (the
references between files need the model) or a missing CREATED time, it returns None and the
file takes the full path (`io.load_with_source` + `check_case`), whose message the user reads.
tests/test_rtdl_fast.py shows the two agree on every shipped case and on a broken file per rule.

`vouch_all` gives the same answers for many documents, parsing and validating most of them
together in one document (`_batch`): one parse of many costs less than a parse each.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from functools import cache
from typing import NamedTuple

from lxml import etree

from btcbr import taxonomy
from btcbr.core.errors import RtdlError
from btcbr.rtdl import io
from btcbr.rtdl.checks import recoveries_pass
from btcbr.rtdl.model import RTDL_NAMESPACE
from btcbr.rtdl.source import Key, SourceMap

_NS = f"{{{RTDL_NAMESPACE}}}"
_CASE = f"{_NS}CASE"
_NUMAT, _RECOVERY = f"{_NS}NUMAT", f"{_NS}RECOVERY"
_NUMST, _METADATA, _CONTEXT = (f"{_NS}{t}" for t in ("NUMST", "METADATA",
                                                     "CONTEXTINFORMATION"))
# the case's and its context's text features, by tag (as `io._case` reads them: first one)
_TEXTS = {f"{_NS}{t}": f for t, f in (
    ("CTASKCATEGORY", "category"), ("CHANDLINGOBJECT", "object"),
    ("OBJECTSTATE", "object_state"), ("CONTAINER", "container"),
    ("LOCATION", "location"), ("USER", "user"), ("TIME", "time"))}
_NO_VALUES: dict[str, str | int] = dict.fromkeys(_TEXTS.values(), "")


class Vouched(NamedTuple):
    """What a case base row needs of a case that passes every check of `check_case`."""

    id: str
    line: int  # of its CASE element
    values: dict[str, str | int]  # `features.case_values` of the case
    steps: list[tuple[str, str, str]]  # (sub-task NAME, action NAME, VALUE): the signature
    source: str
    usage: int
    created: str


def vouch(data: bytes, name: str) -> Vouched | None:
    """The row's parts of the document `data` when the full path (`io.load_with_source`, then
    `check_case`) would accept it; None when it would not, or when it needs the full path.
    (A CASEREF anywhere in the bytes: the full path, unparsed here; without one, no element
    has that attribute, so the walk does not ask each sub-task for it.)"""
    if b"CASEREF" in data:
        return None
    try:
        root = io.parse(data, name)
    except RtdlError:
        return None
    if not io.schema_accepts(root):
        return None
    try:
        return _vouch(root)
    except (ValueError, TypeError):  # a count int() refuses: the full path says what
        return None


def vouch_all(documents: Sequence[bytes]) -> list[Vouched | None]:
    """`vouch` of each document (the same answers). The usual ones (`_body`) are parsed and
    validated in batches, each one document (`_batch`); a batch that does not parse, does not
    split into its files' CASEs or is not valid is taken a document at a time."""
    answers: list[Vouched | None] = [None] * len(documents)
    batch: list[int] = []  # numbers of the documents in the batch being filled
    bodies: list[bytes] = []
    size = 0

    def take() -> None:
        found = _batch(bodies) or [vouch(documents[i], "") for i in batch]
        for i, good in zip(batch, found, strict=True):
            answers[i] = good
        batch.clear()
        bodies.clear()

    for i, data in enumerate(documents):
        body = _body(data)
        if body is None:
            answers[i] = vouch(data, "")
            continue
        if size + len(body) > _BATCH_BYTES:
            take()
            size = 0
        batch.append(i)
        bodies.append(body)
        size += len(body)
    if batch:
        take()
    return answers


# A batch is one document: <btcbr-import-batch>, then each file without its XML declaration
# followed by an end mark <btcbr-import-end/>, then </btcbr-import-batch>. No file in it holds
# the marks' names (no element of a file has them), a '<!' (comment, CDATA, DOCTYPE) or a '<?'
# (a PI, another declaration). When the batch parses and its children are exactly a CASE and
# an empty end mark per file with nothing but XML white space between them, each end mark is an
# element at depth 1 where it was put, so each file's bytes are balanced content on their own:
# white space, one CASE element, white space - the file is well-formed by itself, as `io.parse`
# requires. (That white space must be written as such: a reference, '&#32;', is white space in
# the batch but not allowed outside a document's root; so a file of the batch begins with '<'
# and ends with '>' but for white space.) Its lines: the batch's minus the line its file begins
# on (libxml2 counts lines right up to 65,535: a batch has fewer bytes).
_MARKS = b"btcbr-import-"
_START, _END, _STOP = b"<btcbr-import-batch>", b"<btcbr-import-end/>", b"</btcbr-import-batch>"
_END_TAG = "btcbr-import-end"
_BATCH_BYTES = 60_000  # (so fewer lines; larger files are parsed alone)
_WHITE = " \t\r\n"  # XML's white space (not str.isspace's)
_WHITE_BYTES = _WHITE.encode()


def _body(data: bytes) -> bytes | None:
    """What of the document `data` goes into a batch (its bytes after the usual declaration),
    or None: it is parsed alone."""
    body = data[len(io.USUAL_DECLARATION):] if data.startswith(io.USUAL_DECLARATION) else data
    if (len(body) > _BATCH_BYTES or b"?" in body and b"<?" in body  # (one byte: memchr)
            or b"!" in body and b"<!" in body or _MARKS in body or b"CASEREF" in body
            or not body.lstrip(_WHITE_BYTES).startswith(b"<")  # (white space, not '&#32;')
            or not body.rstrip(_WHITE_BYTES).endswith(b">")):
        return None
    if not body.isascii():
        try:
            text = body.decode("utf-8")  # (as `io.parse`: libxml2 may differ on a broken one)
        except UnicodeDecodeError:
            return None
        if text.startswith("\ufeff"):  # a byte order mark: at the start of a file only
            return None
    return body


def _batch(bodies: list[bytes]) -> list[Vouched | None] | None:
    """`_vouch` of each file of a batch (each `_body`); None when the batch is not exactly
    their CASEs, well-formed and valid."""
    try:
        root = etree.fromstring(_START + _END.join(bodies) + _END + _STOP, io._parser())
    except etree.XMLSyntaxError:
        return None
    children = list(root)
    if len(children) != 2 * len(bodies) or (root.text or "").strip(_WHITE):
        return None
    cases, ends = children[::2], children[1::2]
    for case, end in zip(cases, ends, strict=True):
        if (case.tag != _CASE or end.tag != _END_TAG or len(end) or end.text is not None
                or (case.tail or "").strip(_WHITE) or (end.tail or "").strip(_WHITE)):
            return None
    schema = _batch_schema()
    if schema is None or not schema.validate(root):
        return None
    found: list[Vouched | None] = []
    first = 1  # the line a file begins on: the line of the end mark before it
    for case, end in zip(cases, ends, strict=True):
        try:
            good = _vouch(case)
        except (ValueError, TypeError):
            good = None
        found.append(good and good._replace(line=good.line - first + 1))
        first = end.sourceline
    return found


_ID_TYPES = re.compile(rb"""\b(?:type|base|itemType|memberTypes)\s*=\s*["'][^"']*\bID""")


@cache
def _batch_schema() -> etree.XMLSchema | None:
    """A batch's schema: a CASE of `rtdl.xsd` (that schema's own declaration) and an end mark,
    any number of times. Each CASE in it is valid as it is alone because `rtdl.xsd` has no
    IDREF (nor ID): a reference resolved in the whole batch would find another file's ID. If
    it ever has one: None, no batches."""
    if _ID_TYPES.search(io.SCHEMA_FILE.read_bytes()):
        return None
    text = f"""<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema" xmlns:r="{RTDL_NAMESPACE}">
  <xs:import namespace="{RTDL_NAMESPACE}" schemaLocation="{io.SCHEMA_FILE.name}"/>
  <xs:element name="btcbr-import-batch"><xs:complexType>
    <xs:sequence minOccurs="0" maxOccurs="unbounded">
      <xs:element ref="r:CASE"/>
      <xs:element name="{_END_TAG}"><xs:complexType/></xs:element>
    </xs:sequence>
  </xs:complexType></xs:element>
</xs:schema>"""
    beside = io.SCHEMA_FILE.with_name("import-batch.xsd").as_uri()  # (no such file: its name)
    return etree.XMLSchema(etree.fromstring(text, io._parser(), base_url=beside))


def _vouch(root: etree._Element) -> Vouched | None:
    values = dict(_NO_VALUES)
    children = iter(root)
    source = created = None
    usage = 0
    for child in children:  # the problem part, in schema order up to the required NUMST
        tag = child.tag
        if tag == _NUMST:
            declared = int(child.text)
            break
        if tag == _CONTEXT:
            for item in child:
                feature = _TEXTS.get(item.tag)
                if feature is not None:
                    values[feature] = (item.text or "").strip()
        elif tag == _METADATA:
            source = child.get("SOURCE", "hand-made")
            usage = int(child.get("USAGE", "0"))
            created = child.get("CREATED")
        else:
            feature = _TEXTS.get(tag)
            if feature is not None:
                values[feature] = (child.text or "").strip()
    else:
        return None
    if not created:
        return None
    steps: list[tuple[str, str, str]] = []
    seen: dict[str, Key] = {}  # every step id of the case (check_case: each once)
    subtasks: list[str] = []
    recoveries: list[etree._Element] = []
    names = taxonomy.subtasks()
    for child in children:  # SUBTASKs, then RECOVERYs: of the two, only a SUBTASK has an ID
        step_id = child.get("ID")
        if step_id is None:
            recoveries.append(child)
            continue
        name = child.get("NAME")
        if step_id in seen or name not in names:
            return None
        key = ("st", len(subtasks))
        seen[step_id] = key
        subtasks.append(step_id)
        prefix = f"{step_id}."
        actions: list[str] = []
        edges: list[etree._Element] = []
        # its NUMAT: after its TARGET and SHOBJECT, each optional (the likeliest place first)
        size = len(child)
        at = (2 if size > 2 and child[2].tag == _NUMAT
              else 1 if size > 1 and child[1].tag == _NUMAT else 0)
        count = int(child[at].text)
        for item in child[at + 1:]:  # its ATOMICACTIONs, then its RECOVERYs (schema order)
            action_id = item.get("ID")
            if action_id is None:  # (of the two, only an ATOMICACTION has an ID)
                edges.append(item)
                continue
            action, value = item.get("NAME"), item.get("VALUE") or ""
            fits = _FITS.get((action, value))
            if fits is None:
                fits = _fits(action, value)
            if (action_id in seen or not action_id.startswith(prefix)
                    or action_id == prefix or not fits):
                return None
            seen[action_id] = key
            actions.append(action_id)
            steps.append((name, action, value))
        if count != len(actions) or edges and not _edges_pass(edges, actions, key, seen):
            return None
    if declared != len(subtasks) or source is None:
        return None
    if recoveries and not _edges_pass(recoveries, subtasks, (), seen):
        return None
    values["num_subtasks"] = len(subtasks)
    return Vouched(root.get("ID"), root.sourceline, values, steps, source, usage, created)


def _edges_pass(edges: list[etree._Element], siblings: list[str], key: Key,
                seen: dict[str, Key]) -> bool:
    """Whether the RECOVERY elements `edges` (of the part at `key`, whose steps are `siblings`)
    pass `check_case`'s rules: built as `io` builds them, checked by `checks.recoveries_pass`.
    Edges without an ALTERNATIVE (a RECOVERY's only child) are judged by their attributes
    and `siblings` alone, so that answer is remembered (`_EDGES`): an import meets the same
    few retry edges a million times, and building them costs more than the rest of the walk."""
    if any(len(el) for el in edges):
        return _edges_built_pass(edges, siblings, key, seen)
    memo = (*siblings, None, *[(el.get("STEP"), el.get("TRIGGER"), el.get("REASON"),
                                el.get("RETRYFROM"), el.get("MAXATTEMPTS")) for el in edges])
    passes = _EDGES.get(memo)
    if passes is None:
        passes = _remember(_EDGES, memo, _edges_built_pass(edges, siblings, key, seen))
    return passes


def _edges_built_pass(edges: list[etree._Element], siblings: list[str], key: Key,
                      seen: dict[str, Key]) -> bool:
    where = SourceMap()  # their ALTERNATIVEs' NUMAT counts
    recoveries = [io._recovery(el, (*key, "r", i), where) for i, el in enumerate(edges)]
    return recoveries_pass(recoveries, siblings, (*key, "r"), seen, where)


_MEMO = 4096  # answers remembered per table (then forgotten at once: a cheap bound)
_EDGES: dict[tuple, bool] = {}  # (*siblings, None, *attributes of each edge) -> passes
_FITS: dict[tuple[str, str], bool] = {}  # (action, value) -> `_fits` (looked up in the walk)


def _remember(memo: dict, key: tuple, answer: bool) -> bool:
    if len(memo) >= _MEMO:
        memo.clear()
    memo[key] = answer
    return answer


def _fits(action: str, value: str) -> bool:
    """`action` is in the taxonomy and its parameter's `check(value)` finds nothing wrong
    (remembered in `_FITS`, which the walk reads itself: the check costs more than the walk of
    an element, and an import meets the same few values a million times)."""
    spec = taxonomy.actions().get(action)
    return _remember(_FITS, (action, value), spec is not None and spec.param.check(value) is None)
