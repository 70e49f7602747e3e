"""Every `btcbr` example in the README runs as printed, in order, from a fresh folder and case
base (a line may build on the lines before it: teach then retrieve, --trace then --replay).

`btcbr tui` examples run the real dashboard headless: a live one serves a command when it writes
a trace (so the --replay example after it has one to open), a replay is played to its end.
"""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

from textual.app import App

from btcbr.cli import main
from btcbr.tui.app import DashboardApp

README = Path(__file__).resolve().parents[1] / "README.md"

# What an example's comment promises, checked in its output (key: the example's arguments).
PROMISES = {
    'run "take the guest to the bedroom"': ["OpenDoor (bedroom_door): done", "task SUCCESS"],
    'run "bring me a cup" --faults grasp=1x': ["FAILED, slipped", "recovery: ", "task SUCCESS"],
    'cases search "Bring me a coke" --explain': ["bring-glass-of-coke"],
    "actions": ["52 actions"],
    'run "patrol the kitchen"': ["retrieved patrol-taught"],
}


def readme_examples() -> list[list[str]]:
    """The arguments of every `btcbr ...` command in the README's ```sh blocks (also after
    `&&`), comments dropped."""
    examples = []
    for block in re.findall(r"^```sh\n(.*?)^```", README.read_text(encoding="utf-8"),
                            flags=re.S | re.M):
        for line in block.splitlines():
            for part in line.split("&&"):
                words = shlex.split(part, comments=True)
                if words[:1] == ["btcbr"]:
                    examples.append(words[1:])
    return examples


def headless_run(app: DashboardApp, **_options) -> int | None:
    """`DashboardApp.run`, headless, driven by a pilot instead of a keyboard."""

    async def until(pilot, done) -> None:
        for _ in range(2000):  # a poll bound, not a time limit
            if done():
                return
            await pilot.pause(0.02)
        raise AssertionError("the dashboard never got there")

    async def drive(pilot) -> None:
        app.pace.set_max()
        if app.replay is not None:
            await pilot.press("f2")  # a replay opens paused: play it
            await until(pilot, lambda: app.replay.finished)
            assert app.log_lines()[-1] == "task SUCCESS", "the replay did not reach the end"
        elif app.session.trace_path is not None:
            app.submit("Bring me a coke")  # learned by the demo: no question this time
            await until(pilot, lambda: not app.session.active)
            assert app.task_status() == "SUCCESS"
            assert not any(line.startswith("robot asks") for line in app.log_lines())
        await pilot.press("ctrl+q")

    return App.run(app, headless=True, size=(120, 40), auto_pilot=drive)


def test_every_readme_example_runs_as_printed(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(DashboardApp, "run", headless_run)
    examples = readme_examples()
    assert len(examples) >= 15 and ["tui"] in examples  # the parser found the tour
    for argv in examples:
        shown = shlex.join(argv)
        code = main(argv)
        out, err = capsys.readouterr()
        if argv[0] == "dot" and not shutil.which("dot"):
            assert code == 2 and "Graphviz `dot` is not installed" in err
            continue
        assert code == 0, f"btcbr {shown} exited {code}: {err}"
        for promise in PROMISES.get(shown, []):
            assert promise in out, f"btcbr {shown} did not show {promise!r}"
    assert (tmp_path / "run.jsonl").stat().st_size > 0  # the --trace example wrote one
    if shutil.which("dot"):
        assert (tmp_path / "coke.svg").read_text().lstrip().startswith("<?xml")
