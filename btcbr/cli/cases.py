"""`btcbr cases ...`: RTDL case files (validate, show) and the case base (import, export, list,
remove, search, teach; show also takes an ID stored in the case base).

One function per sub-command; each returns the exit code. `validate` prints every problem of
every file, one line each, so a whole library is fixed in one pass.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from btcbr.casebase.teach import FORMAT_HELP
from btcbr.core.errors import CommandError, RtdlError
from btcbr.core.names import did_you_mean
from btcbr.paths import CASES_DIR

if TYPE_CHECKING:
    from btcbr.rtdl.model import Case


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
                            description="Print a case as an outline: features, context, "
                                        "sub-tasks, recovery edges. FILE_OR_ID is an RTDL file, "
                                        "or the ID of a case in the case base (--db), else of a "
                                        "shipped case (btcbr/cases/).")
    show.add_argument("case", metavar="FILE_OR_ID", help="an RTDL file or a case ID")
    show.set_defaults(func=cases_show)
    _register_casebase(cases, show)


def _help(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def cases_validate(args: argparse.Namespace) -> int:
    from btcbr.rtdl.multierror import flatten
    from btcbr.rtdl.validate import validate_paths

    try:
        found = validate_paths(args.paths)
    except RtdlError as error:
        for one in flatten(error):
            print(f"btcbr: {one}", file=sys.stderr)
        return error.exit_code
    print(f"ok {len(found)} case{'s' * (len(found) != 1)}")
    return 0


def cases_show(args: argparse.Namespace) -> int:
    from btcbr.rtdl.outline import outline

    case, origin = find_case(args.case)
    print(outline(case, origin=_relative(origin)))
    return 0


def _relative(path: str) -> str:
    """`path` relative to the working folder when it is inside it (shorter to read)."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd()))
    except ValueError:
        return path


def _is_file(path: Path) -> bool:
    """`path.is_file()`, False for a name the file system refuses (too long …)."""
    try:
        return path.is_file()
    except OSError:
        return False


def find_case(ref: str, folder: Path = CASES_DIR, casebase=None) -> tuple[Case, str]:
    """The case a FILE_OR_ID names: an existing file, else a case ID in the case base (when
    one is given: the cases the robot learned), else a case ID in `folder`."""
    from btcbr.rtdl.io import load

    path = Path(ref)
    if _is_file(path) or ref.endswith(".xml"):
        return load(path), str(path)
    if casebase is not None and ref in casebase:
        return casebase.get(ref), casebase.location
    named = folder / f"{ref}.xml"
    if _is_file(named):
        case = load(named)
        if case.id == ref:
            return case, str(named)
    ids: dict[str, object] = dict.fromkeys(casebase.ids() if casebase is not None else ())
    for candidate in sorted(folder.glob("*.xml")):
        try:
            case = load(candidate)
        except RtdlError:
            continue  # a broken library file is `validate`'s business, not `show`'s
        ids[case.id] = candidate
        if case.id == ref:
            return case, str(candidate)
    where = f"{casebase.location} or {folder}" if casebase is not None else str(folder)
    hint = did_you_mean(ref, ids)
    raise CommandError(f"no case file or case ID '{ref}' (looked in {where})",
                       hint or "give an RTDL file or a case ID (`btcbr cases list`)")


def is_file_ref(ref: str) -> bool:
    """Whether FILE_OR_ID names a file (then no case base needs opening)."""
    return _is_file(Path(ref)) or ref.endswith(".xml")


# ---------------------------------------------------------------------- the case base
# import / export / list / remove / search / sync; `show ID` looks in the case base first.
# Every one takes --db PATH_OR_URL (default: $BTCBR_DB, else the user data dir).

def db_location(text: str) -> Path | str:
    """A --db value: a postgresql:// URL as it is, else a file path."""
    from btcbr.casebase.store import is_url

    return text if is_url(text) else Path(text)


def db_option(parser: argparse.ArgumentParser) -> None:
    """`--db PATH_OR_URL`, the same on every command that opens the case base."""
    parser.add_argument("--db", metavar="PATH_OR_URL", type=db_location, default=None,
                        help="the case base: a file, or postgresql://user@host/db for a "
                             "fleet's shared base (default: $BTCBR_DB, else the user data dir)")


