"""`btcbr dot`, `btcbr export`, `btcbr tree`: the behaviour tree a case compiles to.

    btcbr dot bring-glass-of-coke -o coke.svg      # the tree as a picture (.dot, .svg, .png)
    btcbr dot bring-glass-of-coke --view flow -o coke.png   # the paper's Fig. 2 flow chart
    btcbr export btcbr/cases/push-box.xml --format btcpp -o push-box.xml   # BehaviorTree.CPP v4
    btcbr export push-box --no-defaults            # without the default recoveries
    btcbr tree bring-book                          # unicode outline

CASE_OR_FILE is an RTDL file or a case ID in the case library (`btcbr/cases/`); CASEREF sub-cases
are looked up the same way. Without -o the text goes to stdout.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from btcbr.cli.cases import db_option
from btcbr.core.errors import CommandError
from btcbr.rtdl.model import Case

if TYPE_CHECKING:
    from btcbr.compile import TaskTree


def register(sub: argparse._SubParsersAction) -> None:
    dot = sub.add_parser("dot", help="draw the compiled tree (Graphviz dot, SVG, PNG)",
                         description="Draw the behaviour tree a case compiles to (--view tree), "
                                     "or the paper's Fig. 2 flow chart (--view flow: sub-tasks "
                                     "left to right, their actions inside); recovery edges are "
                                     "dashed arrows. The -o suffix picks the format.")
    dot.add_argument("case", metavar="CASE_OR_FILE", help="an RTDL file or a case ID")
    db_option(dot)
    dot.add_argument("-o", "--output", metavar="OUT", type=Path, default=None,
                     help="out.dot, out.svg or out.png (default: dot text on stdout)")
    dot.add_argument("--view", choices=("tree", "flow"), default="tree",
                     help="tree: the behaviour tree (default); flow: the paper's Fig. 2 flow "
                          "chart, sub-tasks left to right, actions inside")
    dot.add_argument("--defaults", action="store_true",
                     help="also draw the default recoveries the compiler adds to each step "
                          "(btcbr/data/recovery.toml; left out unless asked: they crowd the "
                          "picture)")
    dot.set_defaults(func=cmd_dot)

    export = sub.add_parser("export", help="export the compiled tree (BehaviorTree.CPP XML)",
                            description="Write the compiled tree as a BehaviorTree.CPP v4 XML "
                                        "file (loads in BT.CPP and Groot2).")
    export.add_argument("case", metavar="CASE_OR_FILE", help="an RTDL file or a case ID")
    db_option(export)
    export.add_argument("--format", choices=("btcpp",), default="btcpp",
                        help="the output format (btcpp: BehaviorTree.CPP v4 XML)")
    export.add_argument("--defaults", action=argparse.BooleanOptionalAction, default=True,
                        help="include the default recoveries the compiler adds to each step "
                             "(btcbr/data/recovery.toml), so the file behaves as `btcbr run` "
                             "does (default: on; --no-defaults: the case's own edges only)")
    export.add_argument("-o", "--output", metavar="OUT", type=Path, default=None,
                        help="the file to write (default: stdout)")
    export.set_defaults(func=cmd_export)

    tree = sub.add_parser("tree", help="print the compiled tree as a unicode outline",
                          description="Print the behaviour tree a case compiles to, one node a "
                                      "line, with status marks and recovery edges.")
    tree.add_argument("case", metavar="CASE_OR_FILE", help="an RTDL file or a case ID")
    db_option(tree)
    tree.set_defaults(func=cmd_tree)


def compiled(args: argparse.Namespace) -> TaskTree:
    """The tree CASE_OR_FILE compiles to. IDs (and a file's CASEREFs, given --db) are looked up
    in the case base first, where the cases the robot learned are, then in btcbr/cases/."""
    from btcbr.compile import compile_case

    return with_case(args, compile_case)


def with_case(args: argparse.Namespace, build: Callable[..., Any]) -> Any:
    """`build(case, resolve=)` for CASE_OR_FILE, while the case base that resolves is open."""
    from btcbr.casebase import CaseBase
    from btcbr.cli.cases import find_case, is_file_ref

    def make(casebase) -> Any:
        def resolve(case_id: str) -> Case:
            try:
                return find_case(case_id, casebase=casebase)[0]
            except CommandError:
                raise KeyError(case_id) from None

        return build(find_case(args.case, casebase=casebase)[0], resolve=resolve)

    if is_file_ref(args.case) and args.db is None:
        return make(None)
    with CaseBase.open(args.db, readonly=True) as casebase:  # pictures and exports only read
        return make(casebase)


def _emit(text: str | bytes, out: Path | None) -> None:
    if out is None:
        if isinstance(text, bytes):
            sys.stdout.buffer.write(text)
            sys.stdout.flush()
        else:
            print(text)
        return
    try:
        if isinstance(text, bytes):
            out.write_bytes(text)
        else:
            out.write_text(text + "\n", encoding="utf-8")
    except OSError as error:
        raise CommandError(f"cannot write the file ({error.strerror})",
                           "check the folder exists and is writable", path=str(out)) from None
    print(f"wrote {out}")


def cmd_dot(args: argparse.Namespace) -> int:
    from btcbr.compile import dot

    task = compiled(args)
    if args.output is None:
        print(dot.graph_for(task.tree.root, args.view, args.defaults).to_string(), end="")
        return 0
    try:
        written = dot.write(task.tree.root, args.output, args.view, args.defaults)
    except OSError as error:
        raise CommandError(f"cannot write the file ({error.strerror})",
                           "check the folder exists and is writable",
                           path=str(args.output)) from None
    print("wrote " + ", ".join(str(p) for p in written))
    return 0


def cmd_export(args: argparse.Namespace) -> int:
    from btcbr.compile import btcpp

    _emit(with_case(args, partial(btcpp.to_xml, defaults=args.defaults)), args.output)
    return 0


def cmd_tree(args: argparse.Namespace) -> int:
    from btcbr.compile.outline import outline

    _emit(outline(compiled(args).tree.root), None)
    return 0
