"""Where the shipped data lives: `btcbr/cases/`, package data, so a wheel install finds it too."""

from __future__ import annotations

from pathlib import Path

CASES_DIR = Path(__file__).resolve().parent / "cases"
