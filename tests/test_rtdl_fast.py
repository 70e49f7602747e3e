"""The import's fast path (`rtdl.fast`, `importing.fast_row`) accepts exactly what the full path
(`load_with_source` + `check_case` + `row`) accepts, and makes the same row of it; parsing many
files together (`importing.fast_rows`, `fast.vouch_all`) gives each file its answer alone, and
files that would make a well-formed batch only together are each refused as alone.

The corpus: every shipped case, every file of tests/data/bad_rtdl, the shipped cases as `dump`
writes them, and files made here from one valid case: one per rule of `btcbr.rtdl.checks`
broken (the table `BROKEN`: the full path must give that rule's message), and valid ones written
unusually (entities, CDATA, comments, a prefix, signs in counts …). The only files the full path
accepts that the fast path leaves to it are the ones it must: a CASEREF (references between
files need the model) or no CREATED time (the row is written out with the time of the import).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pytest

from btcbr.casebase.importing import _check_full, _Checked, check_chunk, fast_row, fast_rows, row
from btcbr.core.errors import RtdlError
from btcbr.paths import CASES_DIR
from btcbr.rtdl import checks
from btcbr.rtdl.checks import check_case
from btcbr.rtdl.io import dump, load_with_source, read_document
from btcbr.rtdl.multierror import flatten

BAD = Path(__file__).parent / "data" / "bad_rtdl"

BASE = """<?xml version="1.0" encoding="UTF-8"?>
<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="base">
  <CTASKCATEGORY> bring </CTASKCATEGORY>
  <CHANDLINGOBJECT>cup</CHANDLINGOBJECT>
  <CONTEXTINFORMATION>
    <LOCATION>kitchen</LOCATION>
    <TIME>07:30</TIME>
    <CONSTRAINT NAME="carry">upright</CONSTRAINT>
  </CONTEXTINFORMATION>
  <METADATA SOURCE="adapted" USAGE="3" CREATED="2026-12-13T00:00:00Z">
    <DESCRIPTION>the base of the mutations</DESCRIPTION>
  </METADATA>
  <NUMST>4</NUMST>
  <SUBTASK ID="1" NAME="Move_to_location">
    <TARGET>kitchen</TARGET>
    <NUMAT>3</NUMAT>
    <ATOMICACTION ID="1.1" NAME="InvokePathPlanner" VALUE="kitchen"/>
    <ATOMICACTION ID="1.2" NAME="Navigation"/>
    <ATOMICACTION ID="1.3" NAME="FindLocationFromVision" VALUE="near"/>
    <RECOVERY STEP="1.3" TRIGGER="FAILURE" RETRYFROM="1.1" MAXATTEMPTS="3"/>
    <RECOVERY STEP="1.2" TRIGGER="FAILURE" REASON="no_path" RETRYFROM="1.2"/>
  </SUBTASK>
  <SUBTASK ID="2" NAME="Grasp_object">
    <SHOBJECT>cup</SHOBJECT>
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="2.1" NAME="PreshapeGripper" VALUE="cylinder"/>
    <ATOMICACTION ID="2.2" NAME="GraspCylinder" VALUE=""/>
    <RECOVERY STEP="2.2" TRIGGER="FAILURE" REASON="slipped">
      <ALTERNATIVE ID="2a" NAME="Grasp_object">
        <NUMAT>2</NUMAT>
        <ATOMICACTION ID="2a.1" NAME="MoveArm" VALUE="ready"/>
        <ATOMICACTION ID="2a.2" NAME="GraspBox"/>
        <RECOVERY STEP="2a.2" TRIGGER="FAILURE" RETRYFROM="2a.1"/>
      </ALTERNATIVE>
    </RECOVERY>
  </SUBTASK>
  <SUBTASK ID="3" NAME="Wait">
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="3.1" NAME="Wait" VALUE="2.5"/>
    <ATOMICACTION ID="3.2" NAME="GoForward" VALUE="0.5"/>
  </SUBTASK>
  <SUBTASK ID="4" NAME="Handover_object">
    <NUMAT>2</NUMAT>
    <ATOMICACTION ID="4.1" NAME="HandOver" VALUE="politely"/>
    <ATOMICACTION ID="4.2" NAME="Stop"/>
  </SUBTASK>
  <RECOVERY STEP="4" TRIGGER="FAILURE" RETRYFROM="3" MAXATTEMPTS="2"/>
  <RECOVERY STEP="1" TRIGGER="FAILURE" REASON="not_visible">
    <ALTERNATIVE ID="1b" NAME="Move_to_location">
      <NUMAT>1</NUMAT>
      <ATOMICACTION ID="1b.1" NAME="GoToward" VALUE="hallway"/>
    </ALTERNATIVE>
  </RECOVERY>
