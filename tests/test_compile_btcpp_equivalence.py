"""The BT.CPP export runs as btcbr runs: every shipped case, loaded in real BehaviorTree.CPP 4
(behaviortreepy), with chosen steps failing with chosen reasons, executes the same steps with
the same parameters in the same order and ends with the same status as btcbr's own tree.

behaviortreepy registers Python leaves without ports, so the harness takes the leaves' port
attributes off before BT.CPP loads the file and plays the ports itself against the node's own
blackboard (`value="{target}"` reads the SubTree's `target`, `reason="{failure_reason}"` writes
the entry a real `setOutput("reason")` would). Everything else — SubTree remapping, the
pre/post-condition scripts, Script nodes, the built-in controls — is BT.CPP's.
"""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from lxml import etree
from py_trees.common import Status
from test_compile_helpers import ScriptedRegistry, run

from btcbr import taxonomy
from btcbr.compile import compile_case
from btcbr.compile.btcpp import CHECKS, to_xml
from btcbr.paths import CASES_DIR
from btcbr.recovery import NONE, default
from btcbr.rtdl import load
from btcbr.rtdl.model import Recovery

bt = pytest.importorskip("behaviortreepy")

pytestmark = pytest.mark.usefixtures("clean_blackboard")

LIBRARY = {c.id: c for c in (load(p) for p in sorted(CASES_DIR.glob("*.xml")))}
ALWAYS = 12  # "always fails": more failures than any shipped retry allows
MIXED = 15  # seeded scripts per case where several steps fail with mixed reasons


class BtcppRun:
    """One BT.CPP factory with every taxonomy action as a scripted leaf."""

    def __init__(self) -> None:
        self.factory = bt.BehaviorTreeFactory()
        self.ports: dict[str, dict[str, str]] = {}  # leaf full path -> its port attributes
        self.failures: dict[str, list[str]] = {}
        self.started: list[tuple[str, str]] = []
        for name, spec in taxonomy.actions().items():
            if spec.skill in CHECKS:
                self.factory.register_simple_condition(name, self.tick)
            else:
                self.factory.register_simple_action(name, self.tick)

    def tick(self, node) -> object:
        bb = node.config().blackboard
        ports = self.ports[node.full_path()]

        def port(name: str) -> str:
            text = ports[name]
            return bb.get_string(text[1:-1]) if text.startswith("{") else text

        step = ".".join(part.split(" ", 1)[0] for part in node.full_path().split("/"))
        self.started.append((step, port("value")))
        script = self.failures.get(step, [])
        if script:
            reason, _, named = script.pop(0).partition(":")  # "reason[:cause[:subject]]"
            cause, _, subject = named.partition(":")
            bb.set_string(ports["reason"][1:-1], reason)
            bb.set_string(ports["cause"][1:-1], cause or "unknown")
            bb.set_string(ports["subject"][1:-1], subject)
            bb.set_string(ports["person"][1:-1], "")
            return bt.NodeStatus.FAILURE
        return bt.NodeStatus.SUCCESS

    def run(self, xml: bytes, failures: dict[str, list[str]]) -> tuple[list, str]:
        self.failures = {k: list(v) for k, v in failures.items()}
        self.started = []
        text, self.ports = without_leaf_ports(xml)
        tree = self.factory.create_tree_from_text(text)
        status = tree.tick_while_running(0)
        return self.started, status.name


def without_leaf_ports(xml: bytes) -> tuple[str, dict[str, dict[str, str]]]:
    """The document with its leaves' ports taken off, and those ports by leaf full path."""
    doc = etree.fromstring(xml)
    leaves = {el.get("ID") for el in doc.find("TreeNodesModel")
              if el.tag in ("Action", "Condition")}
    trees = {t.get("ID"): t for t in doc.findall("BehaviorTree")}
    ports: dict[str, dict[str, str]] = {}

    def strip(el: etree._Element, path: str) -> None:
        for child in el:
            if not isinstance(child.tag, str):
                continue
            if child.tag in leaves:
                own = {k: v for k, v in child.attrib.items() if k != "name" and k[0] != "_"}
                ports[path + child.get("name")] = own
                for k in own:
                    del child.attrib[k]
            elif child.tag == "SubTree":
                strip(trees[child.get("ID")], path + child.get("name") + "/")
            strip(child, path)

    strip(trees[doc.get("main_tree_to_execute")], "")
    return etree.tostring(doc).decode(), ports


@pytest.fixture(scope="module")
def btcpp():
    return BtcppRun()


