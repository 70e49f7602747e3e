"""BehaviorTree.CPP v4 XML of a case that fails, retries and falls back in BT.CPP as in btcbr.

`to_xml(case, resolve)` writes one `<BehaviorTree>` per case: the case itself and every case its
CASEREF sub-tasks refer to, each called as a `<SubTree>`. The control nodes are BT.CPP
built-ins; what btcbr's recovery nodes decide at run time is spelled in BT.CPP v4 scripting:

- every step that can fail writes *which step* into `failed_step` (`_onFailure`): a leaf its id,
  a sub-task, a Fallback (its STEP) and a SubTree over it as the failure leaves them, so a retry
  sees the step of its own level. A SubTree prefixes the id from inside (`'2.' .. failed_step`):
  `2.3` is what btcbr calls the referenced case's sub-task `3` once inlined under `2`;
- every leaf reports *why* through its output port `reason="{failure_reason}"`;
- a retry edge is `RetryUntilSuccessful num_attempts="{retry_…}"` (MAXATTEMPTS re-runs + the
  first run). Its child's `_onFailure` keeps the count only when the failure came through the
  edge's STEP with a matching REASON, and sets it to 0 otherwise, so the retry gives up at once —
  btcbr retries only from the failing step onwards, not on a failure anywhere in its span.
  `_post` re-arms the count for the next time the retry runs; a `Script` at the start of each
  tree arms them first;
- an alternative edge is a `Fallback` whose alternative has `_failureIf` = "the reason does not
  match", so a failure with another reason is not taken over;
- the case root is a `SequenceWithMemory` (a failed sub-task is ticked again, finished ones are
  not); a referenced case's root, sub-tasks and retry spans are `Sequence`s (resume the running
  child, start over after a FAILURE or a halt, like py_trees' memory Sequence — BT.CPP's
  SequenceWithMemory would resume a retried SubTree at its failed sub-task).

Each atomic action is its own node ID with the ports a BT.CPP implementation needs: `value` (the
RTDL VALUE, or the sub-task's TARGET/SHOBJECT when empty), `target` and `object` (the sub-task's),
`reason` (output) and one port per blackboard entry the leaf reads or writes (`grasp_type`,
`manner`, `path`, …), remapped to the entry of the same name. Actions that only check the world
(VerifyGrasp, Check…, DetectObstacle) are `<Condition>`s. `TreeNodesModel` declares every node
and SubTree with its ports, so Groot2 and BT.CPP's XML checks accept the file.

Default recovery (`btcbr/data/recovery.toml`, on unless `defaults=False`): a step that the
compiler wraps in a `DefaultRecovery` becomes

    RetryUntilSuccessful num_attempts="{recover_<step>}"     step_attempts + 1 runs of the step
      Fallback
        the step               _onFailure: saves failure_reason/failure_cause, recover := 0
        ForceFailure …         _skipIf: the saved reason/cause does not match, or its use
                               counter is spent, or a policy before it already succeeded
          Sequence <policy>    _onSuccess: recover := armed (so the retry runs the step again)

A policy's `best_effort` steps are each under a ForceSuccess (a move that cannot be made is
skipped). A policy that fails lets the next one try; when none is left the Fallback fails with
the count at 0 and the retry gives up at once, with the step's own failed_step/failure_reason.
Each leaf says what it blames in its output port `cause="{failure_cause}"` (door, person,
obstacle, unknown, … as `btcbr.compile.recovery.diagnose` does in btcbr), in `subject` the
door, obstacle or person it names, and in `person` the person it deals with; the step's
`_onFailure` keeps both as `subject_<step>` / `person_<step>`. A policy's VALUEs `{target}`,
`{object}` and `{place}` are filled in from the step's sub-task; `{door}` and `{blocker}` are
`{subject_<step>}` and `{person}` is `{person_<step>}`, named only at run time.

What BT.CPP's built-ins cannot say, and the export leaves out: the time budgets and the
per-task attempt budget (`[limits]`), a policy chosen again after it failed while it has
attempts left (a Fallback only moves on; `step_attempts` counts re-runs of the step, not
recoveries started), a failed step of a recovery tried again in place
(`recovery_step_retries`), causes refuted by a later step, learned steps, and default recovery
of a step that one of the case's own edges takes first (btcbr applies the defaults once those
edges have given up; the export keeps only the edge there).

`live_xml(root, uid)` is the same mapping of a running py_trees tree, one element per py_trees
node with its `_uid` (what the Groot2 publisher serves); it has no scripts: there, py_trees runs.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from lxml import etree
from py_trees import behaviour, composites

from btcbr import taxonomy
from btcbr.compile import compile_case
from btcbr.compile.builder import Builder, Registry, Resolve, default_registry
from btcbr.compile.recovery import (
    Cause,
    DefaultRecovery,
    RecoveryHandler,
    bindings,
    expand_defaults,
)
from btcbr.compile.structure import (
    Fallback,
    Leaf,
    ProgressSequence,
    RecoveryRetry,
    SubTaskSequence,
    descends_from,
)
from btcbr.core.errors import CompileError
from btcbr.nodes import blackboard as keys
from btcbr.recovery import NONE, fill
from btcbr.rtdl.model import Case, Recovery

#: The BT.CPP v4 built-in node IDs this exporter may emit.
BUILTINS = frozenset({"Sequence", "SequenceWithMemory", "Fallback", "RetryUntilSuccessful",
                      "Script", "SubTree", "ForceFailure", "ForceSuccess"})

FAILED_STEP = "failed_step"  # which step failed, as seen from the level that looks at it
REASON = "failure_reason"  # why the last leaf failed (its `reason` output port)
CAUSE = "failure_cause"  # what it blames (its `cause` output port)
SUBJECT = "failure_subject"  # the door, obstacle or person it names (its `subject` port)
PERSON = "failure_person"  # the person it deals with (its `person` output port)

#: Skills that only look at the world and change nothing: their actions are BT.CPP Conditions.
CHECKS = frozenset({"verify_grasp", "inspect"})

#: Blackboard entries every leaf shares that are not ports: the failure record (the `reason`
#: port says it) and the robot's object knowledge (its world model, not data between steps).
NOT_PORTS = frozenset({keys.FAILURE, keys.OBJECTS, keys.EVENTS})


def to_xml(case: Case, resolve: Resolve | None = None,
           registry: Registry | None = None, defaults: bool = True) -> bytes:
    """The BT.CPP v4 document of `case` and the cases it refers to, with the default
    recoveries unless `defaults` is False (CompileError/RtdlError for a case that would not
    compile)."""
    registry = registry if registry is not None else default_registry()
    compile_case(case, registry, resolve)  # every problem is raised before anything is written
    cases = _referenced(case, resolve)
    model = _Model()
    repertoire = None if defaults else NONE  # None: the shipped one, as `btcbr run` uses
    writers = [_Writer(c, expand_defaults(Builder(registry, _drop, _never, repertoire).case(c)
                                          .root), cases, model, main=c is case)
               for c in cases.values()]  # all leaves known
    doc = _document(case.id)
    for writer in writers:
        etree.SubElement(doc, "BehaviorTree", ID=writer.case.id).append(writer.tree())
    doc.append(model.element(cases))
    return _bytes(doc)


def live_xml(root: behaviour.Behaviour, uid: Callable[[behaviour.Behaviour], int]) -> bytes:
    """The running py_trees tree under `root` as BT.CPP v4 XML, each element with `_uid`."""
    doc = _document(root.name)
    model = _Model()
    tree = etree.SubElement(doc, "BehaviorTree", ID=root.name, _fullpath="")
    expand_defaults(root)

    def walk(node: behaviour.Behaviour) -> etree._Element:
        tag, attrib = _shape(node, root, model, _Ports.of_live(node))
        el = etree.Element(tag, name=node.name, _uid=str(uid(node)), **attrib)
        for child in node.children:
            el.append(walk(child))
        return el

    tree.append(walk(root))
    doc.append(model.element({}))
    return _bytes(doc)


# ------------------------------------------------------------------ shared mapping

def _shape(node: behaviour.Behaviour, root: behaviour.Behaviour, model: _Model,
           ports: _Ports | None, main: bool = True) -> tuple[str, dict[str, str]]:
    """(BT.CPP tag, port attributes) of one py_trees node."""
    if isinstance(node, Leaf):
        assert ports is not None
        name = node.step.name
        model.leaf(name, ports)
        return name, ports.attrib()
    if isinstance(node, RecoveryRetry):
        return "RetryUntilSuccessful", {"num_attempts": str(node.recovery.max_attempts + 1)}
    if isinstance(node, Fallback | DefaultRecovery):  # a step, then its recoveries
        return "Fallback", {}
    if isinstance(node, ProgressSequence) and node is root and main:
        return "SequenceWithMemory", {}
    if isinstance(node, composites.Sequence):
        return "Sequence", {}
    raise TypeError(f"no BT.CPP counterpart for {type(node).__name__} '{node.name}'")


@dataclass
class _Ports:
    """The ports of one leaf: VALUE, the sub-task's TARGET/SHOBJECT and its blackboard data."""

    value: str
    target: str
    object: str
    inputs: tuple[str, ...] = ()
    outputs: tuple[str, ...] = ()

    @classmethod
    def of(cls, node: Leaf, target: str, obj: str, value: str) -> _Ports:
        client = getattr(node, "bb", None)
        read = {k for k in getattr(client, "read", ()) if _is_port(k)}
        write = {k for k in getattr(client, "write", ()) if _is_port(k)}
        spec = _spec(node.step.name)
        param = spec.param if spec is not None else None
        if not value and param is taxonomy.ParamType.PLACE:
            value = target
        if not value and param is taxonomy.ParamType.OBJECT:
            value = obj
        return cls(value, target, obj, tuple(sorted(_port(k) for k in read)),
                   tuple(sorted(_port(k) for k in write)))

    @classmethod
    def of_live(cls, node: behaviour.Behaviour) -> _Ports | None:
        if not isinstance(node, Leaf):
            return None
        st = node.subtask
        return cls.of(node, st.target, st.object, str(getattr(node, "value", "")))

    def attrib(self) -> dict[str, str]:
        data = {name: "{" + name + "}" for name in (*self.inputs, *self.outputs)}
        return {"value": self.value, "target": self.target, "object": self.object,
                **data, "reason": "{" + REASON + "}", "cause": "{" + CAUSE + "}",
                "subject": "{" + SUBJECT + "}", "person": "{" + PERSON + "}"}


