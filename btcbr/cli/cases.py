"""`btcbr cases ...`: work with RTDL case files (validate, show).

One function per sub-command; each returns the exit code. `validate` prints every problem of
every file, one line each, so a whole library is fixed in one pass.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from btcbr.errors import CommandError, RtdlError
from btcbr.paths import CASES_DIR
from btcbr.rtdl import Case, load, validate_paths
from btcbr.rtdl.checks import did_you_mean
from btcbr.rtdl.multierror import flatten
from btcbr.rtdl.outline import outline


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("cases", help="validate and inspect RTDL case files",
                            description="Work with RTDL case files and the case library.")
    cases = parser.add_subparsers(dest="cases_command", metavar="SUBCOMMAND")
    parser.set_defaults(func=lambda args: _help(parser))

    validate = cases.add_parser("validate", help="check RTDL files or folders",
                                description="Check RTDL files (folders: their *.xml files); "
                                            "print 'ok N cases' or one line per problem; "
                                            "exit 0 or 2.")
    validate.add_argument("paths", nargs="+", metavar="PATH", help="an RTDL file or folder")
    validate.set_defaults(func=cases_validate)

    show = cases.add_parser("show", help="print a case as a readable outline",
                            description="Print a case (a file, or a case ID in cases/) as an "
                                        "outline: features, context, sub-tasks, recovery edges.")
    show.add_argument("case", metavar="FILE_OR_ID", help="an RTDL file or a case ID")
    show.set_defaults(func=cases_show)


def _help(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def cases_validate(args: argparse.Namespace) -> int:
    try:
        found = validate_paths(args.paths)
    except RtdlError as error:
        for one in flatten(error):
            print(f"btcbr: {one}", file=sys.stderr)
        return error.exit_code
    print(f"ok {len(found)} case{'s' * (len(found) != 1)}")
    return 0


def cases_show(args: argparse.Namespace) -> int:
    case, origin = find_case(args.case)
    print(outline(case, origin=origin))
    return 0


def find_case(ref: str, folder: Path = CASES_DIR) -> tuple[Case, str]:
    """The case a FILE_OR_ID names: an existing file, else a case ID in `folder`."""
    path = Path(ref)
    if path.is_file() or ref.endswith(".xml"):
        return load(path), str(path)
    named = folder / f"{ref}.xml"
    if named.is_file():
        case = load(named)
        if case.id == ref:
            return case, str(named)
    ids: dict[str, Path] = {}
    for candidate in sorted(folder.glob("*.xml")):
        try:
            case = load(candidate)
        except RtdlError:
            continue  # a broken library file is `validate`'s business, not `show`'s
        ids[case.id] = candidate
        if case.id == ref:
            return case, str(candidate)
    hint = did_you_mean(ref, ids)
    raise CommandError(f"no case file or case ID '{ref}' (looked in {folder})",
                       hint or "give an RTDL file or run `btcbr cases validate cases/`")
