"""Dashboard widgets on their own: the map drawing, tree labels, pacing, replay, and the record
panels fed with records built here (no simulator, no manager)."""

from __future__ import annotations

import math

import pytest
from py_trees.common import Status
from rich.style import Style
from rich.text import Text
from textual.app import App, ComposeResult

from btcbr.compile import compile_case
from btcbr.dialogue import Question
from btcbr.paths import CASES_DIR
from btcbr.rtdl import load
from btcbr.tui.adaptations import AdaptationsPanel
from btcbr.tui.dialogue_panel import DialoguePanel
from btcbr.tui.event_log import EventLog
from btcbr.tui.map_draw import (
    ARROWS,
    COLOUR,
    DOOR_OPEN,
    DOOR_SHUT,
    OBJECT,
    PATH,
    Door,
    Scene,
    Thing,
    draw,
    legend,
)
from btcbr.tui.pace import LEVELS, REAL_TIME, Pace
from btcbr.tui.replay import Replay
from btcbr.tui.retrieval import RetrievalPanel, explain
from btcbr.tui.tree_view import BehaviourTreeView, label_for, running_path

CASE = CASES_DIR / "bring-glass-of-coke.xml"


def _scene(**extra) -> Scene:
    """A 10 m × 5 m house: two rooms split at x = 5 by a wall with a door."""
    base = dict(bounds=(0.0, 0.0, 10.0, 5.0),
                rooms=[("kitchen", (0.0, 0.0, 5.0, 5.0)), ("hall", (5.0, 0.0, 10.0, 5.0))],
                walls=[(4.95, 0.0, 5.05, 2.0), (4.95, 3.0, 5.05, 5.0)],
                doors=[Door("d", (5.0, 2.0), (5.0, 3.0), False)])
    base.update(extra)
    return Scene(**base)


def _coloured(text, colour: str) -> str:
    """The characters of a drawn map whose style uses `colour`."""
    return "".join(text.plain[s.start:s.end] for s in text.spans if colour in str(s.style))


def test_map_draws_walls_doors_objects_and_the_robot_heading():
    scene = _scene(objects=[Thing("coke_can", 1.0, 1.0)], robot=(8.0, 2.5, math.pi / 2),
                   path=[(8.0, 2.5), (6.0, 2.5)])
    drawn = draw(scene, 40, 10)
    text = drawn.plain.splitlines()
    assert len(text) == 10 and all(len(line) == 40 for line in text)
    joined = "\n".join(text)
    assert _coloured(drawn, COLOUR[DOOR_SHUT]) and not _coloured(drawn, COLOUR[DOOR_OPEN])
    assert OBJECT in joined and PATH in joined
    assert ARROWS[1] in joined  # heading north (+y) draws ▲
    assert "kitchen" in joined and "coke_can" in joined  # room name; the object's, beside it
    # north is up: the robot at y = 2.5 sits on the middle row, the object at y = 1 below it
    robot_row = next(i for i, line in enumerate(text) if ARROWS[1] in line)
    object_row = next(i for i, line in enumerate(text) if OBJECT in line)
    assert object_row > robot_row


def test_map_shows_an_open_door_and_fits_any_size():
    scene = _scene(doors=[Door("d", (5.0, 2.0), (5.0, 3.0), True)],
                   objects=[Thing(f"thing_{i}", 1.0 + i * 0.3, 1.0) for i in range(8)])
    for cols, rows in ((8, 4), (20, 6), (33, 13), (100, 30)):
        lines = draw(scene, cols, rows).plain.splitlines()
        assert len(lines) == rows and all(len(line) == cols for line in lines)
    assert _coloured(draw(scene, 40, 10), COLOUR[DOOR_OPEN])


