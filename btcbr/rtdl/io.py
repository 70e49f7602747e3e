"""Reading and writing RTDL files: hardened parsing, schema validation, deterministic output.

RTDL files come from users and from other robots, so parsing assumes hostile input: no DTDs
(hence no entities, no XXE, no billion laughs), no network, a size limit, UTF-8 only. The schema
(`rtdl.xsd`) is checked on the lxml tree so every error carries its line; the semantic checks
(`btcbr.rtdl.checks`) run after the model is built. Nothing here echoes file content beyond the
names and values the schema complains about.
"""

from __future__ import annotations

import os
import re
import stat
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

from lxml import etree

from btcbr.core.errors import RtdlError
from btcbr.rtdl.checks import check_case
from btcbr.rtdl.model import (
    RTDL_NAMESPACE,
    AtomicAction,
    Case,
    Context,
    Metadata,
    Recovery,
    Source,
    SubTask,
)
from btcbr.rtdl.multierror import RtdlErrors
from btcbr.rtdl.source import Key, SourceMap

if TYPE_CHECKING:
    import xmlschema

SCHEMA_FILE = Path(__file__).with_name("rtdl.xsd")
MAX_BYTES = 1 << 20  # 1 MiB: the largest hand-made case is ~5 KiB
MAX_SCHEMA_ERRORS = 20  # per file; more would only repeat themselves

_NS = f"{{{RTDL_NAMESPACE}}}"
_DOCTYPE = re.compile(rb"<!DOCTYPE|<!ENTITY", re.IGNORECASE)
_DECLARED_ENCODING = re.compile(rb"""^\s*<\?xml[^>]*?encoding\s*=\s*["']([A-Za-z0-9._-]+)["']""")
USUAL_DECLARATION = b'<?xml version="1.0" encoding="UTF-8"?>'  # what `dump` writes: no regex


@cache
def schema() -> xmlschema.XMLSchema:
    """The RTDL schema, built once per process (building it takes ~0.1 s). xmlschema itself
    (0.3 s to import) loads here: only a file libxml2 rejects, or a full check, needs it."""
    import xmlschema

    return xmlschema.XMLSchema(str(SCHEMA_FILE))


@cache
def _parser() -> etree.XMLParser:
    """One hardened parser per process (lxml serialises its use across threads; making one
    costs as much as parsing a small case)."""
    return etree.XMLParser(resolve_entities=False, no_network=True, load_dtd=False,
                           huge_tree=False, dtd_validation=False, remove_comments=True,
                           remove_pis=True, collect_ids=False)


# ------------------------------------------------------------------ reading

def load(source: str | Path | bytes, *, source_name: str | None = None,
         check: bool = True) -> Case:
    """Parse, validate and (with `check`) semantically check one RTDL document.

    `source` is a path or the document's bytes. Raises `RtdlError` (an `RtdlErrors` when there
    are several problems, one line each) on anything wrong.
    """
    case, where = load_with_source(source, source_name=source_name)
    if check:
        errors = check_case(case, where)
        if errors:
            raise RtdlErrors(errors)
    return case


def load_with_source(source: str | Path | bytes, *,
                     source_name: str | None = None) -> tuple[Case, SourceMap]:
    """Like `load(check=False)`, also returning where each part sat (for the checks)."""
    data, name = read_document(source, source_name)
    root = parse(data, name)
    _validate(root, name)
    where = SourceMap(path=name)
    return _case(root, where), where


def read_document(source: str | Path | bytes,
                  source_name: str | None = None) -> tuple[bytes, str]:
    """The bytes of a document (a path, or bytes already read) and the name its errors use."""
    if isinstance(source, bytes | bytearray):
        return bytes(source), source_name or "<bytes>"
    name = source_name or str(source)
    try:
        # the file's own descriptor, a read of what it holds, then of what is left up to one
        # byte over the limit, 64 KiB at a time (buffered reads, or reading the limit at once,
        # cost several times as much: an import reads a million files)
        # (a regular file that gave fewer bytes than asked is at its end: no read for that)
        fd = os.open(source, os.O_RDONLY | os.O_CLOEXEC)
        try:
            status = os.fstat(fd)
            asked = min(status.st_size, MAX_BYTES) + 1
            data = os.read(fd, asked)
            while (len(data) <= MAX_BYTES
                   and not (len(data) < asked and stat.S_ISREG(status.st_mode))
                   and (more := os.read(fd, min(MAX_BYTES + 1 - len(data), 1 << 16)))):
                data += more
        finally:
            os.close(fd)
    except IsADirectoryError:
        raise RtdlError("is a folder, not an RTDL file",
                        "give a .xml file (validate accepts folders)", path=name) from None
    except FileNotFoundError:
        raise RtdlError("no such file", "check the path", path=name) from None
    except OSError as error:
        raise RtdlError(f"cannot read the file ({error.strerror})", "check its permissions",
                        path=name) from None
    return data, name


