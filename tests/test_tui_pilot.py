"""The dashboard end to end: pilots type commands, answer in the dialogue panel, teach by
demonstration, replay a trace and press every footer key, against the real PyBullet house and
the real manager; snapshot tests of the main screen before, during and after a run.

One PyBullet robot serves the whole module (reset to seed 1 before each test); every test has
its own fresh case base (conftest points BTCBR_DB at a new file). The app's clock is frozen, so
at pace "max" a timer firing runs until the robot asks or the task ends, and the status bar
shows no wall-clock figures: screens are the same on every machine.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.dialogue import Channel
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.trace import Trace
from btcbr.tui.app import PANELS, DashboardApp
from btcbr.tui.replay import Replay

SIZE = (120, 40)
COMMAND = "Bring me a coke"
ANSWER = "A can of coke is also OK"
SEED = 1


def frozen() -> float:
    return 0.0


@pytest.fixture(scope="module")
def robot():
    robot = PyBulletRobot(seed=SEED)
    yield robot
    robot.close()


@pytest.fixture
def manager(robot, case_db, clean_blackboard):
    robot.reset(SEED)
    casebase = CaseBase.open(case_db)
    yield Manager(casebase, robot, load_profiles(None))
    casebase.close()


def robot_start(manager: Manager) -> tuple[float, float]:
    return tuple(round(v, 1) for v in manager.robot.world.start[:2])


def make_app(manager: Manager, user: str = "young-adult", **options) -> DashboardApp:
    options.setdefault("clock", frozen)
    app = DashboardApp(manager, user, **options)
    app.pace.set_max()
    return app


async def wait_until(pilot, condition, polls: int = 400) -> None:
    """Let the app's timer run until `condition()` (a poll bound, not a time limit)."""
    for _ in range(polls):
        if condition():
            return
        await pilot.pause(0.02)
    raise AssertionError("the dashboard never got there")


async def type_into(pilot, selector: str, text: str) -> None:
    """Click the input and type `text` key by key, then Enter (what a user does)."""
    await pilot.click(selector)
    await pilot.press(*text)
    await pilot.press("enter")


async def paste_into(pilot, selector: str, text: str) -> None:
    """Click the input, paste `text` at once, then Enter (faster than typing it)."""
    await pilot.click(selector)
    pilot.app.query_one(selector).value = text
    await pilot.press("enter")


async def test_fig7_through_the_ui_reaches_success(manager):
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        await type_into(pilot, "#command", COMMAND)
        await wait_until(pilot, lambda: app.session.pending is not None)
        assert app.task_status() == "WAITING"
        assert app.dialogue.question is not None and not app.dialogue.answer_box.disabled
        assert app.retrieval.record["case"] == "bring-glass-of-coke"
        await type_into(pilot, "#answer", ANSWER)
        await wait_until(pilot, lambda: not app.session.active)
        run = app.session.run
        assert run.outcome.status == "SUCCESS", run.outcome.reason
        assert app.task_status() == "SUCCESS"
        # the tree: the root succeeded, the container change and the inserted question are marked
        root = str(app.tree_view.root.label)
        assert root.startswith("✔ bring-glass-of-coke") and "container glass → can" in root
        labels = [str(node.label) for _, node in app.tree_view._bt_nodes.values()]
        assert any("Ask_user" in label and "+ inserted" in label for label in labels)
        assert all(label.startswith(("✔", "·")) for label in labels)  # nothing left running
        # the adaptations panel shows the task model adapting the case to the can
        models = {r["model"] for r in app.adaptations.records}
        assert "task" in {m.lower() for m in models}
        assert any("can" in str(r["change"]) for r in app.adaptations.records)
        # the log has the question, the answer and the outcome
        log = app.log_lines()
        assert log[0] == f'command "{COMMAND}" from young-adult'
        assert any(line.startswith("robot asks:") for line in log)
        assert f'user answers: "{ANSWER}"' in log
        assert log[-1] == "task SUCCESS"
        conversation = ["".join(seg.text for seg in strip)
                        for strip in app.dialogue.conversation.lines]
        assert any(ANSWER in line for line in conversation)
        # the map followed the robot from the dock to the user in the living room
        start = robot_start(manager)
        x, y, _ = app.map_view.scene.robot
        assert (round(x, 1), round(y, 1)) != start and 4.0 < x < 10.0 and 4.6 < y < 9.0


async def test_the_tui_run_is_the_headless_run(manager, robot, tmp_path):
    """Same command, seed and answer: the dashboard's trace equals `btcbr run`'s."""
    headless = Trace()
    outcome = manager.run(COMMAND, user="young-adult", dialogue=Channel([ANSWER]),
                          trace=headless)
    assert outcome.status == "SUCCESS"
    robot.reset(SEED)
    fresh = Manager(CaseBase.open(tmp_path / "other.db"), robot, load_profiles(None))
    app = make_app(fresh, answers=(ANSWER,))
    async with app.run_test(size=SIZE) as pilot:
        app.submit(COMMAND)
        await wait_until(pilot, lambda: not app.session.active)
        assert app.session.run.trace.records == headless.records
    fresh.casebase.close()