def _register_casebase(cases: argparse._SubParsersAction,
                       show: argparse.ArgumentParser) -> None:
    db_option(show)
    show.set_defaults(func=cases_show_stored)

    imp = cases.add_parser("import", help="add RTDL files or folders to the case base",
                           description="Validate every file first, then store them all in one "
                                       "transaction (all or nothing); already stored cases are "
                                       "skipped.")
    imp.add_argument("paths", nargs="+", metavar="PATH", help="an RTDL file or folder")
    db_option(imp)
    imp.set_defaults(func=cases_import)

    exp = cases.add_parser("export", help="write every stored case to a folder as RTDL",
                           description="Write each stored case to DIR/<id>.xml.")
    exp.add_argument("directory", metavar="DIR")
    db_option(exp)
    exp.set_defaults(func=cases_export)

    lst = cases.add_parser("list", help="list the stored cases",
                           description="One line per stored case: id, task, object, source, "
                                       "usage, sub-tasks, created.")
    lst.add_argument("--json", action="store_true", help="print JSON instead of a table")
    db_option(lst)
    lst.set_defaults(func=cases_list)

    rm = cases.add_parser("remove", help="delete a case from the case base",
                          description="Delete case ID from the case base (--db); the shipped "
                                      "files in btcbr/cases/ stay as they are. A case "
                                      "another one refers to (CASEREF) is refused: remove "
                                      "those first.")
    rm.add_argument("case_id", metavar="ID", help="the case to delete (see btcbr cases list)")
    db_option(rm)
    rm.set_defaults(func=cases_remove)

    teach = cases.add_parser(
        "teach", help="store a case demonstrated as text",
        description="Build a validated case (source: taught) from a command and the demonstrated "
                    "steps, and retain it. STEPS is the text, @FILE, or - for stdin.")
    teach.add_argument("command", help='the command it serves, e.g. "patrol the kitchen"')
    teach.add_argument("steps", help=f"the demonstration: {FORMAT_HELP}")
    teach.add_argument("--id", dest="case_id", help="the new case's id (default: from the command)")
    db_option(teach)
    teach.set_defaults(func=cases_teach)

    sync = cases.add_parser(
        "sync", help="copy every case of one case base into another",
        description="Copy the cases of --db (a robot's file, say) into TO (the fleet's "
                    "postgresql:// base, or back): one transaction, all or nothing; cases TO "
                    "already has are skipped.")
    sync.add_argument("to", metavar="TO", type=db_location, help="the case base to copy into")
    db_option(sync)
    sync.set_defaults(func=cases_sync)

    search = cases.add_parser("search", help="rank the stored cases for a command",
                              description="Parse TEXT as a command and print the k nearest "
                                          "cases with their distances (and, with --explain, "
                                          "each feature's term; the terms add up to the "
                                          "distance).")
    search.add_argument("text", metavar="TEXT", help='a command, e.g. "Bring me a coke"')
    search.add_argument("--k", type=int, default=5, help="how many cases (default 5)")
    search.add_argument("--explain", action="store_true", help="show per-feature terms")
    search.add_argument("--json", action="store_true", help="print JSON")
    search.add_argument("--world", type=Path,
                        help="a house file (TOML): its names are words of the command, as in "
                             "`btcbr run --world`")
    db_option(search)
    search.set_defaults(func=cases_search)


def _open(args: argparse.Namespace, readonly: bool = False):
    """The case base --db names; `readonly` for a command that only reads (a read-only file
    in a read-only folder still lists, shows, searches and exports)."""
    from btcbr.casebase import CaseBase

    return CaseBase.open(args.db, readonly=readonly)


def cases_show_stored(args: argparse.Namespace) -> int:
    """A file as it is; an ID from the case base, else from the shipped btcbr/cases/ folder."""
    if is_file_ref(args.case):
        return cases_show(args)
    from btcbr.rtdl.outline import outline

    with _open(args, readonly=True) as cb:
        case, origin = find_case(args.case, casebase=cb)
    print(outline(case, origin=_relative(origin)))
    return 0


def cases_import(args: argparse.Namespace) -> int:
    from btcbr.rtdl.multierror import flatten

    progress, done = _progress_bar()
    try:
        with _open(args) as cb:
            try:
                report = cb.import_paths(args.paths, progress=progress)
            except RtdlError as error:
                done()
                for one in flatten(error):
                    print(f"btcbr: {one}", file=sys.stderr)
                print("btcbr: nothing imported", file=sys.stderr)
                return error.exit_code
    finally:
        done()
    print(f"imported {report.imported}, skipped {report.skipped} "
          f"duplicate{'s' * (report.skipped != 1)}")
    return 0


def _progress_bar():
    """A rich progress bar on a terminal (stderr); nothing when piped."""
    if not sys.stderr.isatty():
        return None, lambda: None
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TaskID, TextColumn

    bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                   transient=True, console=__import__("rich.console").console.Console(
                       stderr=True))
    tasks: dict[str, TaskID] = {}
    bar.start()

    def progress(stage: str, n: int, total: int) -> None:
        if stage not in tasks:
            tasks[stage] = bar.add_task(stage, total=total)
        bar.update(tasks[stage], completed=n, total=total)

    return progress, bar.stop


def cases_export(args: argparse.Namespace) -> int:
    with _open(args, readonly=True) as cb:
        n = cb.export(args.directory)
    print(f"exported {n} case{'s' * (n != 1)} to {args.directory}")
    return 0


