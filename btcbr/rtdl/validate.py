"""Validating many RTDL files at once: every problem in every file, then the references between.

This is what `btcbr cases validate` and the case-library test use. A folder means its `*.xml`
files in name order. A CASEREF that none of the given files defines is looked up among the other
`*.xml` files of the referring file's folder, so one file of a library validates on its own.
"""

from __future__ import annotations

import os
from collections import ChainMap
from collections.abc import Iterable, Mapping
from pathlib import Path

from btcbr.core.errors import RtdlError
from btcbr.rtdl.checks import check_case, check_references
from btcbr.rtdl.io import load_with_source
from btcbr.rtdl.model import Case
from btcbr.rtdl.multierror import RtdlErrors, flatten
from btcbr.rtdl.source import SourceMap


def rtdl_files(paths: Iterable[str | Path]) -> tuple[list[str], list[RtdlError]]:
    """The files `paths` name (folders expanded to their sorted `*.xml`), and the missing ones.
    Names are strings, as `Path` would print them (a million `Path`s cost seconds)."""
    files: list[tuple[str, str]] = []  # (as named, real path)
    errors: list[RtdlError] = []
    for p in paths:
        path = Path(p)
        if not str(p).strip():  # Path("") is ".": an empty argument must not mean "here"
            errors.append(RtdlError("an empty path", "give an RTDL file or folder", path="''"))
            continue
        try:
            is_dir, exists = path.is_dir(), path.exists()
        except OSError as error:  # a name too long for the file system, …
            errors.append(RtdlError(f"cannot use this path ({error.strerror})", "check the path",
                                    path=str(p)))
            continue
        if is_dir:
            try:
                found = _xml_files(path)
            except OSError as error:
                errors.append(RtdlError(f"cannot read the folder ({error.strerror})",
                                        "check its permissions", path=str(p)))
                continue
            if not found:
                errors.append(RtdlError("folder has no .xml files", "give RTDL files or folders",
                                        path=str(p)))
            files.extend(found)
        elif exists:
            files.append((str(path), str(path.resolve())))
        else:
            errors.append(RtdlError("no such file or folder", "check the path", path=str(p)))
    unique: dict[str, str] = {}  # a file named twice (a folder and one of its files) is one
    for f, real in files:
        unique.setdefault(real, f)
    return list(unique.values()), errors


def _xml_files(folder: Path) -> list[tuple[str, str]]:
    """The folder's `*.xml` files (as `glob` names them: not hidden), sorted, each with its
    real path: the folder is resolved once, a symbolic link on its own (a million files
    cost one `scandir`, not a million `resolve`s)."""
    shown = str(folder)
    named = "" if shown == "." else os.path.join(shown, "")  # as os.path.join(shown, name)
    real = os.path.join(str(folder.resolve()), "")
    names, links = [], set()
    with os.scandir(folder) as entries:
        for e in entries:
            if e.name.endswith(".xml") and not e.name.startswith("."):
                names.append(e.name)
                if e.is_symlink():
                    links.add(e.name)
    names.sort()
    return [(named + name, str(Path(named + name).resolve()) if name in links else real + name)
            for name in names]


def validate_paths(paths: Iterable[str | Path],
                   stored: Mapping[str, Case] | None = None) -> list[Case]:
    """Load and check every RTDL file under `paths`; the cases, or `RtdlErrors` listing all.

    `stored` (the case base being imported into) resolves CASEREFs instead of the folders'
    other files: a stored case may only refer to cases stored with it or before it.
    """
    files, errors = rtdl_files(paths)
    cases: dict[str, Case] = {}
    sources: dict[str, SourceMap] = {}
    loaded: list[Case] = []
    for path in files:
        try:
            case, where = load_with_source(path)
        except RtdlError as error:
            errors.extend(flatten(error))
            continue
        errors.extend(check_case(case, where))
        if case.id in cases:
            errors.append(RtdlError(f"case id '{case.id}' is also used by {sources[case.id].path}",
                                    "give every case its own ID", path=where.path,
                                    line=where.line(())))
            continue
        cases[case.id], sources[case.id] = case, where
        loaded.append(case)
    # (typeshed wants every map of a ChainMap mutable; only the first one is written)
    known = ChainMap(dict(cases), stored if stored is not None else {})  # type: ignore[arg-type]
    scanned: set[Path] = set()
    for case_id in list(cases) if stored is None else ():  # siblings count unless importing
        folder = Path(sources[case_id].path or "").parent
        if folder not in scanned and _missing_refs(cases[case_id], known):
            scanned.add(folder)
            for case, where in _siblings(folder, known).values():
                known[case.id] = case
                sources.setdefault(case.id, where)
    errors.extend(check_references(known, sources, roots=list(cases)))
    if errors:
        raise RtdlErrors(errors)
    return loaded


def load_library(folder: str | Path) -> dict[str, Case]:
    """Every case of a library folder by id (all valid, or `RtdlErrors`)."""
    return {case.id: case for case in validate_paths([folder])}


def _missing_refs(case: Case, known: Mapping[str, Case]) -> list[str]:
    refs = [st.case_ref for st in case.subtasks if st.case_ref is not None]
    refs += [r.alternative.case_ref for st in case.subtasks for r in st.recoveries
             if r.alternative is not None and r.alternative.case_ref is not None]
    return [ref for ref in refs if ref not in known]


def _siblings(folder: Path, known: Mapping[str, Case]) -> dict[str, tuple[Case, SourceMap]]:
    """Cases of `folder` not yet known; files that do not load are skipped (not asked about)."""
    found: dict[str, tuple[Case, SourceMap]] = {}
    for path in sorted(folder.glob("*.xml")):
        try:
            case, where = load_with_source(path)
        except RtdlError:
            continue
        if case.id not in known and case.id not in found:
            found[case.id] = (case, where)
    return found