async def test_a_recovery_shows_on_its_edge_and_in_the_log(case_db, clean_blackboard):
    """Near-field vision fails once (--faults vision_near=1x): the retry edge counts it."""
    robot = PyBulletRobot(seed=SEED, faults="vision_near=1x")
    casebase = CaseBase.open(case_db)
    try:
        app = make_app(Manager(casebase, robot, load_profiles(None)), answers=(ANSWER,))
        async with app.run_test(size=SIZE) as pilot:
            app.submit(COMMAND)
            await wait_until(pilot, lambda: not app.session.active)
            assert app.session.run.outcome.status == "SUCCESS"
            labels = [str(node.label) for _, node in app.tree_view._bt_nodes.values()]
            assert any("↺ 3.3 fails → redo from 3.1 1/3" in label for label in labels)
            log = app.log_lines()
            assert any(line.startswith("recovery: 3.3 failed (not_visible), back to 3.1")
                       for line in log)
            assert any("3.3 FindLocationFromVision (near): FAILED" in line for line in log)
    finally:
        casebase.close()
        robot.close()


async def test_teach_by_demonstration_through_the_ui(manager):
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        await paste_into(pilot, "#command", "Water the plants in the kitchen")
        await wait_until(pilot, lambda: app.session.pending is not None)
        assert app.session.pending.kind == "demonstration"
        assert app.dialogue.teach_row.display and not app.dialogue.answer_box.display
        assert "teach" in str(app.tree_view.root.label)  # the empty tree says what to do
        assert app.case_id is None  # the rejected nearest case is not the run's case
        app.dialogue.teach_box.text = ("Move_to_location kitchen: InvokePathPlanner, "
                                       "Navigation")
        await pilot.click("#teach")
        await pilot.press("f4", "f6")  # the app's keys, not the teach box's select line (F6)
        assert not app.pace.unlimited and app.dialogue.teach_box.selected_text == ""
        await pilot.press("f5")
        await pilot.click("#teach-send")
        await wait_until(pilot, lambda: not app.session.active)
        assert app.session.run.outcome.status == "SUCCESS", app.session.run.outcome.reason
        log = app.log_lines()
        assert any(line.startswith("taught case") for line in log)
        assert any("Navigation" in line and "done" in line for line in log)


async def test_replay_of_a_saved_trace_steps_record_by_record(manager, tmp_path):
    path = tmp_path / "fig7.jsonl"
    trace = Trace(path)
    manager.run(COMMAND, user="young-adult", dialogue=Channel([ANSWER]), trace=trace)
    trace.close()
    records = [json.loads(line) for line in path.read_text().splitlines()]
    app = make_app(manager, replay=Replay(records, str(path)))
    async with app.run_test(size=SIZE) as pilot:
        assert app.replay is not None and app.paused
        await pilot.press("f3", "f3", "f3")
        assert len(app.log_lines()) == 3 and app.replay.position == 3
        assert app.log_lines()[0] == f'command "{COMMAND}" from young-adult'
        assert "replay" in str(app.map_view.border_title) and app.map_view.scene.robot is None
        # the map's robot follows the trace: after 3.2 Navigation it stands where that left it
        navigation = next(i for i, r in enumerate(records)
                          if r["kind"] == "action" and r["name"] == "Navigation")
        await pilot.press(*["f3"] * (navigation + 1 - 3))
        x, y, _ = app.map_view.scene.robot
        assert (x, y) == tuple(records[navigation]["result"]["pose"][:2])
        assert "3.2 Navigation" in str(app.map_view.border_title)
        assert app.map_view.scene.path == []  # the trace has no planned path to show
        await pilot.press("f2")  # play the rest (pace max)
        await wait_until(pilot, lambda: app.replay.finished)
        assert len(app.log_lines()) == len(records)
        assert app.log_lines()[-1] == "task SUCCESS" and app.task_status() == "SUCCESS"
        assert app.tree_view.root.children  # the executed steps, grouped by sub-task
        await pilot.press("escape")
        assert app.replay is None and app.log_lines() == []


async def test_open_trace_dialog_loads_a_file_and_reports_a_bad_one(manager, tmp_path):
    bad = tmp_path / "bad.jsonl"
    bad.write_text("not json\n")
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f7")
        assert type(app.screen).__name__ == "OpenTrace"
        app.screen.query_one("#open-path").value = str(bad)
        await pilot.press("enter")
        assert "not a JSON record" in str(app.screen.error.render())
        await pilot.press("escape")
        assert app.replay is None and type(app.screen).__name__ != "OpenTrace"