def cases_sync(args: argparse.Namespace) -> int:
    from btcbr.casebase import CaseBase

    with _open(args, readonly=True) as source, CaseBase.open(args.to) as target:
        report = source.copy_to(target)
    print(f"copied {report.imported}, skipped {report.skipped} "
          f"duplicate{'s' * (report.skipped != 1)}")
    return 0


def cases_list(args: argparse.Namespace) -> int:
    import json

    with _open(args, readonly=True) as cb:
        rows = cb.info()
    if args.json:
        print(json.dumps([vars(r) for r in rows], indent=2))
        return 0
    table: list[tuple[str, ...]] = [("ID", "TASK", "OBJECT", "SOURCE", "USAGE", "SUBTASKS",
                                     "CREATED")]
    table += [(r.id, r.category, r.object or "-", r.source, str(r.usage), str(r.num_subtasks),
               r.created) for r in rows]
    _print_table(table)
    return 0


def cases_remove(args: argparse.Namespace) -> int:
    with _open(args) as cb:
        cb.remove(args.case_id)
    print(f"removed {args.case_id}")
    return 0


def cases_teach(args: argparse.Namespace) -> int:
    steps = args.steps
    if steps == "-":
        steps = sys.stdin.read()
    elif steps.startswith("@"):
        name = steps[1:]
        if not name:
            raise CommandError("'@' names no file", "give @FILE with the steps, or - for stdin")
        try:
            steps = Path(name).read_text(encoding="utf-8")
        except UnicodeDecodeError:
            raise CommandError("cannot read the demonstration: it is not UTF-8 text",
                               "save the steps as UTF-8", path=name) from None
        except OSError as error:
            raise CommandError(f"cannot read the demonstration ({error.strerror})",
                               "give @FILE with the steps as UTF-8 text", path=name) from None
    with _open(args) as cb:
        before = set(cb.ids())
        case = cb.teach(args.command, steps, case_id=args.case_id)
    if case.id in before:  # retain found the same task already stored: nothing new
        print(f"not stored: the case base already has this task as {case.id} "
              f"(its usage count is now {case.metadata.usage})")
        return 0
    print(f"taught {case.id}: {case.num_subtasks} sub-tasks, {len(case.steps())} atomic actions")
    return 0


def cases_search(args: argparse.Namespace) -> int:
    import json

    from btcbr.casebase import parse
    from btcbr.casebase.command import check_command

    check_command(args.text)
    if args.k < 1:
        raise CommandError(f"--k {args.k} is not a positive number", "give --k 1 or more")
    with _open(args, readonly=True) as cb:
        query = parse(args.text)
        if args.world is not None:  # (a thing named by its house name: compared by its type)
            from btcbr.cognition.request import as_retrieved
            from btcbr.sim.world import load_world

            knowledge = load_world(args.world).knowledge()
            query = as_retrieved(parse(args.text, cb.vocabulary.for_house(knowledge)),
                                 knowledge)
        matches = cb.retrieve(query, k=args.k)
        threshold = cb.schema.max_distance
        names = cb.schema.names
        _, best, _ = cb.choose(query, k=args.k)  # the task verb dominates (features.toml)
        similar = best is not None
    stated = {k: v for k, v in vars(query).items() if v and k != "text"}
    if args.json:
        print(json.dumps({"query": stated, "max_distance": threshold, "similar": similar,
                          "matches": [{"case": m.case.id, "distance": round(m.distance, 6),
                                       "contributions": {f: round(c, 6) for f, c in
                                                         m.contributions.items()}}
                                      for m in matches]}, indent=2))
        return 0
    print("query: " + (", ".join(f"{k} {v if isinstance(v, str) else ' '.join(v)}"
                                 for k, v in stated.items()) or "(nothing understood)"))
    header = ["#", "CASE", "DISTANCE"]
    shown = [n for n in names if any(n in m.contributions for m in matches)]
    if args.explain:
        header += [n.upper() for n in shown]
    table = [tuple(header)]
    for rank, m in enumerate(matches, start=1):
        row = [str(rank), m.case.id, f"{m.distance:.3f}"]
        if args.explain:
            row += [f"{m.contributions[n]:.3f}" if n in m.contributions else "-" for n in shown]
        table.append(tuple(row))
    _print_table(table)
    verdict = (f"similar enough ({best.case.id} is reused)" if similar
               else "not similar enough: a demonstration is needed")
    print(f"best {matches[0].distance:.3f} vs max_distance {threshold:g}: {verdict}"
          if matches else "the case base is empty")
    if args.explain:
        print("each feature's term is w·d²/Σw/distance; the terms add up to the distance")
    return 0


def _print_table(rows: list[tuple[str, ...]]) -> None:
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip())
