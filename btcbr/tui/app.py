"""The dashboard app: lays the panels out, advances the simulation from a timer, routes trace
records to the panels and the user's answers to the dialogue channel.

Pacing: a timer fires every `interval` seconds (50 ms) and runs the ticks the pace allows (at
most `budget` wall seconds of them), then redraws the live panels once. At pace "max" the ticks
run in batches of `max_budget` wall seconds, each started right after the screen has refreshed,
so the UI costs a few frames per second, not a frame per tick. While the robot waits for an
answer the simulation holds, so the run is the one `btcbr run --answer` gives. Nothing here
decides anything about the task: that is the manager's job.

Layout: every panel at 120×40 and up; below that, down to 80×24, one panel group at a time
under a row of tabs (F10 or a click switches; a question brings the Dialogue forward); below
80×24 the screen says what size it needs. The status bar shows one state (`task_status`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from rich.text import Text
from textual import events
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.timer import Timer
from textual.widgets import Footer, Input, Static, Tab, Tabs

from btcbr.core.errors import BtcbrError
from btcbr.core.status import RunState, State
from btcbr.manager import Manager, Run
from btcbr.trace import Answer, Ask, Done, Plan, Record, Retrieve, Teach, Verify, as_record
from btcbr.tui.adaptations import AdaptationsPanel
from btcbr.tui.blackboard_panel import BlackboardPanel, blackboard_items
from btcbr.tui.dialogue_panel import DialoguePanel
from btcbr.tui.event_log import EventLog
from btcbr.tui.map_view import MapView, robot_line, room_of, scene_from_snapshot, world_facts
from btcbr.tui.open_trace import OpenTrace
from btcbr.tui.pace import Pace
from btcbr.tui.replay import Replay, robot_pose
from btcbr.tui.retrieval import RetrievalPanel
from btcbr.tui.session import Session
from btcbr.tui.status_bar import StatusBar
from btcbr.tui.tree_export import export_tree
from btcbr.tui.tree_view import BehaviourTreeView, TreePanel

RATE_WINDOW = 0.5  # seconds of wall time between ticks/s updates
FULL = (120, 40)  # every panel at once from this size
SMALLEST = (80, 24)  # one panel group at a time down to this size; below, a note
#: F4 and F5 share one footer label, so that every key fits on an 80-column screen.
SPEED = Binding.Group("Speed", compact=True)

#: The panel groups of the compact layout: (tab id, label).
PANELS = (("tree", "Tree"), ("map", "Map"), ("dialogue", "Dialogue"), ("case", "Case"),
          ("log", "Log"))
#: Task states the clock can hold: while paused the status bar says PAUSED instead.
HELD = frozenset({"RUNNING", "WAITING", "TEACHING", "REPLAY"})


class DashboardApp(App[int]):
    CSS_PATH = "app.tcss"
    TITLE = "btcbr"
    ENABLE_COMMAND_PALETTE = False
    BINDINGS = [
        # priority: the teach box (a TextArea) binds F6/F7 to select line/all, which would
        # take those keys (and their footer entries) away while the user types a demonstration
        Binding("f1", "focus_command", "Command", priority=True),
        Binding("f2", "toggle_pause", "Pause", priority=True),
        Binding("f3", "step", "Step", priority=True),
        Binding("f4", "slower", "Slower", priority=True, group=SPEED),
        Binding("f5", "faster", "Faster", priority=True, group=SPEED),
        Binding("f6", "export", "Export", priority=True),
        Binding("f7", "open_trace", "Replay", priority=True),
        Binding("f8", "toggle_house", "Fresh/continue house", priority=True, show=False),
        Binding("f9", "camera", "Camera", priority=True),
        Binding("f10", "next_panel", "Panel", priority=True),
        Binding("ctrl+q", "quit", "Quit", priority=True, show=False),  # as in every Textual app
        Binding("escape", "leave_replay", "Live", show=False),
    ]

    def __init__(self, manager: Manager, user: str, *, paused: bool = False,
                 clock: Callable[[], float] = time.perf_counter, interval: float = 0.05,
                 budget: float = 0.04, max_budget: float = 0.25, trace_path: Path | None = None,
                 export_dir: Path | None = None, replay: Replay | None = None,
                 answers: tuple[str, ...] = (),
                 observers: tuple[Callable[[Run], None], ...] = (),
                 keep_house: bool = False) -> None:
        super().__init__()
        self.manager = manager
        self.session = Session(manager, user, self._on_record, trace_path, answers=answers,
                               observers=observers, keep_house=keep_house)
        self.paused = paused
        self.pace = Pace()
        self.clock = clock
        self.interval = interval
        self.budget = budget
        self.max_budget = max_budget
        self._batch_queued = False
        self._inbox: list[Record] = []  # trace records not drawn yet
        self.export_dir = export_dir or Path.cwd()
        self.replay: Replay | None = None
        self._initial_replay = replay
        self.case_id: str | None = None
        self.last_status = "IDLE"
        self._tick_timer: Timer | None = None
        self._shutting_down = False
        self._last = clock()
        self._rate: float | None = None
        self._rate_mark = (self._last, 0)
        # panels, kept as references: no query_one from timers (shutdown-safe)
        self.command_box = Input(placeholder='Type a command, e.g. "Bring me a coke", and '
                                             'press Enter', id="command")
        self.command_box.cursor_blink = False  # a steady cursor: no redraws over SSH, stable shots
        self.tree_view = BehaviourTreeView(id="tree")
        self.tree_panel = TreePanel(self.tree_view, id="tree-panel")
        self.map_view = MapView(id="map")
        self.blackboard = BlackboardPanel(id="blackboard")
        self.retrieval = RetrievalPanel(id="retrieval")
        self.dialogue = DialoguePanel(id="dialogue")
        self.event_log = EventLog(id="log")
        self.adaptations = AdaptationsPanel(id="adaptations")
        self.status_bar = StatusBar(id="status")
        self.tabs = Tabs(*(Tab(label, id=f"tab-{key}") for key, label in PANELS), id="tabs")
        self.too_small = Static(id="too-small")
        self.panel = PANELS[0][0]  # the group the compact layout shows
        self.layout_mode = ""  # full | compact | too-small, once mounted
        self._main_screen: Any = None
        self._brought_forward: Any = None  # the question the Dialogue was brought forward for
        self._record_panels = (self.event_log, self.adaptations, self.retrieval, self.dialogue)

    def compose(self) -> ComposeResult:
        yield self.command_box
        yield self.tabs
        yield self.too_small
        with Horizontal(id="main"):
            yield self.tree_panel
            with Vertical(id="middle"):
                yield self.map_view
                yield self.blackboard
            with Vertical(id="right"):
                yield self.retrieval
                yield self.dialogue
        with Horizontal(id="bottom"):
            yield self.event_log
            yield self.adaptations
        yield self.status_bar
        yield Footer()

    def on_mount(self) -> None:
        self._main_screen = self.screen  # the layout classes go here, not on a dialog
        self.command_box.focus()
        self._fit(self.size.width, self.size.height)
        self._tick_timer = self.set_interval(self.interval, self._on_timer)
        if self._initial_replay is not None:
            self.start_replay(self._initial_replay)
        self.refresh_panels()

    def on_unmount(self) -> None:
        self._stop()

    def _stop(self) -> None:
        self._shutting_down = True
        if self._tick_timer is not None:
            self._tick_timer.stop()
            self._tick_timer = None

    async def action_quit(self) -> None:
        self._stop()
        self.exit(0)

    # -- the clock ---------------------------------------------------------------------------
    def _on_timer(self) -> None:
        if self._shutting_down or not self.is_running:
            return
        now = self.clock()
        elapsed, self._last = now - self._last, now
        if self.paused:
            return
        if self.replay is not None:
            self._play(elapsed)
            return
        if not self.session.active or self.session.pending is not None:
            return
        if self.pace.unlimited:
            if not self._batch_queued:
                self._batch()
            return
        due = self.pace.due(elapsed)
        if due:
            self.session.advance(due, budget=self.budget, clock=self.clock)
            self.refresh_panels()

    def _batch(self) -> None:
        """Pace "max": tick for `max_budget` wall seconds, redraw, and go again right after the
        screen has refreshed (no waiting for the timer; keys are handled between batches)."""
        self._batch_queued = False
        if (self._shutting_down or self.paused or self.replay is not None
                or not self.pace.unlimited or not self.session.active):
            return
        self.session.advance(1_000_000, budget=self.max_budget, clock=self.clock)
        self.refresh_panels()
        if self.session.active and self.session.pending is None:
            self._batch_queued = True
            self.call_after_refresh(self._batch)

    def advance(self, ticks: int, hold: bool = False) -> int:
        """Run `ticks` ticks now (the Step key, tests); returns how many ran."""
        ran = self.session.advance(ticks, hold=hold)
        self.refresh_panels()
        return ran

    # -- trace records -----------------------------------------------------------------------
    def _on_record(self, record: Record) -> None:
        """Called inside a tick: only queue the record (the panels draw once per redraw)."""
        if not self._shutting_down:
            self._inbox.append(record)

    def _drain(self) -> None:
        inbox, self._inbox = self._inbox, []
        for record in inbox:
            self._show_record(record)

    def _show_record(self, record: Record) -> None:
        record = as_record(record)
        for panel in self._record_panels:
            panel.add(record)
        if isinstance(record, Retrieve | Plan | Teach) and record.case and (
                not isinstance(record, Retrieve) or record.similar):  # not a case it rejected
            self.case_id = record.case
        if isinstance(record, Verify):
            self.tree_view.show_verdict(record)
        if isinstance(record, Ask | Answer):
            self.dialogue.show_question(self.session.pending if self.replay is None else None)
        if isinstance(record, Done):
            self.last_status = record.status
            self.notify(f"task {record.status}" + (f": {record.reason}" if record.reason else ""),
                        severity="information" if record.status == State.SUCCESS else "error")

    def task_status(self) -> str:
        """The one state the status bar shows: IDLE, RUNNING, WAITING, TEACHING, REPLAY, PAUSED
        (any of those four while the clock is held), or how the task ended."""
        state = self._task_state()
        return "PAUSED" if self.paused and state in HELD else state

    def _task_state(self) -> str:
        run = self.session.run
        if self.replay is not None:
            return self.last_status if self.replay.finished else "REPLAY"
        if run is None:
            return "IDLE"
        if run.state is RunState.DONE:
            return run.outcome.status if run.outcome else "DONE"
        if self.session.pending is not None:
            return "WAITING"
        if run.state is RunState.TEACHING:
            return "TEACHING"
        return "RUNNING"

    # -- redraw ------------------------------------------------------------------------------
    def refresh_panels(self) -> None:
        """Bring the live panels up to date (once per timer firing, not per tick)."""
        if self._shutting_down:
            return
        self._drain()
        run = self.session.run
        if self.replay is None:
            if run is not None and run.task is not None:
                self.tree_view.show_tree(run.task.tree.root, run.retrieved, run.task.case)
            elif run is not None and run.state is RunState.TEACHING:
                self.tree_view.show_waiting("no similar case: teach it in Dialogue")
            self._show_world()
            pending = self.session.pending
            if pending is not None and pending != self._brought_forward:
                self.show_panel("dialogue")  # in the compact layout: the question comes first
            self._brought_forward = pending
            self.dialogue.show_question(pending)
        self._show_status()

    def _show_world(self) -> None:
        robot: Any = self.manager.robot
        snapshot = robot.snapshot() if hasattr(robot, "snapshot") else None
        world: dict[str, str] = {}
        if snapshot is not None:
            self.map_view.show(scene_from_snapshot(snapshot), robot_line(snapshot))
            world = world_facts(snapshot)
        run = self.session.run
        self.blackboard.show(world, blackboard_items(run.blackboard if run is not None else None))

    def _show_status(self) -> None:
        now = self.clock()
        mark_time, mark_ticks = self._rate_mark
        if now - mark_time >= RATE_WINDOW:
            self._rate = (self.session.total_ticks - mark_ticks) / (now - mark_time)
            self._rate_mark = (now, self.session.total_ticks)
        sim_time = self.replay.clock if self.replay is not None else self.manager.robot.time
        mode = "live" if self.replay is None else (
            f"replay {self.replay.position}/{len(self.replay.records)} of "
            f"{Path(self.replay.source).name} (Esc: live)")
        live = (self.session.active and not self.paused and self.replay is None
                and self.session.pending is None)
        self.status_bar.show(sim_time=sim_time, rate=self._rate if live else None,
                             pace=self.pace.label(), case=self.case_id,
                             status=self.task_status(), mode=mode)

    # -- user input --------------------------------------------------------------------------
    def on_input_submitted(self, event: Input.Submitted) -> None:
        if event.input is not self.command_box:
            return
        event.stop()
        self.submit(event.value)

    def submit(self, command: str) -> bool:
        """Serve `command` (what Enter in the command box does)."""
        if self.replay is not None:
            self.action_leave_replay()
        if not self.session.active:
            self._reset_panels()
        try:
            self.session.submit(command)
        except BtcbrError as error:
            self.notify(str(error), severity="error", title="command")
            return False
        self.command_box.value = ""
        self.refresh_panels()
        if self.pace.unlimited and not self.paused:
            self._batch()
        return True

    def on_dialogue_panel_answered(self, event: DialoguePanel.Answered) -> None:
        if not self.session.answer(event.text):
            self.notify("the robot is not asking anything now", severity="warning")
        self.refresh_panels()
        if self.pace.unlimited and not self.paused and not self._batch_queued:
            self._batch_queued = True
            self.call_after_refresh(self._batch)
        if self.session.pending is None:
            self.command_box.focus()

    def _reset_panels(self) -> None:
        for panel in (self.event_log, self.adaptations, self.retrieval, self.dialogue,
                      self.tree_view):
            panel.reset()
        self.case_id = None
        self.last_status = "IDLE"

    # -- layout ------------------------------------------------------------------------------
    def on_resize(self, event: events.Resize) -> None:
        if self._main_screen is not None:  # before on_mount: on_mount fits
            self._fit(event.size.width, event.size.height)

    def _fit(self, width: int, height: int) -> None:
        """Every panel, one group under tabs, or the size it needs (see the module docstring)."""
        mode = ("full" if width >= FULL[0] and height >= FULL[1] else
                "compact" if width >= SMALLEST[0] and height >= SMALLEST[1] else "too-small")
        self.too_small.update(
            f"The dashboard needs a terminal of at least {SMALLEST[0]}×{SMALLEST[1]} (every "
            f"panel at once from {FULL[0]}×{FULL[1]}); this one is {width}×{height}.\n"
            "Make the window larger (Ctrl+Q quits).")
        if mode == self.layout_mode:
            return
        self.layout_mode = mode
        for name in ("full", "compact", "too-small"):
            self._main_screen.set_class(name == mode, f"-{name}")
        self.show_panel(self.panel)
        self.query_one(Footer).compact = mode != "full"  # every key fits on 80 columns
        self.refresh_bindings()

    def show_panel(self, key: str) -> None:
        """Bring panel group `key` (one of PANELS) forward in the compact layout."""
        self.panel = key
        for name, _ in PANELS:
            self._main_screen.set_class(name == key, f"-show-{name}")
        if self.tabs.active != f"tab-{key}":
            self.tabs.active = f"tab-{key}"

    def on_tabs_tab_activated(self, event: Tabs.TabActivated) -> None:
        if event.tab is not None and event.tab.id:
            self.show_panel(event.tab.id.removeprefix("tab-"))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "next_panel":  # only the compact layout has panels to switch
            return self.layout_mode == "compact"
        return True

    def action_next_panel(self) -> None:
        keys = [key for key, _ in PANELS]
        self.show_panel(keys[(keys.index(self.panel) + 1) % len(keys)])

    # -- key bindings ------------------------------------------------------------------------
    def action_focus_command(self) -> None:
        """Back to the command box (after a run, from the dialogue or the log)."""
        self.command_box.focus()

    def action_camera(self) -> None:
        """Save what the camera sees now, far and near, as `btcbr camera` does."""
        robot: Any = self.manager.robot
        if not hasattr(robot, "eye"):
            self.notify("this robot has no camera to save", severity="warning", title="camera")
            return
        from btcbr.sim.frames import save_view

        folder = self.export_dir / f"camera-{robot.time:07.1f}s"
        try:
            paths = save_view(robot, folder)
        except OSError as error:
            self.notify(f"cannot write the frames in {folder} ({error.strerror})",
                        severity="error", title="camera")
            return
        self.notify(f"saved {len(paths)} frames in {folder}", title="camera")

    def action_toggle_pause(self) -> None:
        self.paused = not self.paused
        self._last = self.clock()
        self._show_status()

    def action_toggle_house(self) -> None:
        """The explicit choice: the next command starts in a fresh house (as the world file
        describes it), or continues in the house the last command left."""
        self.session.keep_house = not self.session.keep_house
        self.notify("the next command continues in this house" if self.session.keep_house
                    else "the next command starts in a fresh house", title="house")

    def action_step(self) -> None:
        """One tick (live) or one record (replay)."""
        if self.replay is not None:
            record = self.replay.next()
            if record is not None:
                self._replay_show([record])
            return
        if not self.session.active:
            self.notify("nothing to step: type a command first", severity="warning")
            return
        self.advance(1)

    def action_faster(self) -> None:
        self.pace.faster()
        self._show_status()

    def action_slower(self) -> None:
        self.pace.slower()
        self._show_status()

    def action_export(self) -> None:
        run = self.session.run
        if run is None or run.task is None:
            self.notify("no tree to export yet: type a command first", severity="warning")
            return
        try:
            paths = export_tree(run.task, self.export_dir, self.case_id or "tree")
        except BtcbrError as error:
            self.notify(str(error), severity="error", title="export")
            return
        self.notify("exported " + ", ".join(str(p) for p in paths), title="export")

    def action_open_trace(self) -> None:
        if self.session.active:
            self.notify("a task is running: replay once it is done", severity="warning")
            return
        default = str(self.session.trace_path) if self.session.trace_path else ""
        self.push_screen(OpenTrace(default), self._opened)

    def _opened(self, replay: Replay | None) -> None:
        if replay is not None:
            self.start_replay(replay)

    # -- replay ------------------------------------------------------------------------------
    def start_replay(self, replay: Replay) -> None:
        self._reset_panels()
        self.replay = replay
        self.paused = True
        self.tree_view.show_steps([])
        self._show_replay_world()
        self.notify(f"replaying {replay.source}: F3 steps one record, F2 plays, Esc goes live",
                    title="replay")
        self._show_status()

    def _play(self, elapsed: float) -> None:
        assert self.replay is not None
        records = (self.replay.rest() if self.pace.unlimited
                   else self.replay.until(elapsed * self.pace.factor))
        if records:
            self._replay_show(records)
        if self.replay.finished:
            self.paused = True
            self._show_status()

    def _replay_show(self, records: list[Record]) -> None:
        assert self.replay is not None
        for record in records:
            self._show_record(record)
        self.tree_view.show_steps(self.replay.shown, f"replay of {Path(self.replay.source).name}")
        self._show_replay_world()
        self._show_status()

    def _show_replay_world(self) -> None:
        """The house with the robot where the trace's movement records put it (the trace has
        no map: walls, furniture and things are the live house's; no planned path)."""
        assert self.replay is not None
        robot: Any = self.manager.robot
        snapshot = robot.snapshot() if hasattr(robot, "snapshot") else None
        if snapshot is None:
            self.map_view.note("replay")
            return
        scene = scene_from_snapshot(snapshot)
        scene.path = []
        found = robot_pose(self.replay.shown)
        scene.robot = found[0] if found else None
        caption = f"replay · {found[1]}" if found else "replay · no pose yet"
        self.map_view.show(scene, Text(caption))
        facts = {"replay": "the robot as the trace left it; the rest is the live house"}
        if found:
            (x, y, yaw), step = found
            facts["robot"] = (f"{room_of(snapshot, x, y) or '?'} ({x:.1f}, {y:.1f}) "
                              f"{math.degrees(yaw):.0f}° after {step}")
        self.blackboard.show(facts, [])

    def action_leave_replay(self) -> None:
        if self.replay is None:
            return
        self.replay = None
        self.paused = False
        self._reset_panels()
        self.refresh_panels()

    def log_lines(self) -> list[str]:
        """The event log as plain text (tests, copy-out)."""
        return list(self.event_log.lines_text)
