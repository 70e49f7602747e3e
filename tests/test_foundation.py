"""The package installs as one piece: experta imports, the taxonomy is complete."""

import subprocess
import sys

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
