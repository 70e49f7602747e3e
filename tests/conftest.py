"""Shared pytest fixtures (each area adds its own, additively)."""

import py_trees
import pytest


@pytest.fixture
def clean_blackboard():
    """An empty py_trees blackboard before and after the test (its storage is process-global)."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()
