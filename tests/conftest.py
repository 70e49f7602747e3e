"""Shared pytest fixtures (each area adds its own, additively)."""

import gc
import shutil

import py_trees
import pytest

HAVE_DOT = shutil.which("dot") is not None


def pytest_configure(config):
    config.addinivalue_line("markers", "needs_dot: draws SVG/PNG with Graphviz `dot`")


def pytest_collection_modifyitems(config, items):
    """Without Graphviz the picture tests skip and say why (.ci/run installs it, so CI runs
    them)."""
    if HAVE_DOT:
        return
    skip = pytest.mark.skip(reason="Graphviz `dot` is not installed (apt-get install graphviz)")
    for item in items:
        if "needs_dot" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def clean_blackboard():
    """An empty py_trees blackboard before and after the test (its storage is process-global)."""
    py_trees.blackboard.Blackboard.clear()
    yield
    py_trees.blackboard.Blackboard.clear()


@pytest.fixture(autouse=True)
def _case_base_in_tmp(tmp_path_factory, monkeypatch):
    """No test touches the real user data dir: BTCBR_DB points at a fresh file per test."""
    folder = tmp_path_factory.mktemp("db")
    monkeypatch.setenv("BTCBR_DB", str(folder / "cases.db"))
    monkeypatch.setenv("BTCBR_OUTBOX", str(folder / "outbox.db"))


@pytest.fixture(autouse=True)
def _unfrozen():
    """A `btcbr run` in this process freezes what its session loaded (`gc.freeze`): thawed after
    the test, so what one test left behind does not outlive it."""
    yield
    if gc.get_freeze_count():
        gc.unfreeze()


@pytest.fixture
def case_db(tmp_path):
    """A path for a case base of this test's own (created and seeded on first open)."""
    return tmp_path / "cases.db"


@pytest.fixture(scope="session")
def pybullet_robot():
    """One PyBullet house (btcbr/sim/worlds/home.toml) for the whole session: build once, reset
    per use with `pybullet_robot.reset(seed=..., faults=...)`."""
    from btcbr.sim import PyBulletRobot

    robot = PyBulletRobot(seed=0)
    yield robot
    robot.close()


@pytest.fixture(scope="session")
def seeded(tmp_path_factory):
    """One case base seeded from cases/, shared; a test that writes takes a copy (`fresh`)."""
    from btcbr.casebase import CaseBase

    path = tmp_path_factory.mktemp("seeded") / "seeded.db"
    CaseBase.open(path).close()
    return path


@pytest.fixture
def fresh(seeded, tmp_path):
    """A private copy of the seeded case base."""
    import shutil

    path = tmp_path / "cases.db"
    shutil.copy(seeded, path)
    return path


@pytest.fixture(scope="session")
def pg_cluster():
    """One throwaway PostgreSQL server for the session (btcbr/casebase/pgcluster.py). Without
    the server binaries the tests that need it skip, saying how to get them; under CI (the CI
    environment variable set) they fail instead: there they must run."""
    import os

    from btcbr.casebase import pgcluster

    reason = pgcluster.unavailable()
    if reason:
        if os.environ.get("CI"):
            pytest.fail(f"CI: PostgreSQL is required: {reason}")
        pytest.skip(reason)
    with pgcluster.Cluster() as cluster:
        yield cluster


@pytest.fixture
def pg_url(pg_cluster):
    """A fresh, empty PostgreSQL database of this test's own (its URL)."""
    return pg_cluster.create()