def _line_at(data: bytes, offset: int) -> int:
    return data.count(b"\n", 0, offset) + 1


def parse(data: bytes, name: str) -> etree._Element:
    """The hardened parse of a document's bytes (`name` for errors): its CASE element."""
    if len(data) > MAX_BYTES:
        raise RtdlError(f"file is larger than {MAX_BYTES // 1024} KiB",
                        "split it into sub-cases (SUBTASK CASEREF)", path=name)
    if not data.strip():
        raise RtdlError("file is empty", "write a <CASE> document (see cases/)", path=name, line=1)
    try:
        if not data.isascii():  # (ASCII is UTF-8: most files need no decoding)
            data.decode("utf-8")
    except UnicodeDecodeError as error:
        raise RtdlError("file is not UTF-8 text", "save it as UTF-8", path=name,
                        line=_line_at(data, error.start)) from None
    declared = not data.startswith(USUAL_DECLARATION) and _DECLARED_ENCODING.match(data)
    if declared and declared.group(1).lower().replace(b"_", b"-") not in (b"utf-8", b"utf8"):
        raise RtdlError("the XML declaration names an encoding other than UTF-8",
                        'declare encoding="UTF-8" and save the file as UTF-8',
                        path=name, line=_line_at(data, declared.start(1)))
    # (plain scans first, for a byte most files lack: then no DOCTYPE either)
    marked = b"!" in data and b"<!" in data
    doctype = marked and _DOCTYPE.search(data)
    if doctype:
        raise RtdlError("a DOCTYPE or ENTITY declaration is not allowed in RTDL",
                        "remove the DOCTYPE (RTDL uses no DTDs or entities)",
                        path=name, line=_line_at(data, doctype.start()))
    try:
        root = etree.fromstring(data, _parser())
    except etree.XMLSyntaxError as error:
        line = error.position[0] if error.position else error.lineno
        raise RtdlError(f"not well-formed XML ({_short(error.msg)})",
                        "fix the XML syntax", path=name, line=line or None) from None
    if marked and root.getroottree().docinfo.doctype:  # belt and braces: the scan should say
        raise RtdlError("a DOCTYPE is not allowed in RTDL", "remove the DOCTYPE",
                        path=name, line=1)
    if root.tag != f"{_NS}CASE":
        qname = etree.QName(root)
        if qname.localname == "CASE":
            ns = qname.namespace or "no namespace"
            raise RtdlError(f"CASE is in the wrong namespace ({_short(ns)})",
                            f'add xmlns="{RTDL_NAMESPACE}" to CASE',
                            path=name, line=root.sourceline)
        raise RtdlError(f"the root element is {_short(qname.localname)}, not CASE",
                        f'make <CASE xmlns="{RTDL_NAMESPACE}" ...> the root',
                        path=name, line=root.sourceline)
    return root


def _short(text: str, limit: int = 80) -> str:
    text = " ".join(str(text).split())
    text = text.replace(", use XML_PARSE_HUGE option", "")  # libxml2's advice is not the user's
    text = text.replace(_NS, "").replace("'r:", "'")
    return text if len(text) <= limit else text[: limit - 1] + "…"


@cache
def _libxml2_schema() -> etree.XMLSchema:
    """The same schema compiled by libxml2: ~60x faster than xmlschema's check of a valid case
    (what an import of many files spends its time on)."""
    return etree.XMLSchema(etree.parse(str(SCHEMA_FILE), _parser()))


def schema_accepts(root: etree._Element) -> bool:
    """Whether libxml2 finds the case valid against the schema (no messages: `_validate`)."""
    return _libxml2_schema().validate(root)


def _validate(root: etree._Element, name: str) -> None:
    """libxml2 passes most documents; one it rejects is checked again by xmlschema, whose
    messages (with their lines) are the ones users read."""
    if schema_accepts(root):
        return
    errors: list[RtdlError] = []
    for error in schema().iter_errors(root):
        line = error.sourceline
        child = getattr(error, "invalid_child", None)
        if child is not None and getattr(child, "sourceline", None):
            line = child.sourceline
        where = _short(error.path or "", 60)
        reason = _INT.sub(r"\1 is not a whole number",
                          _short(error.reason or "does not match the schema", 120))
        errors.append(RtdlError(f"{where}: {reason}", _todo(reason), path=name, line=line))
        if len(errors) >= MAX_SCHEMA_ERRORS:
            break
    if errors:
        raise RtdlErrors(errors)


