"""`btcbr actions [--json]`: the atomic-action taxonomy, grouped by category."""

from __future__ import annotations

import argparse
import json

from btcbr import taxonomy


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser("actions", help="list the atomic actions a case may use",
                            description="The atomic-action taxonomy (paper Table 2): category, "
                                        "verification kind, VALUE type, skill, description.")
    parser.add_argument("--json", action="store_true", help="print a JSON list of objects")
    parser.set_defaults(func=actions)


def rows() -> list[dict[str, str]]:
    """Every action as a plain dict, in taxonomy order."""
    return [{"name": a.name, "category": a.category, "verification": a.verification,
             "param": a.param.value, "skill": a.skill, "description": a.description}
            for a in taxonomy.actions().values()]


def actions(args: argparse.Namespace) -> int:
    table = rows()
    if args.json:
        print(json.dumps(table, indent=2))
        return 0
    width = max(len(r["name"]) for r in table)
    print(_row(width, "ACTION", "VERIFICATION", "VALUE", "SKILL", "DESCRIPTION"))
    for category in taxonomy.CATEGORIES:
        group = [r for r in table if r["category"] == category]
        print(f"{category} ({len(group)})")
        for r in group:
            print(_row(width, r["name"], r["verification"], r["param"], r["skill"],
                       r["description"]))
        print()
    print(f"{len(table)} actions; VALUE types are checked by `btcbr cases validate`")
    return 0


def _row(width: int, name: str, verification: str, param: str, skill: str, text: str) -> str:
    """One line of the table, the header included, so the columns stay under their names."""
    return f"  {name:<{width}}  {verification:<13}  {param:<10}  {skill:<12}  {text}"