</CASE>
"""


def _edit(old: str, new: str) -> str:
    assert BASE.count(old) == 1, old
    return BASE.replace(old, new)


# (name, the mutation, a fragment of the message the full path gives): a rule broken each
BROKEN = {
    "numst": (_edit("<NUMST>4", "<NUMST>5"), "NUMST is 5 but the case has 4 sub-tasks"),
    "subtask-id-twice": (_edit('ID="3" NAME="Wait"', 'ID="1" NAME="Wait"').replace(
        'ID="3.1"', 'ID="1.4"').replace('ID="3.2"', 'ID="1.5"').replace(
        'RETRYFROM="3"', 'RETRYFROM="2"'), "step id '1' is used twice"),
    "action-id-twice": (_edit('ID="3.2"', 'ID="3.1"'), "step id '3.1' is used twice"),
    "alternative-id-twice": (_edit('ID="1b" ', 'ID="3" ').replace('ID="1b.1"', 'ID="3.9"'),
                             "step id '3' is used twice"),
    "subtask-name": (_edit('NAME="Wait">', 'NAME="Waiting">'), "not in the sub-task catalogue"),
    "alternative-name": (_edit('ID="1b" NAME="Move_to_location"', 'ID="1b" NAME="Fly"'),
                         "not in the sub-task catalogue"),
    "numat": (_edit("<NUMAT>3", "<NUMAT>2"), "NUMAT of sub-task 1 is 2 but it has 3"),
    "alternative-numat": (_edit("<NUMAT>1", "<NUMAT>2"), "NUMAT of sub-task 1b is 2 but it has 1"),
    "caseref-with-actions": (_edit('ID="3" NAME="Wait"', 'ID="3" NAME="Wait" CASEREF="base"'),
                             "but also has its own actions"),
    "action-prefix": (_edit('ID="3.2"', 'ID="4.9"'), "does not start with its sub-task id"),
    "action-prefix-alone": (_edit('ID="3.2"', 'ID="3."'), "does not start with its sub-task id"),
    "action-name": (_edit('NAME="Navigation"', 'NAME="Teleport"'), "is not in the taxonomy"),
    "value-none": (_edit('NAME="Stop"', 'NAME="Stop" VALUE="now"'), "takes no VALUE"),
    "value-choice": (_edit('VALUE="politely"', 'VALUE="rudely"'), "is not one of"),
    "value-number": (_edit('VALUE="2.5"', 'VALUE="soon"'), "is not a number"),
    "value-negative": (_edit('VALUE="2.5"', 'VALUE="-1"'), "is negative"),
    "value-distance": (_edit('VALUE="0.5"', 'VALUE="0"'), "not a positive distance"),
    "value-name": (_edit('VALUE="kitchen"', 'VALUE="Kitchen Sink"'), "is not a name"),
    "value-pair": (_edit('NAME="GoToward" VALUE="hallway"', 'NAME="GoBetween" VALUE="hall"'),
                   "two names separated by"),
    "value-in-alternative": (_edit('VALUE="ready"', 'VALUE="up"'), "is not one of"),
    "recovery-step": (_edit('STEP="1.3"', 'STEP="1.9"'), "is not one of the actions"),
    "case-recovery-step": (_edit('STEP="4" ', 'STEP="9" '), "is not one of the sub-tasks"),
    "second-next-to-alternative": (
        _edit('REASON="not_visible">', 'REASON="not_visible">').replace(
            '  <RECOVERY STEP="4"', '  <RECOVERY STEP="1" TRIGGER="FAILURE" REASON="not_visible"'
            ' RETRYFROM="1"/>\n  <RECOVERY STEP="4"'), "next to an ALTERNATIVE"),
    "maxattempts": (_edit('MAXATTEMPTS="2"', 'MAXATTEMPTS="0"'), "MAXATTEMPTS is 0"),
    "both": (_edit('REASON="slipped">', 'REASON="slipped" RETRYFROM="2.1">'),
             "has both RETRYFROM and ALTERNATIVE"),
    "neither": (_edit(' REASON="no_path" RETRYFROM="1.2"/>', ' REASON="no_path"/>'),
                "has neither RETRYFROM nor ALTERNATIVE"),
    "retryfrom": (_edit('RETRYFROM="1.1"', 'RETRYFROM="7.1"'), "RETRYFROM '7.1' is not one of"),
    "retry-later": (_edit('RETRYFROM="1.1"', 'RETRYFROM="1.3"').replace(
        'STEP="1.3" TRIGGER', 'STEP="1.1" TRIGGER'), "retries from the later step"),
    "alternative-caseref": (_edit('ID="1b" NAME', 'CASEREF="base" ID="1b" NAME'),
                            "has a CASEREF"),
    "crossing-spans": (_edit('REASON="no_path" RETRYFROM="1.2"', 'RETRYFROM="1.2"').replace(
        'STEP="1.2" TRIGGER', 'STEP="1.2" TRIGGER').replace(
        '<RECOVERY STEP="1.3" TRIGGER="FAILURE" RETRYFROM="1.1" MAXATTEMPTS="3"/>',
        '<RECOVERY STEP="1.2" TRIGGER="FAILURE" RETRYFROM="1.1"/>').replace(
        '<RECOVERY STEP="1.2" TRIGGER="FAILURE" RETRYFROM="1.2"/>',
        '<RECOVERY STEP="1.3" TRIGGER="FAILURE" RETRYFROM="1.2"/>'), "crosses the span"),
    "alternative-replaces-caseref": (
        _edit('<SUBTASK ID="1" NAME="Move_to_location">', '<SUBTASK ID="1" '
              'NAME="Move_to_location" CASEREF="base">').replace(
            "<NUMAT>3</NUMAT>", "<NUMAT>0</NUMAT>").replace(
            '    <ATOMICACTION ID="1.1" NAME="InvokePathPlanner" VALUE="kitchen"/>\n'
            '    <ATOMICACTION ID="1.2" NAME="Navigation"/>\n'
            '    <ATOMICACTION ID="1.3" NAME="FindLocationFromVision" VALUE="near"/>\n'
            '    <RECOVERY STEP="1.3" TRIGGER="FAILURE" RETRYFROM="1.1" MAXATTEMPTS="3"/>\n'
            '    <RECOVERY STEP="1.2" TRIGGER="FAILURE" REASON="no_path" RETRYFROM="1.2"/>\n',
            ""), "cannot replace sub-task 1"),
    "schema": (_edit("<NUMST>4", "<NUMST>four"), "is not a whole number"),
    "parse": (_edit("</CASE>", "</CAS>"), "not well-formed"),
}

# valid, written unusually: both paths must accept them and make the same row
VALID = {
    "base": BASE,
    "entities": _edit("<CHANDLINGOBJECT>cup", "<CHANDLINGOBJECT>c&#x75;p &amp; saucer").replace(
        'VALUE="kitchen"', 'VALUE="kitch&#101;n"'),
    "cdata-and-comment": _edit("<LOCATION>kitchen", "<LOCATION><![CDATA[kit]]><!-- c -->chen"),
    "crlf": BASE.replace("\n", "\r\n"),
    "spaced": _edit("<LOCATION>kitchen", "<LOCATION>\n  kitchen ").replace(
        "<CHANDLINGOBJECT>cup", "<CHANDLINGOBJECT>  cup\t"),
    "signed-counts": _edit("<NUMST>4", "<NUMST> +004 ").replace("<NUMAT>3", "<NUMAT>\n3\n"),
    "prefixed": BASE.replace("<", "<r:").replace("<r:/", "</r:").replace("<r:?", "<?").replace(
        "<r:!", "<!").replace('xmlns="', 'xmlns:r="'),
    "attribute-order": _edit('ID="1.1" NAME="InvokePathPlanner" VALUE="kitchen"',
                             "VALUE = 'kitchen'  NAME='InvokePathPlanner' ID='1.1'"),
    "tabs-in-values": _edit('VALUE="2.5"', 'VALUE="&#9;2.5 "').replace(
        "<TIME>07:30", "<TIME>07:30"),
    "no-context": BASE.replace(BASE[BASE.index("  <CONTEXTINFORMATION>"):
                                    BASE.index("  <METADATA")], ""),
    "defaults": _edit('SOURCE="adapted" USAGE="3" ', ""),
    "blank-lines-first": BASE.replace("?>\n", "?>\n\n\n\n"),  # CASE on line 5
    "no-declaration": BASE[BASE.index("<CASE"):],
    "bom": "\ufeff" + BASE,
    "bom-no-declaration": "\ufeff" + BASE[BASE.index("<CASE"):],
    "non-ascii": _edit("<DESCRIPTION>the base", "<DESCRIPTION>la base — für Öl").replace(
        "<CONTAINER>", "<CONTAINER>").replace("<CHANDLINGOBJECT>cup", "<CHANDLINGOBJECT>tasse"),
}
# valid, but for the full path alone
LEFT_TO_FULL = {
    "no-created": _edit(' CREATED="2026-12-13T00:00:00Z"', ""),
}

def full(data: bytes, name: str) -> tuple[list[str], tuple | None]:
    """The full path: the messages, and the row when there are none."""
    try:
        case, where = load_with_source(data, source_name=name)
    except RtdlError as error:
        return [e.what for e in flatten(error)], None
    problems = [e.what for e in check_case(case, where)]
    return problems, None if problems else row(case, data)


def corpus() -> dict[str, bytes]:
    files = {f"shipped/{p.name}": p.read_bytes() for p in sorted(CASES_DIR.glob("*.xml"))}
    files |= {f"bad/{p.name}": p.read_bytes() for p in sorted(BAD.glob("*.xml"))}
    for p in sorted(CASES_DIR.glob("*.xml")):
        case, _ = load_with_source(p)
        files[f"dumped/{p.name}"] = dump(case)
    for kind, table in (("broken", {k: v for k, (v, _) in BROKEN.items()}), ("valid", VALID),
                        ("full", LEFT_TO_FULL)):
        files |= {f"{kind}/{k}": v.encode() for k, v in table.items()}
    return files


CORPUS = corpus()


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_the_fast_path_accepts_what_the_full_path_accepts_with_the_same_row(name: str):
    data = CORPUS[name]
    problems, expected = full(data, name)
    fast = fast_row(data, name)
    if fast is not None:
        assert not problems, (name, problems)
        assert fast[2] == expected
        assert fast[0] == expected[0]
    elif not problems:  # accepted by the full path alone: only what it must take
        assert b"CASEREF" in data or b"CREATED" not in data, name


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_each_broken_file_breaks_its_rule(name: str):
    data, message = BROKEN[name]
    problems, _ = full(data.encode(), name)
    assert any(message in p for p in problems), (name, problems)
    assert fast_row(data.encode(), name) is None


def test_the_fast_path_takes_the_shipped_cases_and_the_unusual_valid_ones():
    taken = [n for n in CORPUS if fast_row(CORPUS[n], n) is not None]
    shipped = [n for n in CORPUS if n.startswith(("shipped/", "dumped/"))
               and b"CASEREF" not in CORPUS[n]]
    assert set(shipped) | {f"valid/{k}" for k in VALID} <= set(taken)
    assert not any(n.startswith("full/") for n in taken)


def test_the_corpus_reaches_every_check_of_check_case():
    """Each line of checks.py that reports a problem runs for some file of the corpus (but the
    TRIGGER one: the schema refuses any other TRIGGER first, as bad-trigger.xml shows)."""
    path = checks.__file__
    lines = Path(path).read_text().splitlines()
    sites = {n for n, text in enumerate(lines, 1)
             if re.search(r"report\.add\(|problems\.append\(", text)}
    trigger = {n for n in sites if "unknown TRIGGER" in lines[n - 1]}
    reached: set[int] = set()

    def trace(frame, event, arg):
        if frame.f_code.co_filename != path:
            return None

        def line(frame, event, arg):
            if event == "line":
                reached.add(frame.f_lineno)
            return line
        return line

    sys.settrace(trace)
    try:
        for name, data in CORPUS.items():
            full(data, name)
    finally:
        sys.settrace(None)
    assert len(sites) > 15 and sites - reached == trigger
    assert "unknown TRIGGER" not in " ".join(full((BAD / "bad-trigger.xml").read_bytes(), "t")[0])


def test_remembered_answers_change_no_verdict(monkeypatch):
    """The walk remembers the taxonomy's answer for a VALUE and the verdict on a sub-task's
    retry edges (`fast._FITS`, `fast._EDGES`): every file of the corpus gets the same row or
    None whether the tables start empty, were filled by the whole corpus in the other order,
    or are forgotten after every answer."""
    from btcbr.rtdl import fast

    def verdicts(names):
        return {n: fast_row(CORPUS[n], n) for n in names}

    fast._FITS.clear()
    fast._EDGES.clear()
    cold = {}
    for n in sorted(CORPUS):  # each file alone, the tables empty
        fast._FITS.clear()
        fast._EDGES.clear()
        cold |= verdicts([n])
    warm = verdicts(sorted(CORPUS, reverse=True))
    assert fast._EDGES and fast._FITS  # remembered: the second pass answers from them
    assert verdicts(sorted(CORPUS)) == warm == cold
    monkeypatch.setattr(fast, "_MEMO", 1)  # bounded: each new answer forgets the others
    fast._FITS.clear()
    fast._EDGES.clear()
    assert verdicts(sorted(CORPUS)) == cold
    assert len(fast._EDGES) <= 1 and len(fast._FITS) <= 1


def test_a_batch_gives_every_file_the_answer_it_gets_alone(monkeypatch):
    """Over the whole corpus at once, in file order and reversed (other neighbours, other
    lines before each file in its batch), each file gets the (id, line, row) or None it gets
    alone; the usual files were parsed in batches (`fast._batch` answered), the others alone."""
    from btcbr.rtdl import fast

    batched = []
    real = fast._batch

    def batch(bodies):
        found = real(bodies)
        batched.append(found is not None and len(bodies))
        return found

    monkeypatch.setattr(fast, "_batch", batch)
    names = sorted(CORPUS)
    alone = {n: fast_row(CORPUS[n], n) for n in names}
    assert alone["valid/blank-lines-first"][1] == 5
    for order in (names, names[::-1]):
        assert fast_rows([(CORPUS[n], n) for n in order]) == [alone[n] for n in order]
    batched.clear()  # (the corpus's bad files made their batches fall back to one by one)
    good = [n for n in names if n.startswith(("shipped/", "valid/")) and alone[n]
            and b"<!" not in CORPUS[n] and b"<?xml version='1.0'" not in CORPUS[n]]
    assert fast_rows([(CORPUS[n], n) for n in good]) == [alone[n] for n in good]
    assert batched and all(batched)


def _without_declaration(text: str) -> str:
    return text[text.index("<CASE"):]


def _base(case_id: str) -> str:
    return BASE.replace('ID="base"', f'ID="{case_id}"')


_SPLIT = BASE.index('<SUBTASK ID="3"')
_QUOTE = BASE.index('ID="2"') + len('ID="')
# Files that are not well-formed alone (or are, but must not be batched), some of which make
# a well-formed document together when one follows the other with an end mark between
ADVERSARIAL = {
    "open": BASE[:_SPLIT] + '<SUBTASK ID="3" NAME="Wait">',  # and "close" ends them
    "close": BASE[_SPLIT + len('<SUBTASK ID="3" NAME="Wait">'):],
    "opens-a-comment": _base("c1") + "<!--",
    "closes-the-comment": "-->" + _without_declaration(_base("c2")),
    "opens-a-pi": _base("p1") + "<?x",
    "closes-the-pi": "?>" + _without_declaration(_base("p2")),
    "opens-a-value": _base("v1")[:_QUOTE],
    "closes-the-value": _base("v1")[_QUOTE:],
    "text-after-case": _base("t1") + "left over\n",
    "no-break-space-after-case": _base("t2") + "\u00a0",
    "two-cases": _base("two1") + _without_declaration(_base("two2")),
    "an-end-mark": _base("m1") + "<btcbr-import-end/>" + _without_declaration(_base("m2")),
    "opens-an-end-mark": _base("m4") + "<btcbr-import-end>",
    "closes-the-end-mark": "</btcbr-import-end>" + _without_declaration(_base("m5")),
    "ends-the-batch": _base("m3") + "</btcbr-import-batch><btcbr-import-batch>",
    "empty": "",
    "white": "\n  \n",
    "undeclared-prefix": _edit("<NUMST>4", "<x:NOTE/><NUMST>4"),
    "bom-before-text": "\ufeffx" + _without_declaration(_base("bom")),
    "space-referred-to-before": "&#32;" + _without_declaration(_base("r1")),
    "line-referred-to-after": _base("r2") + "&#10;",
    "space-referred-to-after-a-declaration": _base("r3").replace("?>\n", "?>&#x20;"),
}


@pytest.mark.parametrize("guards", ["all", "no batch schema", "no batch marks"])
def test_files_that_are_well_formed_only_together_are_each_refused_as_alone(
        tmp_path, monkeypatch, guards):
    """Between valid files, each adversarial file gets the problems it gets checked alone (and
    no row); the valid ones their rows; in every order. Each guard of `fast._batch` is enough
    without the others: the batch's children checked (each CASE validated alone instead of
    the batch by its schema), or the files holding the marks' names not kept out."""
    from btcbr.rtdl import fast, io

    if guards == "no batch schema":
        class EachCase:
            def validate(self, root):
                return all(io.schema_accepts(case) for case in root[::2])

        monkeypatch.setattr(fast, "_batch_schema", EachCase)
    elif guards == "no batch marks":
        monkeypatch.setattr(fast, "_MARKS", b"\0no such bytes\0")
    good = [tmp_path / f"good-{i}.xml" for i in range(len(ADVERSARIAL))]
    for i, path in enumerate(good):
        path.write_text(_base(f"good-{i}"))
    bad = {}
    for name, text in ADVERSARIAL.items():
        bad[name] = tmp_path / f"{name}.xml"
        bad[name].write_bytes(text.encode())
    adjacent = [*good[:3], *bad.values(), *good[3:]]
    between = [p for pair in zip(good, bad.values(), strict=True) for p in pair]
    for paths in (adjacent, adjacent[::-1], between):
        paths = [str(p) for p in paths]
        together = check_chunk((0, paths))
        assert len(together.rows) == len(good)
        for number, path in enumerate(paths):
            alone = _Checked(number)  # the full path, file by file: the user's messages
            _check_full(number, *read_document(path), alone)
            assert [p for p in together.problems if p[0] == number] == alone.problems
            assert together.ids[number] == (alone.ids[0] if alone.ids else None)
            if "good-" not in path:
                assert alone.problems or not alone.ids, path
            else:
                assert alone.rows[0] in together.rows


