"""The operator dashboard: a Textual app that drives the Robot Task Manager and shows it live.

Over SSH, in a terminal: type a command, watch the behaviour tree tick, answer the robot's
questions, see why a case was retrieved and how the cognitive models adapted it, follow the
robot on a map of the house, replay a saved trace. Every panel is a small widget that observes
trace records (like BehaviorTree.CPP's loggers) or the live objects the manager exposes; no
pipeline logic lives here.
"""

from __future__ import annotations

__all__ = ["DashboardApp"]


def __getattr__(name: str):  # lazy: importing btcbr.tui must not pull Textual in for the CLI
    if name == "DashboardApp":
        from btcbr.tui.app import DashboardApp

        return DashboardApp
    raise AttributeError(name)