def in_btcbr(case, failures: dict[str, list[str]], library=LIBRARY) -> tuple[list, str]:
    reg = ScriptedRegistry(failures={k: list(v) for k, v in failures.items()})
    task = compile_case(case, reg, resolve=library.__getitem__, recovery=NONE)  # as exported
    run(task, limit=2000)
    assert task.status in (Status.SUCCESS, Status.FAILURE)
    return reg.started, task.status.name


def _edges(case):
    """Every recovery edge of the (inlined) case with the sub-task it belongs to."""
    def walk(st):
        for r in st.recoveries:
            yield r
            if r.alternative is not None:
                yield from walk(r.alternative)
    yield from case.recoveries
    for st in case.subtasks:
        yield from walk(st)


def scenarios(case_id: str) -> list[dict[str, list[str]]]:
    """Nothing fails; each step fails once, or always; a step under a REASON edge fails with
    each of its reasons and with another one; a few steps fail with mixed reasons (seeded)."""
    task = compile_case(LIBRARY[case_id], ScriptedRegistry(), resolve=LIBRARY.__getitem__,
                        recovery=NONE)
    steps = [n.step.id for n in task.tree.root.iterate() if hasattr(n, "step")]
    out: list[dict[str, list[str]]] = [{}]
    for s in steps:
        out += [{s: ["blocked"]}, {s: ["blocked"] * ALWAYS}]
    for r in _edges(task.case):
        if not r.reason:
            continue
        leaves = [s for s in steps if s == r.step or s.startswith(r.step + ".")]
        for s in leaves[-1:]:
            out += [{s: [reason] * ALWAYS} for reason in r.reason.split("|")]
            out += [{s: ["other_reason"] * ALWAYS}]
    reasons = sorted({x for r in _edges(task.case) if r.reason for x in r.reason.split("|")}
                     | {"blocked"})
    rng = random.Random(case_id)
    for _ in range(MIXED):
        out.append({s: [rng.choice(reasons) for _ in range(rng.randint(1, 6))]
                    for s in rng.sample(steps, rng.randint(1, min(4, len(steps))))})
    return out


@pytest.mark.parametrize("case_id", sorted(LIBRARY))
def test_btcpp_fails_retries_and_falls_back_as_btcbr_does(btcpp, case_id):
    xml = to_xml(LIBRARY[case_id], LIBRARY.__getitem__, defaults=False)
    for failures in scenarios(case_id):
        assert btcpp.run(xml, failures) == in_btcbr(LIBRARY[case_id], failures), failures


def test_the_nested_retry_over_a_referenced_case_counts_as_btcbr(btcpp):
    """bring-book retries its CASEREF sub-task 2 (fetch-book) when the sub-case's last
    sub-task fails; a failure deeper in the sub-case has its own retry and no more."""
    xml = to_xml(LIBRARY["bring-book"], LIBRARY.__getitem__, defaults=False)
    inner = {"2.2.3": ["not_visible"] * ALWAYS}  # fetch-book's 2.3, retried 3 times there
    started, status = btcpp.run(xml, inner)
    assert (started, status) == in_btcbr(LIBRARY["bring-book"], inner)
    assert status == "FAILURE" and [s for s, _ in started].count("2.2.3") == 4
    last = {"2.3.5": ["slipped"] * ALWAYS}  # fetch-book's last sub-task: bring-book's edge
    started, status = btcpp.run(xml, last)
    assert (started, status) == in_btcbr(LIBRARY["bring-book"], last)
    assert [s for s, _ in started].count("2.3.5") == 3  # MAXATTEMPTS 2: three runs


def test_a_referenced_case_recovers_on_its_own_before_the_referring_retry(btcpp):
    """fetch-book retrying all of itself on `slipped` and bring-book retrying the whole
    sub-case on `blocked`: same span, the sub-case's edge inside (as in its SubTree)."""
    fetch = LIBRARY["fetch-book"]
    library = {**LIBRARY, "fetch-book": replace(fetch, recoveries=(
        Recovery("3", retry_from="1", max_attempts=1, reason="slipped"),))}
    book = replace(LIBRARY["bring-book"], recoveries=(
        Recovery("2", retry_from="2", max_attempts=1, reason="blocked"),))
    xml = to_xml(book, library.__getitem__, defaults=False)
    for script in (["blocked", "slipped", "blocked"], ["slipped", "blocked", "slipped"],
                   ["slipped", "slipped", "blocked", "blocked"]):
        failures = {"2.3.5": script}
        assert btcpp.run(xml, failures) == in_btcbr(book, failures, library), script