def test_an_import_with_files_well_formed_only_together_writes_nothing(case_db, tmp_path):
    from btcbr.casebase import CaseBase
    from btcbr.rtdl.multierror import RtdlErrors

    for i in range(40):
        (tmp_path / f"good-{i:02d}.xml").write_text(_base(f"good-{i}"))
    (tmp_path / "good-10.xml").write_text(ADVERSARIAL["open"])
    (tmp_path / "good-11.xml").write_text(ADVERSARIAL["close"])
    (tmp_path / "good-20.xml").write_text(ADVERSARIAL["text-after-case"])
    with CaseBase.open(case_db) as cb:
        before = len(cb)
        with pytest.raises(RtdlErrors) as error:
            cb.import_paths([tmp_path])
        assert len(cb) == before
    found = {Path(e.path).name for e in error.value.errors}
    assert found == {"good-10.xml", "good-11.xml", "good-20.xml"}


_TOKENS = ("&#32;", "&#10;", "&#x9;", "<", ">", "</CASE>", "<x/>", "</x>", "<x>", '"', "'", "]]>",
           "&amp;", "&lt;", "&#60;", "/>", "=", " ", "\n", "\r", "\r\n", "\u00a0", "\ufeff", "<!--",
           "-->", "<?x", "?>", "<![CDATA[", '<?xml version="1.0" encoding="UTF-8"?>', "</SUBTASK>",
           '<SUBTASK ID="9" NAME="Wait">', '<CASE xmlns="urn:btcbr:rtdl:1" VERSION="1.0" ID="z">')


