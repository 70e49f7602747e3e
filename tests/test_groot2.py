"""The Groot2 publisher on loopback: its replies are framed as BehaviorTree.CPP's own publisher
frames them (behaviortreepy's `Groot2Publisher` is the reference), and a third-party client
(`btview`) watches a real PyBullet run whose tree the manager changes while it runs."""

from __future__ import annotations

import random
import struct

import msgpack
import pytest
import zmq
from lxml import etree
from test_compile_btcpp_equivalence import without_leaf_ports
from test_compile_helpers import ScriptedRegistry

from btcbr.casebase import CaseBase
from btcbr.cli import main
from btcbr.cognition import load_profiles
from btcbr.compile import compile_case
from btcbr.compile.btcpp import to_xml
from btcbr.dialogue import Channel
from btcbr.groot2 import Groot2Publisher
from btcbr.manager import Manager
from btcbr.paths import CASES_DIR
from btcbr.recovery import NONE
from btcbr.rtdl import load
from btcbr.trace import Trace

bt = pytest.importorskip("behaviortreepy")
client = pytest.importorskip("btview.client")

pytestmark = pytest.mark.usefixtures("clean_blackboard")

CASE = load(CASES_DIR / "bring-glass-of-coke.xml")


def btcpp_publisher(tree):
    """BT.CPP's own publisher on a free port pair (it binds PORT and PORT+1)."""
    for _ in range(20):
        port = random.randrange(40000, 60000)
        try:
            return bt.Groot2Publisher(tree, port), port
        except Exception:  # noqa: BLE001 - taken: try another
            continue
    raise RuntimeError("no free port pair")


def ask(port: int, kind: str, *payload: bytes, request_id: int = 0x01020304) -> list[bytes]:
    """One raw request, as Groot2 sends it."""
    context = zmq.Context.instance()
    socket = context.socket(zmq.REQ)
    socket.setsockopt(zmq.LINGER, 0)
    socket.setsockopt(zmq.RCVTIMEO, 3000)
    socket.connect(f"tcp://127.0.0.1:{port}")
    try:
        socket.send_multipart([struct.pack("<BBI", 2, ord(kind), request_id), *payload])
        return socket.recv_multipart()
    finally:
        socket.close()


def nodes(xml: bytes) -> list[etree._Element]:
    doc = etree.fromstring(xml)
    main_tree = next(t for t in doc.findall("BehaviorTree")
                     if t.get("ID") == doc.get("main_tree_to_execute", t.get("ID")))
    return [el for el in main_tree.iter() if isinstance(el.tag, str) and el is not main_tree]


def statuses(buffer: bytes) -> dict[int, int]:
    return {uid: status for uid, status in struct.iter_unpack("<HB", buffer)}