_INT = re.compile(r"invalid literal for int\(\) with base 10: ('.*')")


def _todo(reason: str) -> str:
    """What to do about a schema complaint, by its kind."""
    if "Unexpected child" in reason:
        return "remove that element or put it where the schema expects (btcbr/rtdl/rtdl.xsd)"
    if "missing required attribute" in reason:
        return "add the attribute (see btcbr/rtdl/rtdl.xsd)"
    if "attribute not allowed" in reason:
        return "remove the attribute (see btcbr/rtdl/rtdl.xsd)"
    if "not complete" in reason:
        return "add the missing element (see btcbr/rtdl/rtdl.xsd)"
    return "fix the value to match btcbr/rtdl/rtdl.xsd"


def _tags(*names: str) -> dict[str, str]:
    return {f"{_NS}{name}": name for name in names}


# One pass over each element's children, dispatching on the tag (`find` costs ~4 µs a call:
# the model of a case is built in a few µs per element, what an import of many files pays).
_CASE_TAGS = _tags("CTASKCATEGORY", "CHANDLINGOBJECT", "OBJECTSTATE", "CONTAINER",
                   "CONTEXTINFORMATION", "METADATA", "NUMST", "SUBTASK", "RECOVERY")
_CONTEXT_TAGS = _tags("LOCATION", "USER", "TIME", "CONSTRAINT")
_SUBTASK_TAGS = _tags("TARGET", "SHOBJECT", "NUMAT", "ATOMICACTION", "RECOVERY")
_DESCRIPTION = f"{_NS}DESCRIPTION"
_ALTERNATIVE = f"{_NS}ALTERNATIVE"
_SOURCES = {s.value: s for s in Source}


def _text(el: etree._Element) -> str:
    return (el.text or "").strip()


def _case(root: etree._Element, where: SourceMap) -> Case:
    where.lines[()] = root.sourceline
    texts: dict[str, str] = {}
    context, metadata = Context(), Metadata()
    subtasks: list[SubTask] = []
    recoveries: list[Recovery] = []
    for child in root:
        name = _CASE_TAGS.get(child.tag)
        if name == "SUBTASK":
            subtasks.append(_subtask(child, ("st", len(subtasks)), where))
        elif name == "RECOVERY":
            recoveries.append(_recovery(child, ("r", len(recoveries)), where))
        elif name == "NUMST":
            where.declared[("st",)] = (int(child.text), child.sourceline)
        elif name == "CONTEXTINFORMATION":
            context = _context(child)
        elif name == "METADATA":
            where.lines[("meta",)] = child.sourceline
            description = next((_text(d) for d in child if d.tag == _DESCRIPTION), "")
            metadata = Metadata(source=_SOURCES[child.get("SOURCE", "hand-made")],
                                usage=int(child.get("USAGE", "0")),
                                created=child.get("CREATED", ""), description=description)
        elif name is not None and name not in texts:
            texts[name] = _text(child)
    return Case(id=root.get("ID"), category=texts.get("CTASKCATEGORY", ""),
                object=texts.get("CHANDLINGOBJECT", ""),
                object_state=texts.get("OBJECTSTATE", ""), container=texts.get("CONTAINER", ""),
                context=context, subtasks=tuple(subtasks), recoveries=tuple(recoveries),
                metadata=metadata, version=root.get("VERSION"))


def _context(el: etree._Element) -> Context:
    texts: dict[str, str] = {}
    constraints = []
    for child in el:
        name = _CONTEXT_TAGS.get(child.tag)
        if name == "CONSTRAINT":
            constraints.append((child.get("NAME"), _text(child)))
        elif name is not None and name not in texts:
            texts[name] = _text(child)
    return Context(location=texts.get("LOCATION", ""), user=texts.get("USER", ""),
                   time=texts.get("TIME", ""), constraints=tuple(constraints))