def test_map_walls_use_half_blocks_and_labels_never_cover_things():
    """A 0.1 m wall is half a cell thick (▀/▄), and a name goes on the plan only where it fits
    whole on free cells: else it is in the key under the plan."""
    table = ("kitchen_table", (1.0, 1.0, 2.2, 1.8))
    scene = _scene(walls=[(0.0, 2.45, 4.95, 2.55)], furniture=[table],
                   objects=[Thing("coke_can", 1.3, 1.4), Thing("cup", 1.9, 1.4)])
    small = draw(scene, 24, 10)
    plain = small.plain
    assert "▀" in plain or "▄" in plain
    plan, key = plain.splitlines()[:-2], " ".join(plain.splitlines()[-2:])
    assert "coke_can (table)" in key.replace("cup, ", "").replace(", cup", "") or \
        "coke_can, cup (table)" in key
    assert "table" not in "".join(plan)  # no room for it beside the two objects
    big = draw(scene, 100, 40).plain.splitlines()
    assert "table" in "".join(big[:-1]) and "".join(big[:-1]).count(OBJECT) == 2  # now it fits
    assert big[-1].startswith("* coke_can, cup (table)")  # no floor beside them: in the key
    assert "".join(plan).count(OBJECT) == 2  # both objects are drawn, nothing wrote over them


def test_map_key_ends_in_an_ellipsis_when_it_is_full():
    scene = _scene(furniture=[("shelf", (0.5, 0.5, 4.5, 4.5))],
                   objects=[Thing(f"book_{i}", 0.6 + i * 0.12, 2.5) for i in range(30)])
    lines = draw(scene, 30, 10).plain.splitlines()
    assert lines[-1].rstrip().endswith("…")


def test_map_legend_fits_the_width_it_is_given():
    assert legend(80).plain.startswith("▶ robot • path * object P person")
    assert legend(24).cell_len <= 24 and "robot" in legend(24).plain


def test_tree_labels_show_status_recovery_and_parameter_changes(clean_blackboard):
    case = load(CASE)
    task = compile_case(case)
    nodes = {n.name: n for n in task.tree.root.iterate()}
    leaf = nodes["3.2 Navigation"]
    assert label_for(leaf).plain.startswith("· 3.2 Navigation")
    leaf.status = Status.RUNNING
    assert label_for(leaf).plain.startswith("● ")
    leaf.status = Status.FAILURE
    leaf.reason = "blocked"
    assert "✘" in label_for(leaf).plain and "blocked" in label_for(leaf).plain
    retry = next(n for n in task.tree.root.iterate() if type(n).__name__ == "RecoveryRetry")
    assert label_for(retry).plain.startswith("· ↺ ")
    task.set_parameter("2.2", "near")
    assert "far → near" in label_for(nodes["2.2 FindLocationFromVision"]).plain


def test_tree_labels_fill_the_placeholders_of_spoken_steps(clean_blackboard):
    task = compile_case(load(CASE.parent / "guide-guest-to-kitchen.xml"))
    shown = [label_for(n).plain for n in task.tree.root.iterate() if "PromptToUserVoice" in n.name]
    assert any("Here is the kitchen" in s for s in shown)
    assert not [s for s in shown if "{target}" in s or "{object}" in s]


def test_tree_labels_mark_substituted_and_inserted_subtasks(clean_blackboard):
    from dataclasses import replace

    case = load(CASE)
    changed = replace(case.subtasks[1], object="can")
    task = compile_case(case)
    nodes = {n.name: n for n in task.tree.root.iterate()}
    original = replace(case, subtasks=(case.subtasks[0], changed) + case.subtasks[2:])
    assert "★" in label_for(nodes["2 Find_object"], original).plain
    without = replace(case, subtasks=case.subtasks[1:])
    assert "+ inserted" in label_for(nodes["1 Get_command"], without).plain
    assert "★" not in label_for(nodes["2 Find_object"], case).plain


def test_running_path_follows_running_children(clean_blackboard):
    task = compile_case(load(CASE))
    nodes = {n.name: n for n in task.tree.root.iterate()}
    for name in ("bring-glass-of-coke", "2 Find_object", "Recover 2.2",
                 "2.2 FindLocationFromVision"):
        nodes.get(name, task.tree.root).status = Status.RUNNING
    path = running_path(task.tree.root)
    assert id(nodes["2.2 FindLocationFromVision"]) in path
    assert id(nodes["3 Move_to_location"]) not in path