async def test_footer_keys_pause_step_pace_export_and_quit(manager, tmp_path):
    app = make_app(manager, paused=True, export_dir=tmp_path / "export")
    async with app.run_test(size=SIZE) as pilot:
        app.submit(COMMAND)
        await pilot.pause()
        assert app.session.run.ticks == 0  # paused: the timer does not tick
        await pilot.press("f3")
        assert app.session.run.ticks == 1
        await pilot.press("f3", "f3")
        assert app.session.run.ticks == 3
        await pilot.press("f4")
        assert app.pace.label() != "max"
        await pilot.press("f5")
        assert app.pace.label() == "max"
        await pilot.press("f6")
        exported = sorted(p.name for p in (tmp_path / "export").iterdir())
        drawn = ["bring-glass-of-coke.svg"] if shutil.which("dot") else []  # else: it says why
        assert exported == ["bring-glass-of-coke.dot", *drawn]
        await pilot.press("f2")  # resume
        await wait_until(pilot, lambda: app.session.pending is not None)
        # typing in the command box still works while a task is in progress
        await pilot.click("#command")
        await pilot.press(*"hello")
        assert app.command_box.value == "hello"
        await pilot.press("ctrl+q")
    assert app.return_code == 0


async def test_the_timer_ticks_at_real_time_and_quitting_mid_run_is_clean(manager):
    """A clock that moves 0.1 s per reading: at ×1 the timer runs about a tick per reading."""
    readings = iter(range(1_000_000))
    app = DashboardApp(manager, "young-adult", clock=lambda: next(readings) * 0.1)
    assert app.pace.label() == "×1 real time"
    async with app.run_test(size=SIZE) as pilot:
        app.submit(COMMAND)
        await wait_until(pilot, lambda: app.session.run.ticks >= 3)
        assert app.session.active and app.task_status() in ("RUNNING", "WAITING")
        await pilot.press("ctrl+q")
    assert app.return_code == 0 and app.session.active  # stopped mid-run, no error


async def test_a_bad_command_is_a_notification_not_a_crash(manager):
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        await type_into(pilot, "#command", "   ")
        assert app.session.run is None and app.task_status() == "IDLE"
        await pilot.press("f3")  # nothing to step: a warning, no crash
        await pilot.press("f6")
        assert app.is_running


def shown(widget) -> bool:
    """On screen with some room: displayed all the way up and not zero-size."""
    return (all(node.display for node in widget.ancestors_with_self if hasattr(node, "display"))
            and widget.region.width > 0 and widget.region.height > 0)


def footer_keys(app) -> dict[str, str]:
    return {key.key: key.description for key in app.query("FooterKey")}


async def test_the_layout_adapts_from_120x40_to_80x24_and_says_what_it_needs_below(manager):
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        panels = (app.tree_panel, app.map_view, app.blackboard, app.retrieval, app.dialogue,
                  app.event_log, app.adaptations)
        assert app.layout_mode == "full" and not shown(app.tabs)
        assert all(shown(w) for w in (*panels, app.command_box, app.status_bar))
        await pilot.resize_terminal(80, 24)
        await wait_until(pilot, lambda: app.layout_mode == "compact" and "f1" in footer_keys(app))
        assert all(shown(w) for w in (app.command_box, app.tabs, app.status_bar))
        assert footer_keys(app)["f1"] == "Command" and "f10" in footer_keys(app)
        # every key the footer offers fits on an 80-column screen, F9 and F10 included (once
        # the footer is laid out anew: on a loaded machine that takes a few refreshes)
        def offscreen() -> list[str]:
            return [key.key for key in app.query("FooterKey")
                    if not shown(key) or key.region.right > 80]
        try:
            await wait_until(pilot, lambda: not offscreen(), polls=100)
        except AssertionError:
            pass
        assert not offscreen(), f"footer keys past the right edge at 80 columns: {offscreen()}"
        await paste_into(pilot, "#command", COMMAND)
        await wait_until(pilot, lambda: app.session.pending is not None)
        await pilot.pause()
        # the question brings the Dialogue forward, with room to answer
        assert app.panel == "dialogue" and shown(app.dialogue) and shown(app.dialogue.answer_box)
        assert not shown(app.tree_panel)
        seen = {}
        for _ in PANELS:
            await pilot.press("f10")
            await pilot.pause()
            seen[app.panel] = [(w, w.region.height >= 5) for w in panels if shown(w)]
        assert seen == {"tree": [(app.tree_panel, True)],
                        "map": [(app.map_view, True), (app.blackboard, True)],
                        "dialogue": [(app.dialogue, True)],
                        "case": [(app.retrieval, True), (app.adaptations, True)],
                        "log": [(app.event_log, True)]}
        await pilot.resize_terminal(79, 24)
        await pilot.pause()
        assert app.layout_mode == "too-small" and shown(app.too_small)
        assert "at least 80×24" in str(app.too_small.content) and "79×24" in str(
            app.too_small.content)
        assert not any(shown(w) for w in (*panels, app.command_box))
        await pilot.resize_terminal(*SIZE)
        await pilot.pause()
        assert app.layout_mode == "full" and all(shown(w) for w in panels)