def _subtask(el: etree._Element, key: Key, where: SourceMap) -> SubTask:
    where.lines[key] = el.sourceline
    texts: dict[str, str] = {}
    actions: list[AtomicAction] = []
    recoveries: list[Recovery] = []
    for child in el:
        name = _SUBTASK_TAGS.get(child.tag)
        if name == "ATOMICACTION":
            where.lines[(*key, "a", len(actions))] = child.sourceline
            actions.append(AtomicAction(id=child.get("ID"), name=child.get("NAME"),
                                        value=child.get("VALUE", "")))
        elif name == "RECOVERY":
            recoveries.append(_recovery(child, (*key, "r", len(recoveries)), where))
        elif name == "NUMAT":
            where.declared[(*key, "a")] = (int(child.text), child.sourceline)
        elif name is not None and name not in texts:
            texts[name] = _text(child)
    return SubTask(id=el.get("ID"), name=el.get("NAME"), target=texts.get("TARGET", ""),
                   object=texts.get("SHOBJECT", ""), actions=tuple(actions),
                   recoveries=tuple(recoveries), case_ref=el.get("CASEREF"))


def _recovery(el: etree._Element, key: Key, where: SourceMap) -> Recovery:
    where.lines[key] = el.sourceline
    alt = next((child for child in el if child.tag == _ALTERNATIVE), None) if len(el) else None
    max_attempts = el.get("MAXATTEMPTS")
    return Recovery(step=el.get("STEP"), trigger=el.get("TRIGGER"), reason=el.get("REASON"),
                    retry_from=el.get("RETRYFROM"),
                    max_attempts=int(max_attempts) if max_attempts is not None else 1,
                    alternative=_subtask(alt, (*key, "alt"), where) if alt is not None else None)


# ------------------------------------------------------------------ writing

def dump(case: Case) -> bytes:
    """The case as a pretty, deterministic RTDL document (UTF-8, 2-space indent)."""
    try:
        return _dump(case)
    except ValueError:  # lxml: "All strings must be XML compatible"
        raise RtdlError(f"case {case.id} has text XML cannot hold (control characters)",
                        "remove control characters from its names and values") from None


def _dump(case: Case) -> bytes:
    root = etree.Element(f"{_NS}CASE", nsmap={None: RTDL_NAMESPACE})
    root.set("VERSION", case.version)
    root.set("ID", case.id)
    _sub(root, "CTASKCATEGORY", case.category)
    _sub(root, "CHANDLINGOBJECT", case.object)
    _sub(root, "OBJECTSTATE", case.object_state)
    _sub(root, "CONTAINER", case.container)
    ctx = _sub(root, "CONTEXTINFORMATION")
    _sub(ctx, "LOCATION", case.context.location)
    _sub(ctx, "USER", case.context.user)
    _sub(ctx, "TIME", case.context.time)
    for name, value in case.context.constraints:
        _sub(ctx, "CONSTRAINT", value).set("NAME", name)
    meta = _sub(root, "METADATA")
    meta.set("SOURCE", Source(case.metadata.source).value)
    meta.set("USAGE", str(case.metadata.usage))
    if case.metadata.created:
        meta.set("CREATED", case.metadata.created)
    if case.metadata.description:
        _sub(meta, "DESCRIPTION", case.metadata.description)
    _sub(root, "NUMST", str(case.num_subtasks))
    for st in case.subtasks:
        _dump_subtask(root, "SUBTASK", st)
    for rec in case.recoveries:
        _dump_recovery(root, rec)
    etree.indent(root, space="  ")
    body = etree.tostring(root, encoding="UTF-8", xml_declaration=False)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + body + b"\n"


def _sub(parent: etree._Element, tag: str, text: str | None = None) -> etree._Element:
    child = etree.SubElement(parent, f"{_NS}{tag}")
    if text is not None:
        child.text = text
    return child


def _dump_subtask(parent: etree._Element, tag: str, st: SubTask) -> None:
    el = _sub(parent, tag)
    el.set("ID", st.id)
    el.set("NAME", st.name)
    if st.case_ref is not None:
        el.set("CASEREF", st.case_ref)
    _sub(el, "TARGET", st.target)
    _sub(el, "SHOBJECT", st.object)
    _sub(el, "NUMAT", str(st.num_actions))
    for a in st.actions:
        action = _sub(el, "ATOMICACTION")
        action.set("ID", a.id)
        action.set("NAME", a.name)
        action.set("VALUE", a.value)
    for rec in st.recoveries:
        _dump_recovery(el, rec)


def _dump_recovery(parent: etree._Element, rec: Recovery) -> None:
    el = _sub(parent, "RECOVERY")
    el.set("STEP", rec.step)
    el.set("TRIGGER", rec.trigger)
    if rec.reason is not None:
        el.set("REASON", rec.reason)
    if rec.retry_from is not None:
        el.set("RETRYFROM", rec.retry_from)
    if rec.retry_from is not None or rec.max_attempts != 1:
        el.set("MAXATTEMPTS", str(rec.max_attempts))
    if rec.alternative is not None:
        _dump_subtask(el, "ALTERNATIVE", rec.alternative)