def test_pace_levels_and_due_ticks():
    pace = Pace()
    assert pace.level == REAL_TIME and pace.label() == "×1 real time"
    assert pace.due(1.0) == 10  # real time: 10 ticks of 0.1 s per wall second
    assert pace.due(0.05) == 0 and pace.due(0.05) == 1  # fractions carry over
    assert pace.due(60.0) == 10  # a stall never turns into a burst
    for _ in LEVELS:
        pace.faster()
    assert pace.unlimited and pace.label() == "max"
    pace.slower()
    assert not pace.unlimited
    for _ in LEVELS:
        pace.slower()
    assert pace.factor == LEVELS[0]


def test_replay_steps_and_paces_by_sim_time():
    records = [{"t": 0.0, "kind": "command", "text": "x"}, {"t": 1.0, "kind": "say", "text": "a"},
               {"t": 5.0, "kind": "done", "status": "SUCCESS", "reason": ""}]
    replay = Replay(records, "t.jsonl")
    assert replay.next()["kind"] == "command"
    assert [r["kind"] for r in replay.until(2.0)] == ["say"]
    assert replay.until(1.0) == []
    assert [r["kind"] for r in replay.rest()] == ["done"]
    assert replay.finished and replay.next() is None


def test_explain_ranks_features_by_weight():
    assert explain({"object": 0.05, "container": 0.3, "category": 0.0}) == \
        "container 0.300, object 0.050"
    assert explain({"object": 0.0}) == "every feature matches"


RETRIEVE = {"t": 0.0, "kind": "retrieve", "case": "bring-glass-of-coke", "distance": 0.12,
            "similar": True, "query": {"category": "bring", "object": "coke"},
            "top": [{"case": "bring-glass-of-coke", "distance": 0.12,
                     "contributions": {"container": 0.1, "object": 0.02}},
                    {"case": "bring-book", "distance": 0.6,
                     "contributions": {"object": 0.5, "category": 0.1}}]}
ADAPT = {"t": 2.5, "kind": "adapt", "model": "task", "rule": "substitute-container",
         "change": "container glass → can", "reason": "the user accepts a can"}


class Panels(App):
    def compose(self) -> ComposeResult:
        self.log_panel = EventLog()
        self.adapt = AdaptationsPanel()
        self.retrieval = RetrievalPanel()
        self.dialogue = DialoguePanel()
        self.tree_view = BehaviourTreeView()
        self.answers: list[str] = []
        yield self.log_panel
        yield self.adapt
        yield self.retrieval
        yield self.dialogue
        yield self.tree_view

    def on_dialogue_panel_answered(self, event: DialoguePanel.Answered) -> None:
        self.answers.append(event.text)


@pytest.mark.asyncio
async def test_record_panels_show_what_the_records_say():
    app = Panels()
    async with app.run_test(size=(120, 60)) as pilot:
        for record in (RETRIEVE, ADAPT, {"t": 3.0, "kind": "say", "text": "hello"}):
            for panel in (app.log_panel, app.adapt, app.retrieval, app.dialogue):
                panel.add(record)
        await pilot.pause()
        assert app.log_panel.lines_text[0].startswith("retrieved bring-glass-of-coke")
        assert app.log_panel.lines_text[-1] == 'robot says: "hello"'
        assert app.adapt.records == [ADAPT]  # only adapt records
        rendered = app.retrieval.render_record(RETRIEVE)
        from rich.console import Console

        console = Console(width=40, record=True, color_system=None)
        console.print(rendered)
        text = console.export_text()
        assert "bring-book" in text and "container 0.100" in text and "similar enough" in text


