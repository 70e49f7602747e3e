"""The package installs as one piece: experta imports, the taxonomy is complete."""

import subprocess
import sys

import pytest

from btcbr import taxonomy

FIG7_ACTIONS = {
    "GetVoiceCommandFromUser", "GetTextCommandFromUser", "FindLocationFromVision",
    "FindLocationFromKB", "PromptToUserVoice", "InvokePathPlanner", "Navigation",
    "CalculateGraspType", "InvokeArmMotionPlanner", "PreshapeGripper", "GraspCylinder",
    "HandOver", "IntrospectCapabilities", "ConsultUserProfile",
}


def test_experta_imports_through_the_shim():
    code = "import btcbr.cognition, experta; print(experta.KnowledgeEngine.__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "KnowledgeEngine"


def test_taxonomy_has_at_least_45_actions_with_category_and_verification():
    actions = taxonomy.actions()
    assert len(actions) >= 45
    for spec in actions.values():
        assert spec.category in taxonomy.CATEGORIES
        assert spec.verification in taxonomy.VERIFICATIONS
        assert spec.description


def test_taxonomy_covers_fig7_and_every_verification_kind():
    actions = taxonomy.actions()
    assert FIG7_ACTIONS <= set(actions)
    assert {a.verification for a in actions.values()} == set(taxonomy.VERIFICATIONS)


def test_param_types_check_values():
    P = taxonomy.ParamType
    assert P.FIELD.check("far") is None
    assert "not one of" in P.FIELD.check("middle")
    assert P.NONE.check("x") == "takes no VALUE"
    assert P.METERS.check("0.5") is None and P.METERS.check("-1")
    assert P.SECONDS.check("abc")
    assert P.PLACE.check("kitchen_table") is None and P.PLACE.check("Kitchen Table")


@pytest.mark.parametrize(("kind", "value", "problem"), [
    ("NONE", "", None), ("NONE", " x ", "takes no VALUE"), ("TEXT", "anything at all", None),
    ("FIELD", "", None), ("FIELD", " near ", None), ("GRASP", "claw", "is not one of"),
    ("MANNER", "politely", None), ("ARM_POSE", "carry", None), ("SOUND", "bell", "not one of"),
    ("CAPABILITY", "arm", None), ("PLACE", "", None), ("OBJECT", "coke_can", None),
    ("OBJECT", "Coke Can", "is not a name"), ("PLACE_PAIR", "kitchen|hall", None),
    ("PLACE_PAIR", "kitchen", "two names"), ("PLACE_PAIR", "", "two names"),
    ("SECONDS", "0", None), ("SECONDS", "-1", "negative (seconds)"),
    ("SECONDS", "", "is not a number (seconds)"), ("METERS", "0", "not a positive distance"),
    ("METERS", ".5", None), ("DEGREES", "-90", None), ("DEGREES", "left", "not a number (degrees)"),
])
def test_every_param_type_checks_its_values(kind, value, problem):
    found = taxonomy.ParamType[kind].check(value)
    assert found is None if problem is None else problem in found