def test_replies_are_framed_as_btcpp_own_publisher_frames_them():
    factory = bt.BehaviorTreeFactory()
    xml = to_xml(CASE, defaults=False)  # as the live tree compiled below
    for el in etree.fromstring(xml).find("TreeNodesModel"):
        register = (factory.register_simple_condition if el.tag == "Condition"
                    else factory.register_simple_action)
        register(el.get("ID"), lambda node: bt.NodeStatus.SUCCESS)
    text, _ = without_leaf_ports(xml)
    reference_tree = factory.create_tree_from_text(text)
    reference_tree.tick_while_running(0)
    reference, reference_port = btcpp_publisher(reference_tree)
    task = compile_case(CASE, ScriptedRegistry(), recovery=NONE)  # as the static export
    task.setup()
    task.tick()
    with Groot2Publisher(0) as ours:
        ours.show(task)
        replies = {name: {kind: ask(port, kind, *payload) for kind, payload in (
            ("T", ()), ("S", ()), ("B", (CASE.id.encode(),)), ("D", ()), ("Z", ()))}
            for name, port in (("btcpp", reference_port), ("btcbr", ours.port))}
    del reference
    for kind in "TSBD":
        theirs, mine = replies["btcpp"][kind], replies["btcbr"][kind]
        assert len(theirs) == len(mine) == 2
        assert len(theirs[0]) == len(mine[0]) == 22  # request header echoed + tree UUID
        assert theirs[0][:6] == mine[0][:6] == struct.pack("<BBI", 2, ord(kind), 0x01020304)
    assert replies["btcpp"]["Z"][0] == replies["btcbr"]["Z"][0] == b"error"
    assert replies["btcpp"]["D"][1] == replies["btcbr"]["D"][1] == b"[]"
    # the same tree, node for node (BT.CPP's has the Script that arms the recovery counters)
    theirs = [(el.tag, el.get("name")) for el in nodes(replies["btcpp"]["T"][1])
              if el.tag != "Script"]
    mine_nodes = nodes(replies["btcbr"]["T"][1])
    assert [(el.tag, el.get("name")) for el in mine_nodes] == theirs
    assert len(mine_nodes) > 20  # no node limit here
    for name in ("btcpp", "btcbr"):
        uids = [int(el.get("_uid")) for el in nodes(replies[name]["T"][1])]
        assert sorted(statuses(replies[name]["S"][1])) == sorted(uids)
        dump = msgpack.unpackb(replies[name]["B"][1])
        assert list(dump) == [CASE.id] and isinstance(dump[CASE.id], dict)
    mine_status = statuses(replies["btcbr"]["S"][1])
    by_name = {el.get("name"): int(el.get("_uid")) for el in mine_nodes}
    assert mine_status[by_name["1.1 GetVoiceCommandFromUser"]] == 2  # SUCCESS
    assert set(mine_status.values()) <= {0, 1, 2, 3}


@pytest.fixture
def manager(pybullet_robot, fresh):
    pybullet_robot.reset(seed=1)
    with CaseBase.open(fresh) as casebase:
        yield Manager(casebase, pybullet_robot, load_profiles())


def test_btview_watches_a_run_whose_tree_the_manager_changes(manager):
    """Fig. 7: the manager inserts the question sub-task while the run goes on; the client sees
    a new tree (new UUID) with it, and the statuses of every node until the task is done."""
    seen: dict[str, list[str]] = {}
    with Groot2Publisher(0) as publisher:
        watcher = client.Groot2Client(port=publisher.port, timeout_ms=3000)
        run = manager.start("Bring me a coke", user="young-adult",
                            dialogue=Channel(["A can of coke is also OK"]), trace=Trace())
        more = True
        while more:
            more = run.step()
            publisher.after_step(run)
            poll = watcher.poll()
            if watcher.tree_uuid not in seen:
                tree = watcher.fetch_tree()
                seen[watcher.tree_uuid] = [n.name for n in tree.walk()]
                assert sorted(n.uid for n in tree.walk()) == sorted(poll.statuses)
        final = watcher.poll()
        tree = watcher.fetch_tree()
        blackboard = watcher.fetch_blackboard([run.task.case.id])
        watcher.close()
    assert run.outcome.status == "SUCCESS", run.outcome.reason
    assert manager.robot.held is None  # handed over: the user has the can
    first, *later = seen.values()
    assert later, "the tree never changed shape"
    assert "q1 Ask_user" not in first and "q1 Ask_user" in later[-1]
    root = next(iter(tree.walk()))
    assert final.statuses[root.uid].status.name == "SUCCESS"
    assert len(final.statuses) == len(list(tree.walk())) > 20
    assert blackboard[run.task.case.id]["grasp_type"] == "cylinder"


def test_groot2_option_errors_are_one_line(capsys):
    assert main(["run", "Bring me a coke", "--groot2", "nope"]) == 2
    err = capsys.readouterr().err
    assert "--groot2 'nope' is not a port" in err and err.count("\n") == 1
    with Groot2Publisher(0) as taken:
        assert main(["run", "Bring me a coke", "--groot2", str(taken.port)]) == 2
        err = capsys.readouterr().err
        assert "cannot serve Groot2" in err and err.count("\n") == 1


def test_the_dashboard_session_tells_its_observers_after_every_tick(manager):
    from btcbr.tui.session import Session

    seen = []
    session = Session(manager, "young-adult", lambda record: None, observers=(seen.append,))
    run = session.submit("Bring me a coke")
    session.advance(5, hold=False)
    session.close()
    assert seen == [run] * 5
