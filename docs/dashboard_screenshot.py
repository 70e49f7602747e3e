"""Regenerate docs/dashboard.svg: the dashboard in the middle of the Fig. 7 run (120×40).

    python docs/dashboard_screenshot.py

The robot has grasped the can (after the user said "A can of coke is also OK") and is on its
way to the user; fixed seed, frozen clock, so the picture is the same every time.
"""

from __future__ import annotations

import asyncio
import tempfile
from pathlib import Path

from btcbr.casebase import CaseBase
from btcbr.cognition import load_profiles
from btcbr.manager import Manager
from btcbr.sim import PyBulletRobot
from btcbr.tui.app import DashboardApp

OUT = Path(__file__).with_name("dashboard.svg")


async def shoot(manager: Manager) -> str:
    app = DashboardApp(manager, "young-adult", paused=True, clock=lambda: 0.0)
    async with app.run_test(size=(120, 40)) as pilot:
        app.submit("Bring me a coke")
        app.advance(10_000, hold=True)  # up to the robot's question
        await pilot.pause()
        await pilot.click("#answer")
        await pilot.press(*"A can of coke is also OK", "enter")
        run = app.session.run
        while app.session.active and not any(
                r["kind"] == "action" and r["step"] == "5.1" for r in run.trace.records):
            app.advance(1)
        app.advance(120)  # halfway to the user
        await pilot.pause()
        app.clear_notifications()
        await pilot.pause()
        return app.export_screenshot(title="btcbr tui")


def main() -> None:
    robot = PyBulletRobot(seed=1)
    with tempfile.TemporaryDirectory() as tmp:
        casebase = CaseBase.open(Path(tmp) / "cases.db")
        try:
            svg = asyncio.run(shoot(Manager(casebase, robot, load_profiles(None))))
        finally:
            casebase.close()
            robot.close()
    OUT.write_text(svg, encoding="utf-8")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