@pytest.mark.asyncio
async def test_dialogue_offers_buttons_for_yes_no_and_a_teach_box_for_demonstrations():
    app = Panels()
    async with app.run_test(size=(120, 60)) as pilot:
        app.dialogue.show_question(Question(1, "Is a can OK?", "yesno"))
        await pilot.pause()
        buttons = [b.name for b in app.dialogue.choices.children]
        assert buttons == ["yes", "no"]
        await pilot.click("#choices Button.choice")  # the first: yes
        await pilot.pause()
        assert app.answers == ["yes"]
        app.dialogue.show_question(Question(2, "Which one?", "choice", ("can", "cup", "none")))
        await pilot.pause()
        assert [b.name for b in app.dialogue.choices.children] == ["can", "cup", "none"]
        app.dialogue.answer_box.value = "a can of coke is also OK"
        app.dialogue.answer_box.focus()
        await pilot.press("enter")
        assert app.answers[-1] == "a can of coke is also OK"
        app.dialogue.show_question(Question(3, "Show me", "demonstration"))
        await pilot.pause()
        assert app.dialogue.teach_row.display and not app.dialogue.answer_box.display
        app.dialogue.teach_box.text = "Find_object coke\nMove_to_location user"
        await pilot.click("#teach-send")
        assert app.answers[-1] == "Find_object coke\nMove_to_location user"
        app.dialogue.show_question(None)
        await pilot.pause()
        assert app.dialogue.answer_box.disabled and not app.dialogue.choices.display


@pytest.mark.asyncio
async def test_tree_view_draws_every_node_and_keeps_folds_across_rebuilds(clean_blackboard):
    task = compile_case(load(CASE))
    app = Panels()
    async with app.run_test(size=(120, 60)) as pilot:
        app.tree_view.show_tree(task.tree.root)
        await pilot.pause()
        count = sum(1 for _ in task.tree.root.iterate())
        assert len(app.tree_view._bt_nodes) == count
        subtask = next(node for b, node in app.tree_view._bt_nodes.values() if b.name == "3 "
                       "Move_to_location")
        subtask.collapse()
        task.tree.root.children[0].status = Status.SUCCESS
        app.tree_view.show_tree(task.tree.root)
        assert str(app.tree_view.root.children[0].label).startswith("✔")
        app.tree_view._bt_shape = ()  # force a rebuild, as a substitution does
        app.tree_view.show_tree(task.tree.root)
        again = next(node for b, node in app.tree_view._bt_nodes.values() if b.name == "3 "
                     "Move_to_location")
        assert not again.is_expanded
        app.tree_view.show_steps([{"t": 1, "kind": "action", "step": "2.1",
                                   "name": "FindLocationFromKB", "value": "coke",
                                   "subtask": "2", "status": "SUCCESS"}])
        assert "2.1 FindLocationFromKB" in str(app.tree_view.root.children[0].children[0].label)


@pytest.mark.needs_dot
def test_export_writes_the_tree_as_dot_and_svg(tmp_path, clean_blackboard):
    from btcbr.tui.tree_export import export_tree

    task = compile_case(load(CASE))
    written = export_tree(task, tmp_path / "out", "bring-glass-of-coke")
    assert [p.name for p in written] == ["bring-glass-of-coke.dot", "bring-glass-of-coke.svg"]
    assert "3.2 Navigation" in written[0].read_text()
    assert written[1].read_text().lstrip().startswith("<?xml")


def test_feature_changes_name_what_the_models_changed():
    from dataclasses import replace

    from btcbr.tui.tree_view import feature_changes

    case = load(CASE)
    assert feature_changes(case, case) == ""
    assert feature_changes(case, replace(case, container="can")) == "container glass → can"
    assert feature_changes(None, case) == ""


@pytest.mark.asyncio
async def test_tree_view_has_no_node_limit():
    from py_trees.behaviours import Success
    from py_trees.composites import Sequence

    root = Sequence("big", memory=True, children=[
        Sequence(f"{i} part", memory=True, children=[Success(f"{i}.{j} leaf") for j in range(20)])
        for i in range(50)])
    app = Panels()
    async with app.run_test(size=(120, 60)) as pilot:
        app.tree_view.show_tree(root)
        await pilot.pause()
        assert len(app.tree_view._bt_nodes) == 1 + 50 + 50 * 20
        assert app.tree_view.last_line == 50 + 50 * 20  # every line is there to scroll to


def test_tree_labels_fit_with_an_ellipsis_and_drop_stubs_of_words():
    from rich.text import Text

    from btcbr.tui.tree_view import fit

    label = Text("· 3.3 FindLocationFromVision  near")
    assert fit(label, 80) is label
    assert fit(label, 31).plain == "· 3.3 FindLocationFromVision …"  # not "…Vision  n…"
    assert fit(label, 33).plain == "· 3.3 FindLocationFromVision …"
    assert fit(Text("· 1.1 Ask  I found a can"), 18).plain == "· 1.1 Ask  I foun…"
    assert all(fit(label, w).cell_len <= w for w in range(1, 40))