def test_a_reason_the_edge_does_not_name_is_not_recovered(btcpp):
    """A retry edge with REASON retries only that reason; a Fallback falls back only on it."""
    case = LIBRARY["bring-glass-of-coke"]
    step = next(st for st in case.subtasks if any(r.retry_from for r in st.recoveries))
    edge = next(r for r in step.recoveries if r.retry_from)
    picky = replace(case, id="picky", subtasks=tuple(
        replace(st, recoveries=(replace(edge, reason="no_path"),)) if st is step else st
        for st in case.subtasks))
    xml = to_xml(picky, defaults=False)
    for reason, runs in (("no_path", edge.max_attempts + 1), ("not_visible", 1)):
        failures = {edge.step: [reason] * ALWAYS}
        started, status = btcpp.run(xml, failures)
        assert (started, status) == in_btcbr(picky, failures)
        assert [s for s, _ in started].count(edge.step) == runs


def test_only_a_failure_of_the_edge_step_retries_its_span(btcpp):
    """RETRYFROM 3.1 STEP 3.3: a failing 3.2 (inside the span, before STEP) is not retried."""
    case = LIBRARY["bring-glass-of-coke"]
    st = next(st for st in case.subtasks for r in st.recoveries
              if r.retry_from and r.retry_from != r.step
              and [a.id for a in st.actions].index(r.step)
              - [a.id for a in st.actions].index(r.retry_from) >= 2)
    edge: Recovery = next(r for r in st.recoveries if r.retry_from)
    ids = [a.id for a in st.actions]
    middle = ids[ids.index(edge.retry_from) + 1]
    failures = {middle: ["blocked"] * ALWAYS}
    started, status = btcpp.run(to_xml(case, defaults=False), failures)
    assert (started, status) == in_btcbr(case, failures)
    assert [s for s, _ in started].count(middle) == 1 and status == "FAILURE"


def test_default_recovery_runs_in_btcpp_as_in_btcbr(btcpp):
    """With the shipped default recoveries (and no case edges over the steps): a recovered
    step goes on, a policy whose attempts run out fails, a cause no policy handles fails at
    once — in BT.CPP as in btcbr."""
    coke = LIBRARY["bring-glass-of-coke"]
    case = replace(coke, recoveries=(), subtasks=tuple(
        replace(st, recoveries=()) for st in coke.subtasks))
    grasp = next(a.id for st in case.subtasks for a in st.actions if a.name.startswith("Grasp"))
    drive = next(a.id for st in case.subtasks for a in st.actions if a.name == "Navigation")
    plan = next(a.id for st in case.subtasks for a in st.actions
                if a.name == "InvokePathPlanner")
    xml = to_xml(case)
    runs = {"recovered": ({grasp: ["slipped"]}, "SUCCESS", 2),
            "attempts spent": ({grasp: ["slipped"] * ALWAYS}, "FAILURE", 8),  # regrasp 4 + 3
            "no policy": ({grasp: ["blocked"] * ALWAYS}, "FAILURE", 1),
            "cause filter": ({drive: ["path_blocked"] * ALWAYS}, "FAILURE", 8),  # replan x7
            "the obstacle named": ({plan: ["no_path:obstacle:box"]}, "SUCCESS", 2)}
    for name, (failures, status, step_runs) in runs.items():
        started, got = btcpp.run(xml, failures)
        started = [(s.replace(":", "/"), v) for s, v in started]
        reg = ScriptedRegistry(failures={k: list(v) for k, v in failures.items()})
        task = compile_case(case, reg, resolve=LIBRARY.__getitem__, recovery=default())
        run(task, limit=4000)
        assert (started, got) == (reg.started, task.status.name), name
        step = next(iter(failures))
        assert got == status and [s for s, _ in started].count(step) == step_runs, name
        if name == "the obstacle named":  # move_blocker goes to the box the planner named
            assert (f"{plan}/move_blocker.1", "box") in started


@pytest.mark.parametrize("case_id", sorted(LIBRARY))
def test_every_export_with_defaults_loads_and_runs_in_btcpp(btcpp, case_id):
    """Each shipped case with its default recoveries is a tree BT.CPP accepts and runs."""
    xml = to_xml(LIBRARY[case_id], LIBRARY.__getitem__)
    assert btcpp.run(xml, {})[1] == "SUCCESS"