def test_batches_of_mangled_and_split_files_answer_as_each_file_alone(monkeypatch):
    """Seeded: batches of valid files, files with tokens put in or bytes cut out, and valid
    files cut in two (both halves in the batch, one after the other): `vouch_all` gives each
    file what `vouch` gives it alone (some batches pass whole, the others fall back)."""
    import random

    from btcbr.rtdl import fast

    rng = random.Random(13)
    passed = []
    real = fast._batch

    def batch(bodies):
        found = real(bodies)
        passed.append(found is not None)
        return found

    def valid(i: int) -> str:
        text = _base(f"f{i}")
        return text if rng.random() < 0.7 else _without_declaration(text)

    def mangled(text: str) -> str:
        for _ in range(rng.choice((1, 1, 2, 3))):
            at = rng.randrange(len(text) + 1)
            if rng.random() < 0.6:
                text = text[:at] + rng.choice(_TOKENS) + text[at:]
            else:
                text = text[:at] + text[at + rng.randrange(1, 20):]
        return text

    monkeypatch.setattr(fast, "_batch", batch)
    for _ in range(300):
        texts: list[str] = []
        for _ in range(rng.randrange(2, 12)):
            kind = rng.random()
            if kind < 0.4:
                texts.append(valid(len(texts)))
            elif kind < 0.7:
                texts.append(mangled(valid(len(texts))))
            else:
                whole = valid(len(texts))
                cut = rng.randrange(len(whole))
                texts += [whole[:cut], whole[cut:]]
        documents = [t.encode() for t in texts]
        assert fast.vouch_all(documents) == [fast.vouch(d, "") for d in documents], texts
    assert 30 < sum(passed) < len(passed)


def test_no_batches_if_the_schema_ever_has_ids(monkeypatch, tmp_path):
    """An IDREF in the whole batch would resolve to another file's ID: a schema with ID
    types makes no batch schema, and every file is parsed alone."""
    from btcbr.rtdl import fast, io

    schema = tmp_path / "rtdl.xsd"
    schema.write_bytes(io.SCHEMA_FILE.read_bytes().replace(
        b'name="CASEREF" type="r:IdType"', b'name="CASEREF" type="xs:IDREF"'))
    assert schema.read_bytes() != io.SCHEMA_FILE.read_bytes()
    monkeypatch.setattr(io, "SCHEMA_FILE", schema)
    fast._batch_schema.cache_clear()
    try:
        assert fast._batch_schema() is None
        documents = [_base(f"i{i}").encode() for i in range(3)]
        answers = fast.vouch_all(documents)
        assert answers == [fast.vouch(d, "") for d in documents] and all(answers)
    finally:
        monkeypatch.undo()
        fast._batch_schema.cache_clear()
    assert fast._batch_schema() is not None
