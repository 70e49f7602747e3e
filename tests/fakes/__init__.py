"""Test doubles that never ship: `FakeRobot` (a kinematic robot in the world TOML's house) and
`Rig` (the smallest driver of leaves). The product and the end-to-end tests use PyBullet."""