@pytest.mark.asyncio
async def test_tree_detail_line_shows_the_highlighted_node_in_full(clean_blackboard):
    from btcbr.tui.tree_view import TreePanel

    task = compile_case(load(CASE))
    nodes = {n.name: n for n in task.tree.root.iterate()}

    class One(App):
        def compose(self) -> ComposeResult:
            self.tree_view = BehaviourTreeView()
            self.panel = TreePanel(self.tree_view)
            self.panel.styles.width = 30
            yield self.panel

    app = One()
    async with app.run_test(size=(60, 30)) as pilot:
        app.set_focus(None)  # unfocused, the detail follows the running leaf
        await pilot.pause()
        for name in ("bring-glass-of-coke", "2 Find_object", "Recover 2.2",
                     "2.2 FindLocationFromVision"):
            nodes.get(name, task.tree.root).status = Status.RUNNING
        app.tree_view.show_tree(task.tree.root)
        await pilot.pause()
        detail = str(app.panel.detail.render())
        assert "2.2 FindLocationFromVision  far" in detail  # the running leaf, whole
        line = app.tree_view.render_label(app.tree_view._bt_nodes[id(nodes[
            "2.2 FindLocationFromVision"])][1], Style(), Style())
        assert line.plain.endswith("…") and line.cell_len < len(detail)
        app.tree_view.focus()
        await pilot.pause()
        app.tree_view.move_cursor(app.tree_view._bt_nodes[id(nodes["3.2 Navigation"])][1])
        await pilot.pause()
        assert "3.2 Navigation  coke" in str(app.panel.detail.render())


def test_replay_robot_pose_comes_from_movement_records_only():
    from btcbr.tui.replay import robot_pose

    seen = {"t": 1.0, "kind": "action", "step": "2.2", "name": "FindLocationFromVision",
            "status": "SUCCESS", "result": {"pose": [2.3, 6.8, 0.8]}}  # the can's, not the robot's
    moved = {"t": 6.0, "kind": "action", "step": "3.2", "name": "Navigation",
             "status": "SUCCESS", "result": {"speed": 0.25, "pose": [2.5, 6.2, 90.0]}}
    assert robot_pose([seen]) is None
    (x, y, yaw), step = robot_pose([moved, seen])
    assert (x, y, step) == (2.5, 6.2, "3.2 Navigation") and yaw == pytest.approx(math.pi / 2)
    garbled = dict(moved, result={"pose": ["a", None, 1]})
    assert robot_pose([moved, garbled]) == robot_pose([moved])


def test_log_records_wrap_under_their_text_not_under_the_number():
    from rich.console import Console

    from btcbr.tui.event_log import hanging

    console = Console(width=30, record=True, color_system=None)
    console.print(hanging(Text("  9   0.2s"), Text("interaction model asks about the can of coke")))
    lines = console.export_text().splitlines()
    assert len(lines) > 1 and all(line.startswith(" " * 11) for line in lines[1:])


def test_blackboard_values_name_the_known_objects_by_their_words():
    from btcbr.tui.blackboard_panel import short

    known = {"coke_can": {"type": "coke", "container": "can", "pose": [2.3, 6.8, 0.8],
                          "room": "kitchen", "how": "vision"}}
    assert short(known) == "coke_can (coke can kitchen vision)"
    assert short({"grasp": "cylinder", "width": 0.066}) == "grasp=cylinder, width=0.07"
    assert short("x" * 100).endswith("…") and len(short("x" * 100)) == 60


