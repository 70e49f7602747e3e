"""Shared inputs for the cognition tests: the Fig. 2 case, the house's knowledge, results.

Built in Python (not loaded from XML) so these tests depend only on the RTDL model; one test
checks the XML exemplar says the same once the RTDL loader is there.
"""

from __future__ import annotations

from dataclasses import replace

from fakes.robot import FakeRobot

from btcbr.casebase.query import Query
from btcbr.cognition import Facts, load_profiles
from btcbr.core.results import ActionResult
from btcbr.core.robot import Capabilities
from btcbr.rtdl.model import AtomicAction, Case, Context, Recovery, SubTask


def fig2_case() -> Case:
    """cases/bring-glass-of-coke.xml as objects."""
    A = AtomicAction
    return Case(
        id="bring-glass-of-coke", category="bring", object="coke", object_state="liquid",
        container="glass",
        context=Context(location="kitchen", user="user", time="18:00",
                        constraints=(("carry", "upright"),)),
        subtasks=(
            SubTask("1", "Get_command", target="user", actions=(
                A("1.1", "GetVoiceCommandFromUser"),)),
            SubTask("2", "Find_object", target="kitchen", object="coke", actions=(
                A("2.1", "FindLocationFromKB"), A("2.2", "FindLocationFromVision", "far"))),
            SubTask("3", "Move_to_location", target="coke", object="coke", actions=(
                A("3.1", "InvokePathPlanner"), A("3.2", "Navigation"),
                A("3.3", "FindLocationFromVision", "near")),
                recoveries=(Recovery("3.3", retry_from="3.1", max_attempts=3),)),
            SubTask("4", "Grasp_object", target="coke", object="coke", actions=(
                A("4.1", "CalculateGraspType"), A("4.2", "IntrospectCapabilities", "grippers"),
                A("4.3", "InvokeArmMotionPlanner"), A("4.4", "PreshapeGripper"),
                A("4.5", "GraspCylinder")),
                recoveries=(Recovery("4.4", retry_from="4.3", max_attempts=3),)),
            SubTask("5", "Move_to_location", target="user", object="coke", actions=(
                A("5.1", "InvokePathPlanner"), A("5.2", "Navigation")),
                recoveries=(Recovery("5.2", retry_from="5.1", max_attempts=3),)),
            SubTask("6", "Handover_object", target="user", object="coke", actions=(
                A("6.1", "ConsultUserProfile", "user"), A("6.2", "HandOver"))),
        ))


KNOWLEDGE = FakeRobot().knowledge()  # the house of the brief, as the robot's knowledge base


def facts(user: str = "young-adult", command: str = "Bring me a coke", **changes) -> Facts:
    profile = load_profiles().user(user)
    query = Query(command, category="bring", object="coke")
    base = Facts(profile=profile, capabilities=Capabilities(), knowledge=KNOWLEDGE, query=query)
    return replace(base, **changes)


def result(case: Case, step_id: str, status: str = "SUCCESS", reason: str = "",
           **data) -> ActionResult:
    st, a = next((s, a) for s, a in case.steps() if a.id == step_id)
    return ActionResult(step_id, a.name, a.value, st.id, st.name, status, reason, "", data)


SEEN_CAN = {"found": "coke_can", "kind": "object", "field": "far", "type": "coke",
            "container": "can", "state": "liquid", "pose": (1.0, 2.0, 0.8),
            "visible": ["coke_can", "kitchen_table"]}