def _is_port(key: str) -> bool:
    return key.startswith(keys.NAMESPACE + "/") and key not in NOT_PORTS and not key.startswith(
        keys.param_key(""))


def _port(key: str) -> str:
    return key.rsplit("/", 1)[1]


class _Model:
    """What `TreeNodesModel` declares: each action used, with the union of its ports."""

    def __init__(self) -> None:
        self.leaves: dict[str, tuple[set[str], set[str]]] = {}
        self.data: dict[str, set[str]] = {}  # case id -> the blackboard ports its leaves use

    def leaf(self, name: str, ports: _Ports, case_id: str = "") -> None:
        inputs, outputs = self.leaves.setdefault(name, (set(), set()))
        inputs.update(ports.inputs)
        outputs.update(ports.outputs)
        self.data.setdefault(case_id, set()).update(ports.inputs, ports.outputs)

    def element(self, cases: dict[str, Case]) -> etree._Element:
        model = etree.Element("TreeNodesModel")
        for name, (inputs, outputs) in self.leaves.items():
            spec = _spec(name)
            kind = "Condition" if spec is not None and spec.skill in CHECKS else "Action"
            el = etree.SubElement(model, kind, ID=name)
            _port_element(el, "input_port", "value",
                          f"{spec.param.value}: {spec.description}" if spec else "the RTDL VALUE")
            _port_element(el, "input_port", "target", "the sub-task's TARGET")
            _port_element(el, "input_port", "object", "the sub-task's SHOBJECT")
            for port in sorted(inputs | outputs):
                direction = ("inout_port" if port in inputs and port in outputs else
                             "input_port" if port in inputs else "output_port")
                _port_element(el, direction, port, "blackboard " + port)
            _port_element(el, "output_port", "reason", "why it failed (written on FAILURE)")
            _port_element(el, "output_port", "cause",
                          "what it blames: door, person, obstacle, unknown… (on FAILURE)")
            _port_element(el, "output_port", "subject",
                          "the door, obstacle or person its failure names, or '' (on FAILURE)")
            _port_element(el, "output_port", "person",
                          "the person it deals with, or '' (on FAILURE)")
        for case_id, case in list(cases.items())[1:]:
            el = etree.SubElement(model, "SubTree", ID=case_id)
            _port_element(el, "input_port", "target", "TARGET for sub-tasks without one")
            _port_element(el, "input_port", "object", "SHOBJECT for sub-tasks without one")
            _port_element(el, "inout_port", FAILED_STEP, "the step that failed inside")
            _port_element(el, "inout_port", REASON, "why it failed")
            for port in sorted(_data_ports(case, cases, self)):
                _port_element(el, "inout_port", port, "blackboard " + port)
        return model