@pytest.mark.parametrize("world", ["home", "flat"])
def test_map_draws_both_houses_at_any_size_with_every_room_named(world):
    """Built from the world file itself (no simulator): every room's name, or its short form,
    is on the plan; every object and person is named, beside its mark or in the key."""
    from btcbr.sim.world import load_world

    w = load_world(f"btcbr/sim/worlds/{world}.toml")
    half = {d.name: d.width / 2 for d in w.doors}
    scene = Scene(
        bounds=w.bounds, rooms=[(r.name, r.rect) for r in w.rooms],
        walls=[wall.rect for wall in w.walls],
        doors=[Door(d.name, (d.at[0] - half[d.name], d.at[1]) if d.axis == "x"
                    else (d.at[0], d.at[1] - half[d.name]),
                    (d.at[0] + half[d.name], d.at[1]) if d.axis == "x"
                    else (d.at[0], d.at[1] + half[d.name]), d.open) for d in w.doors],
        furniture=[(f.name, (f.center[0] - f.size[0] / 2, f.center[1] - f.size[1] / 2,
                             f.center[0] + f.size[0] / 2, f.center[1] + f.size[1] / 2))
                   for f in w.furniture],
        objects=[Thing(o.name, *o.at) for o in w.objects],
        people=[Thing(p.name, *p.at) for p in w.people], robot=w.start)
    for cols, rows in ((32, 13), (60, 24), (120, 45)):
        lines = draw(scene, cols, rows).plain.splitlines()
        assert len(lines) == rows and all(len(line) == cols for line in lines)
        text = "\n".join(lines)
        for room in w.rooms:
            assert room.name.split("_")[0][:3] in text, (room.name, cols)
        assert any(arrow in text for arrow in ARROWS)
        for thing in scene.objects + scene.people:
            assert thing.name in text  # beside its mark or in the key


def test_tree_detail_says_a_question_once_and_marks_come_before_targets(clean_blackboard):
    from dataclasses import replace

    from btcbr.tui.tree_view import detail_for

    case = load(CASE)
    task = compile_case(case)
    nodes = {n.name: n for n in task.tree.root.iterate()}
    leaf = nodes["2.2 FindLocationFromVision"]
    leaf.detail = "waiting for an answer to 'FindLocationFromVision  far'"
    assert detail_for(leaf).plain.endswith("— waiting for an answer to it")
    leaf.detail = "not in view"
    assert detail_for(leaf).plain.endswith("far — not in view")
    without = replace(case, subtasks=case.subtasks[1:])
    label = label_for(nodes["1 Get_command"], without).plain
    assert label.index("+ inserted") < label.index("user")


class LogOnly(App):
    def compose(self) -> ComposeResult:
        yield EventLog(max_records=30, id="log")


@pytest.mark.asyncio
async def test_the_event_log_shows_whole_records_when_it_follows_scrolls_and_trims():
    """Records of mixed lengths in a 40-column log: whatever it shows starts and ends with
    whole records — at the end, scrolled back, and after old records were trimmed."""
    import re

    from textual.geometry import Region

    app = LogOnly()
    async with app.run_test(size=(40, 12)) as pilot:
        log = app.query_one(EventLog)

        def screen() -> list[str]:
            strips = log.render_lines(Region(0, 0, log.size.width, log.size.height))
            return ["".join(seg.text for seg in strip).rstrip() for strip in strips]

        def starts_whole() -> int:
            lines = [line for line in screen() if line]
            body = lines[1:] if lines[0].startswith("↑") else lines
            first = re.match(r"^\s*(\d+)\s+\d+\.\ds ", body[0])
            assert first, screen()
            return int(first[1])

        for n in range(1, 41):
            log.add({"t": n * 0.5, "kind": "say", "text": f"record {n} " + "word " * (n % 9)})
        await pilot.pause()
        assert len(log.lines_text) == 30 and log.lines_text[0].startswith('robot says: "record 11')
        text = "\n".join(screen())
        assert "40   20.0s" in text and screen()[0].startswith("↑")  # the newest, whole
        first = starts_whole()
        log.focus()
        top = first
        for back in range(1, 4):
            await pilot.press("up")
            assert starts_whole() <= top and log.shown[-1] == len(log.lines_text) - 1 - back
            top = starts_whole()
            assert "40   20.0s" not in "\n".join(screen())
        await pilot.press("home")
        assert starts_whole() == 11  # the oldest kept record (1-10 were trimmed whole)
        await pilot.press("end")
        assert starts_whole() == first
        await pilot.resize_terminal(27, 9)  # narrower: the records wrap again, still whole
        await pilot.pause()
        starts_whole()
        assert "40   20.0s" in "\n".join(screen())
