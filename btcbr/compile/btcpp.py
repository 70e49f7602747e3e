"""BehaviorTree.CPP v4 XML of a compiled case, loadable in BT.CPP and Groot2.

Control nodes map to BT.CPP built-ins with the same run semantics:

- the case root → `SequenceWithMemory` (a failed sub-task is ticked again, finished ones are
  not — what the TaskTree's done-guarded root does when ticked after a change);
- a sub-task, an action-level span and a case-level retry span → `Sequence` (BT.CPP v4's
  Sequence resumes its RUNNING child and starts over after a FAILURE, like py_trees' memory
  Sequence; `SequenceWithMemory` would re-tick only the failed child and skip RETRYFROM);
- a retry edge → `RetryUntilSuccessful num_attempts=MAXATTEMPTS+1` (BT.CPP counts attempts,
  RTDL counts re-runs). BT.CPP retries on any failure in the span; the edge's STEP and REASON
  conditions are kept as the node's name only;
- an alternative edge → `Fallback`;
- a step's default recovery → `RetryUntilSuccessful` (the step's attempt limit) over a
  `Fallback` of the step and each policy's steps under `ForceFailure` (after a policy ran, the
  step runs again); which policy fits which cause is kept as the names only.

Each atomic action is its own node ID (`<Navigation name="3.2 Navigation" value="coke"/>`) with
its parameter as the input port `value` (the sub-task's TARGET/SHOBJECT when VALUE is empty), and
`TreeNodesModel` declares every action used, with that port, so Groot2 and BT.CPP's XML checks
accept the file.
"""

from __future__ import annotations

from lxml import etree
from py_trees import behaviour, composites

from btcbr import taxonomy
from btcbr.compile.recovery import DefaultRecovery, RecoveryHandler
from btcbr.compile.structure import Fallback, ProgressSequence, RecoveryRetry

#: The BT.CPP v4 built-in node IDs this exporter may emit.
BUILTINS = frozenset({"Sequence", "SequenceWithMemory", "Fallback", "RetryUntilSuccessful",
                      "ForceFailure"})


def _action(node: behaviour.Behaviour) -> tuple[str, str]:
    step = node.step  # type: ignore[attr-defined]
    value = getattr(node, "value", "") or step.value
    return step.name, str(value)


def _element(node: behaviour.Behaviour, root: behaviour.Behaviour,
             used: dict[str, None]) -> etree._Element:
    if hasattr(node, "step"):
        name, value = _action(node)
        used[name] = None
        return etree.Element(name, name=node.name, value=value)
    if isinstance(node, DefaultRecovery):
        el = etree.Element("RetryUntilSuccessful", name=node.name,
                           num_attempts=str(node.budget.limits.step_attempts + 1))
        fallback = etree.SubElement(el, "Fallback", name=f"{node.name} policies")
        fallback.append(_element(node.step_node, root, used))
        for handler in node.children[1:]:
            forced = etree.SubElement(fallback, "ForceFailure", name=f"then {node.step_node.name}")
            forced.append(_element(handler, root, used))
        return el
    if isinstance(node, RecoveryHandler):
        el = etree.Element("Sequence", name=f"{node.name} ({node.policy.name})")
    elif isinstance(node, RecoveryRetry):
        el = etree.Element("RetryUntilSuccessful", name=node.name,
                           num_attempts=str(node.recovery.max_attempts + 1))
    elif isinstance(node, Fallback):
        el = etree.Element("Fallback", name=node.name)
    elif isinstance(node, ProgressSequence) and node is root:
        el = etree.Element("SequenceWithMemory", name=node.name)
    elif isinstance(node, composites.Sequence):
        el = etree.Element("Sequence", name=node.name)
    else:
        raise TypeError(f"no BT.CPP counterpart for {type(node).__name__} '{node.name}'")
    for child in node.children:
        el.append(_element(child, root, used))
    return el


def to_xml(root: behaviour.Behaviour) -> bytes:
    """The BT.CPP v4 document for the tree under `root` (a `TaskTree`'s `tree.root`)."""
    doc = etree.Element("root", BTCPP_format="4", main_tree_to_execute=root.name)
    doc.append(etree.Comment(" exported by btcbr from RTDL case " + root.name.replace("--", "-")
                             + " "))
    tree = etree.SubElement(doc, "BehaviorTree", ID=root.name)
    used: dict[str, None] = {}
    tree.append(_element(root, root, used))
    model = etree.SubElement(doc, "TreeNodesModel")
    for name in used:
        action = etree.SubElement(model, "Action", ID=name)
        port = etree.SubElement(action, "input_port", name="value", type="std::string",
                                default="")
        try:
            spec = taxonomy.action(name)
            port.text = f"{spec.param.value}: {spec.description}"
        except KeyError:
            port.text = "the RTDL VALUE"
    etree.indent(doc, space="  ")
    return etree.tostring(doc, encoding="UTF-8", xml_declaration=True) + b"\n"