def _spec(name: str) -> taxonomy.ActionSpec | None:
    try:
        return taxonomy.action(name)
    except KeyError:
        return None


def _port_element(parent: etree._Element, direction: str, name: str, text: str) -> None:
    el = etree.SubElement(parent, direction, name=name)
    if direction == "input_port":
        el.set("type", "std::string")
    el.text = text


# ------------------------------------------------------------------ the exact export

class _Writer:
    """Writes one case's tree: the shared mapping plus the scripts of btcbr's recovery."""

    def __init__(self, case: Case, root: ProgressSequence, cases: dict[str, Case],
                 model: _Model, main: bool) -> None:
        self.case, self.root, self.cases, self.model, self.main = case, root, cases, model, main
        self.counters: dict[str, int] = {}  # retry variable -> its armed value
        self.counter_of: dict[int, str] = {}  # id(RecoveryRetry) -> its variable
        self.scripts: dict[int, dict[str, list[str]]] = {}  # id(node) -> attribute -> parts
        self.recover_of: dict[int, str] = {}  # id(exported DefaultRecovery) -> its count
        self.filled: dict[int, tuple[str, str]] = {}  # id(policy leaf) -> (VALUE, SHOBJECT)
        self.named: list[str] = []  # the per-step copies of `subject` and `person`
        self._plan(root)

    def tree(self) -> etree._Element:
        el = self.element(self.root)
        arm = [f"{FAILED_STEP} := ''", f"{REASON} := ''"] if self.main else []
        arm += [f"{var} := ''" for var in self.named]
        arm += [f"{var} := {n}" for var, n in self.counters.items()]
        if arm:
            el.insert(0, etree.Element("Script", name="arm the recovery edges",
                                       code="; ".join(arm)))
        return el

    def _script(self, node: behaviour.Behaviour, attribute: str, code: str) -> None:
        self.scripts.setdefault(id(node), {}).setdefault(attribute, []).append(code)

    def _plan(self, node: behaviour.Behaviour) -> None:
        """Decide every node's scripts (children first, so a leaf names itself before the
        retry around it checks the name)."""
        for child in node.children:
            self._plan(child)
        if isinstance(node, Leaf):
            self.model.leaf(node.step.name, self._leaf_ports(node), self.case.id)
            self._script(node, "_onFailure", f"{FAILED_STEP} := '{_own(node.step.id)}'")
        elif isinstance(node, SubTaskSequence):
            if node.subtask.case_ref:
                self._script(node, "_onFailure",
                             f"{FAILED_STEP} := '{node.subtask.id}.' .. {FAILED_STEP}")
            else:
                self._script(node, "_onFailure", f"{FAILED_STEP} := '{node.subtask.id}'")
        elif isinstance(node, Fallback):
            self._script(node, "_onFailure", f"{FAILED_STEP} := '{node.recovery.step}'")
            if node.recovery.reason:
                self._script(node.children[1], "_failureIf",
                             f"!({_matches(node.recovery.reason)})")
        elif isinstance(node, RecoveryRetry):
            var = self._counter(node.recovery)
            armed = node.recovery.max_attempts + 1
            self.counters[var] = armed
            self.counter_of[id(node)] = var
            self._script(node.decorated, "_onFailure",
                         f"{var} := ({FAILED_STEP} == '{self._seen_as(node.recovery.step)}'"
                         + (f" && ({_matches(node.recovery.reason)})"
                            if node.recovery.reason else "") + f") ? {armed} : 0")
            self._script(node, "_post", f"{var} := {armed}")
        elif isinstance(node, DefaultRecovery) and not _edge_first(node):
            self._plan_defaults(node)

    def _plan_defaults(self, node: DefaultRecovery) -> None:
        """The scripts of one step's default recovery (see the module docstring)."""
        step = node.step_node
        assert isinstance(step, Leaf), node.name
        base = re.sub(r"\W", "_", step.step.id)
        count, reason, cause = f"recover_{base}", f"reason_{base}", f"cause_{base}"
        subject, person = f"subject_{base}", f"person_{base}"
        self.named += [subject, person]
        armed = node.budget.limits.step_attempts + 1
        self.counters[count] = armed
        self.recover_of[id(node)] = count
        self._script(step, "_onFailure",
                     f"{reason} := {REASON}; {cause} := {CAUSE}; {subject} := {SUBJECT}; "
                     f"{person} := {PERSON}; {count} := 0")
        self._script(node, "_onFailure", f"{FAILED_STEP} := '{step.step.id}'; {REASON} := {reason}")
        self._script(node, "_post", f"{count} := {armed}")
        named = {"door": subject, "blocker": subject, "person": person}  # known at run time
        bind = {**bindings(step, Cause("unknown"), {}), **{k: "{" + v + "}" for k, v in
                                                           named.items()}}
        for handler in node.handlers:
            policy = handler.policy
            used = f"used_{base}_{policy.name}"
            self.counters[used] = 0
            match = " || ".join(f"{reason} == '{r}'" for r in sorted(policy.reasons))
            if policy.causes:
                match = f"({match}) && (" + " || ".join(
                    f"{cause} == '{c}'" for c in sorted(policy.causes)) + ")"
            self._script(handler, "_skipIf",
                         f"{count} > 0 || {used} >= {policy.attempts} || !({match})")
            self._script(handler, "_onSuccess", f"{count} := {armed}")
            self._script(handler, "_post", f"{used} += 1")
            self._script(node, "_post", f"{used} := 0")
            obj = fill(policy.object, bind) if policy.object else ""
            for leaf, (_, value) in zip(handler.leaves(), policy.steps, strict=True):
                self.filled[id(leaf)] = (fill(value, bind), obj or leaf.subtask.object)

    def _counter(self, r: Recovery) -> str:
        base = "retry_" + re.sub(r"\W", "_", f"{r.retry_from}_{r.step}")
        var, n = base, 1
        while var in self.counters:
            n += 1
            var = f"{base}_{n}"
        return var

    def _seen_as(self, step: str) -> str:
        """What `failed_step` reads after a failure of `step` reached its level: a CASEREF
        sub-task's failure is its referenced case's last sub-task's (what btcbr inlines)."""
        st = next((s for s in self.case.subtasks if s.id == step), None)
        seen = step
        while st is not None and st.case_ref:
            sub = self.cases[st.case_ref]
            st = sub.subtasks[-1]
            seen = f"{seen}.{st.id}"
        return seen

    def element(self, node: behaviour.Behaviour) -> etree._Element:
        if isinstance(node, DefaultRecovery) and id(node) not in self.recover_of:
            return self.element(node.step_node)  # a case edge takes the failure first
        if isinstance(node, SubTaskSequence) and node.subtask.case_ref:
            el = self._subtree(node)
        elif isinstance(node, DefaultRecovery):
            el = etree.Element("RetryUntilSuccessful", name=node.name,
                               num_attempts="{" + self.recover_of[id(node)] + "}")
            fallback = etree.SubElement(el, "Fallback", name=f"{node.name}: step, then policies")
            fallback.append(self.element(node.step_node))
            for handler in node.handlers:  # a recovery that succeeds: run the step again
                skip = self.scripts[id(handler)].pop("_skipIf")
                forced = etree.SubElement(fallback, "ForceFailure", name="then the step again",
                                          _skipIf="; ".join(skip))
                forced.append(self.element(handler))
        else:
            tag, attrib = _shape(node, self.root, self.model, self._ports(node), self.main)
            if isinstance(node, RecoveryRetry):
                attrib["num_attempts"] = "{" + self.counter_of[id(node)] + "}"
            el = etree.Element(tag, name=_own(node.name), **attrib)
            for child in node.children:  # a best-effort step of a policy that fails is skipped
                parent = etree.SubElement(el, "ForceSuccess", name="best effort") \
                    if isinstance(node, RecoveryHandler) and node.skips(child) else el
                parent.append(self.element(child))
        for attribute, parts in self.scripts.get(id(node), {}).items():
            el.set(attribute, "; ".join(parts))
        return el

    def _ports(self, node: behaviour.Behaviour) -> _Ports | None:
        return self._leaf_ports(node) if isinstance(node, Leaf) else None

    def _leaf_ports(self, node: Leaf) -> _Ports:
        st = node.subtask
        value, obj = self.filled.get(id(node), (node.step.value, st.object))
        return _Ports.of(node, _or_port(st.target, "target", self.main),
                         _or_port(obj, "object", self.main), value)

    def _subtree(self, node: SubTaskSequence) -> etree._Element:
        st = node.subtask
        assert st.case_ref is not None, st.id  # only a sub-task with a CASEREF has a subtree
        sub = self.cases[st.case_ref]
        attrib = {"target": _or_port(st.target, "target", self.main),
                  "object": _or_port(st.object, "object", self.main),
                  FAILED_STEP: "{" + FAILED_STEP + "}", REASON: "{" + REASON + "}"}
        for port in sorted(_data_ports(sub, self.cases, self.model)):
            attrib[port] = "{" + port + "}"
        return etree.Element("SubTree", ID=sub.id, name=node.name, **attrib)