async def test_f1_goes_back_to_the_command_box_after_a_run(manager):
    app = make_app(manager)
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: "f1" in footer_keys(app))  # the footer is composed
        assert footer_keys(app)["f1"] == "Command"
        await paste_into(pilot, "#command", COMMAND)
        await wait_until(pilot, lambda: app.session.pending is not None)
        await paste_into(pilot, "#answer", ANSWER)
        await wait_until(pilot, lambda: not app.session.active)
        await pilot.click("#log")
        await wait_until(pilot, lambda: app.focused is app.event_log)
        await pilot.press("f1")
        await wait_until(pilot, lambda: app.focused is app.command_box)
        await pilot.press(*"hi")
        assert app.command_box.value == "hi"


async def test_the_status_bar_shows_one_state(manager):
    """Paused, the bar says PAUSED and not RUNNING; resumed, RUNNING (or WAITING) alone."""
    app = make_app(manager, paused=True)
    async with app.run_test(size=SIZE) as pilot:
        def bar() -> str:
            return str(app.status_bar.content)

        assert app.task_status() == "IDLE" and "IDLE" in bar()
        app.submit(COMMAND)
        await pilot.press("f3")
        assert app.task_status() == "PAUSED"
        assert "PAUSED" in bar() and "RUNNING" not in bar()
        await pilot.press("f2")
        await wait_until(pilot, lambda: app.session.pending is not None)
        assert app.task_status() == "WAITING" and "PAUSED" not in bar()
        await pilot.press("f2")
        assert app.task_status() == "PAUSED" and "WAITING" not in bar()
        states = [app.task_status()]
        await pilot.press("f2")
        await paste_into(pilot, "#answer", ANSWER)
        while app.session.active:
            states.append(app.task_status())
            for word in ("RUNNING", "WAITING", "PAUSED", "SUCCESS", "FAILURE"):
                assert bar().count(word) <= 1
            assert sum(word in bar() for word in ("RUNNING", "PAUSED", "WAITING")) <= 1
            await pilot.pause(0.02)
        assert app.task_status() == "SUCCESS" and "SUCCESS" in bar()


async def test_f9_saves_the_camera_frames(manager, tmp_path):
    app = make_app(manager, export_dir=tmp_path / "export")
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: "f9" in footer_keys(app))
        assert footer_keys(app)["f9"] == "Camera"
        await pilot.press("f9")
        await wait_until(pilot, lambda: len(list((tmp_path / "export").glob("*/*.png"))) == 6)
        folders = list((tmp_path / "export").iterdir())
        assert [f.name for f in folders] == ["camera-00000.0s"]
        names = sorted(p.name for p in folders[0].iterdir())
        assert names == sorted(f"{field}-{kind}.png" for field in ("far", "near")
                               for kind in ("rgb", "depth", "seg"))
        assert all((folders[0] / n).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for n in names)


# -- snapshots ---------------------------------------------------------------------------------

def test_snapshot_before_a_run(manager, snap_compare):
    assert snap_compare(make_app(manager), terminal_size=SIZE)


def test_snapshot_during_a_run_at_the_question(manager, snap_compare):
    app = make_app(manager, paused=True)

    async def until_the_question(pilot) -> None:
        await paste_into(pilot, "#command", COMMAND)
        app.advance(10_000, hold=True)
        await pilot.pause()

    assert snap_compare(app, terminal_size=SIZE, run_before=until_the_question)


def test_snapshot_after_a_run(manager, snap_compare):
    app = make_app(manager)

    async def to_the_end(pilot) -> None:
        await paste_into(pilot, "#command", COMMAND)
        await wait_until(pilot, lambda: app.session.pending is not None)
        await paste_into(pilot, "#answer", ANSWER)
        await wait_until(pilot, lambda: not app.session.active)
        app.clear_notifications()

    assert snap_compare(app, terminal_size=SIZE, run_before=to_the_end)


def test_cli_registers_tui_with_the_session_options():
    from btcbr.cli import build_parser

    args = build_parser().parse_args(["tui", "--user", "elder", "--seed", "3", "--faults",
                                      "vision_near=1x", "--db", "x.db"])
    assert (args.user, args.seed, args.faults, args.db) == ("elder", 3, "vision_near=1x",
                                                           Path("x.db"))
    assert args.func.__module__ == "btcbr.cli.tui"