def _own(name: str) -> str:
    """A policy's step `4.5/regrasp.1` as `4.5:regrasp.1`: BT.CPP's paths are split at '/'."""
    return name.replace("/", ":")


def _edge_first(node: DefaultRecovery) -> bool:
    """Whether one of the case's edges (a retry over the step, an alternative to it) would
    take the step's failure before its default recovery (`DefaultRecovery.edge_first`)."""
    child: behaviour.Behaviour = node
    parent = node.parent
    while parent is not None:
        if isinstance(parent, RecoveryRetry) and descends_from(node, parent.trigger):
            return True
        if isinstance(parent, Fallback) and child is parent.children[0]:
            return True
        child, parent = parent, parent.parent
    return False


def _or_port(text: str, port: str, main: bool) -> str:
    """A sub-task's TARGET/SHOBJECT; empty in a referenced case: the SubTree's (btcbr inlines
    the referring sub-task's)."""
    return text if text or main else "{" + port + "}"


def _matches(reason: str) -> str:
    """BT.CPP script: the last failure's reason is one of REASON ("a|b")."""
    return " || ".join(f"{REASON} == '{r}'" for r in reason.split("|"))


def _data_ports(case: Case, cases: dict[str, Case], model: _Model) -> set[str]:
    """The blackboard ports used by the leaves of `case` and the cases it refers to."""
    out = set(model.data.get(case.id, ()))
    for st in case.subtasks:
        if st.case_ref:
            out |= _data_ports(cases[st.case_ref], cases, model)
    return out


def _referenced(case: Case, resolve: Resolve | None) -> dict[str, Case]:
    """`case` first, then every case it refers to (directly or not), each once."""
    out: dict[str, Case] = {}
    todo = [case]
    while todo:
        c = todo.pop(0)
        if c.id in out:
            continue
        out[c.id] = c
        for st in c.subtasks:
            if st.case_ref:
                if resolve is None:
                    raise CompileError(f"sub-task {st.id} refers to case '{st.case_ref}'",
                                       "export with resolve=")
                todo.append(resolve(st.case_ref))
    return out


def _document(main: str) -> etree._Element:
    doc = etree.Element("root", BTCPP_format="4", main_tree_to_execute=main)
    doc.append(etree.Comment(" exported by btcbr from RTDL case " + main.replace("--", "-") + " "))
    return doc


def _bytes(doc: etree._Element) -> bytes:
    etree.indent(doc, space="  ")
    return etree.tostring(doc, encoding="UTF-8", xml_declaration=True) + b"\n"


def _drop(event: object) -> None:
    return None


def _never() -> bool:
    return False
